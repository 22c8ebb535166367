# librender: the adapters to the outside world. Each external library sits behind one
# small interface here (images: OpenImageIO; later GL, Embree, CGAL).
add_library(render src/atomic_file.cpp src/image_io.cpp src/image_stream.cpp)
add_library(mdf::render ALIAS render)
target_include_directories(render PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(render PUBLIC mdf::mdf PRIVATE OpenImageIO::OpenImageIO mdf_warnings)
# OpenEXR: its maximum image and tile sizes, set where image_io.cpp reads files.
target_link_libraries(render PRIVATE OpenEXR::OpenEXR)

# The GL preview: contexts (OSMesa and/or EGL), programs assembled from the embedded
# shaders/, the renderer and the contact sheet. GL entry points are loaded at run time
# (gl_api.h), so only the backends' own libraries are linked.
set(MDF_SHADER_FILES
    ${PROJECT_SOURCE_DIR}/shaders/mdf.glsl ${PROJECT_SOURCE_DIR}/shaders/lut.glsl
    ${PROJECT_SOURCE_DIR}/shaders/brdf.glsl ${PROJECT_SOURCE_DIR}/shaders/preview.vert ${PROJECT_SOURCE_DIR}/shaders/preview.frag
    ${PROJECT_SOURCE_DIR}/shaders/gouraud.vert ${PROJECT_SOURCE_DIR}/shaders/gouraud.frag)
set(MDF_SHADERS_CPP ${CMAKE_CURRENT_BINARY_DIR}/shaders_embedded.cpp)
string(REPLACE ";" "|" MDF_SHADER_LIST "${MDF_SHADER_FILES}")
add_custom_command(
  OUTPUT ${MDF_SHADERS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${MDF_SHADERS_CPP} "-DSOURCES=${MDF_SHADER_LIST}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedShaders.cmake
  DEPENDS ${MDF_SHADER_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedShaders.cmake
  COMMENT "Embedding the GLSL of shaders/" VERBATIM)
add_library(render_gl src/gl_context.cpp src/gl_program.cpp src/glsl_points.cpp src/mesh.cpp src/preview_renderer.cpp
                      src/contact_sheet.cpp src/shader_include.cpp ${MDF_SHADERS_CPP})
add_library(mdf::render_gl ALIAS render_gl)
target_include_directories(render_gl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            ${MDF_GLCOREARB_INCLUDE_DIR})
target_link_libraries(render_gl PUBLIC mdf::render mdf::mdf PRIVATE fmt::fmt OpenImageIO::OpenImageIO mdf_warnings)
if(MDF_WITH_OSMESA)
  target_sources(render_gl PRIVATE src/gl_osmesa.cpp)
  target_compile_definitions(render_gl PRIVATE MDF_HAVE_OSMESA)
  target_link_libraries(render_gl PRIVATE mdf_osmesa)
endif()
if(MDF_WITH_EGL)
  target_sources(render_gl PRIVATE src/gl_egl.cpp)
  target_compile_definitions(render_gl PRIVATE MDF_HAVE_EGL)
  target_link_libraries(render_gl PRIVATE OpenGL::EGL)
endif()

# CGAL: the periodic Lloyd relaxation of blue-noise pit placement (periodic_lloyd.h).
add_library(render_cgal src/periodic_lloyd.cpp)
add_library(mdf::render_cgal ALIAS render_cgal)
target_include_directories(render_cgal PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(render_cgal PRIVATE CGAL::CGAL mdf_warnings)

# Embree: the reference renderer (reference.h) on a ray-traced height field
# (ray_scene.h). Every Embree call is in src/ray_scene_embree.cpp.
if(MDF_WITH_EMBREE)
  add_library(render_embree src/ray_scene_embree.cpp src/reference.cpp src/reference_pits.cpp)
  add_library(mdf::render_embree ALIAS render_embree)
  target_include_directories(render_embree PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(render_embree PUBLIC mdf::render mdf::mdf mdf::scratch TBB::tbb PRIVATE embree mdf_warnings)
endif()

# Engine-ready texture files: KTX2 containers (written by the project: Debian has no
# libktx), BC4/BC5 through libsquish, tiled mip-mapped OpenEXR through OpenImageIO.
add_library(render_export src/ktx2.cpp src/texture_export.cpp)
add_library(mdf::render_export ALIAS render_export)
target_include_directories(render_export PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(render_export PUBLIC mdf::render PRIVATE OpenImageIO::OpenImageIO Imath::Imath mdf_squish TBB::tbb
                                                               mdf_warnings)
