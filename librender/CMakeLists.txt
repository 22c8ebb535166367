# librender: the adapters to the outside world. Each external library sits behind one
# small interface here (images: OpenImageIO; GL, Embree, CGAL, squish).
add_library(render src/atomic_file.cpp src/input_file.cpp src/image_io.cpp src/image_stream.cpp src/contact_sheet.cpp)
add_library(mdf::render ALIAS render)
target_include_directories(render PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(render PUBLIC mdf::mdf PRIVATE mdf_warnings)

# OpenImageIO (and OpenEXR's header limits) behind src/oiio_backend.h. A target with
# the property MDF_OIIO_MODULE (the mdfbake program) loads it at run time from the module
# mdfbake-oiio.so, built beside the program; every other target links it in. Why: see
# src/oiio_backend.h.
add_library(render_oiio OBJECT src/image_io_oiio.cpp src/image_stream_oiio.cpp src/contact_sheet_oiio.cpp
                               src/texture_export_oiio.cpp src/oiio_backend.cpp)
target_include_directories(render_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(render_oiio PRIVATE mdf::mdf OpenImageIO::OpenImageIO OpenEXR::OpenEXR mdf_warnings)
set_target_properties(render_oiio PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(render_oiio_direct STATIC src/oiio_backend_direct.cpp $<TARGET_OBJECTS:render_oiio>)
target_include_directories(render_oiio_direct PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(render_oiio_direct PUBLIC render PRIVATE mdf::mdf OpenImageIO::OpenImageIO
                                                              OpenEXR::OpenEXR mdf_warnings)
file(RELATIVE_PATH MDF_MODULE_DIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/mdfbake)
add_library(render_oiio_loader STATIC src/oiio_backend_loader.cpp)
target_include_directories(render_oiio_loader PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(render_oiio_loader PRIVATE MDF_MODULE_DIR="${MDF_MODULE_DIR}")
target_link_libraries(render_oiio_loader PUBLIC render PRIVATE ${CMAKE_DL_LIBS} mdf_warnings)
target_link_libraries(render INTERFACE
                      $<IF:$<BOOL:$<TARGET_PROPERTY:MDF_OIIO_MODULE>>,render_oiio_loader,render_oiio_direct>)
# The module: its references to librender's file layer resolve against the program that
# loads it (ENABLE_EXPORTS there), so that both share one registry of temporaries.
add_library(mdfbake-oiio MODULE $<TARGET_OBJECTS:render_oiio>)
set_target_properties(mdfbake-oiio PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/cli)
target_link_libraries(mdfbake-oiio PRIVATE OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util OpenEXR::OpenEXR)
install(TARGETS mdfbake-oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/mdfbake)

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
                      src/shader_include.cpp ${MDF_SHADERS_CPP})
add_library(mdf::render_gl ALIAS render_gl)
target_include_directories(render_gl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                            ${MDF_GLCOREARB_INCLUDE_DIR})
target_link_libraries(render_gl PUBLIC mdf::render mdf::mdf PRIVATE fmt::fmt mdf_warnings)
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

# Meshes from files (mesh_file.h): OBJ through tinyobjloader, glTF 2.0 through tinygltf,
# and their MikkTSpace tangents (mesh_tangents.h, pure math). Linked by libscene, used
# only where a scene's [geometry] names a mesh.
add_library(render_mesh src/mesh_file.cpp src/mesh_tangents.cpp src/mesh_uv.cpp)
add_library(mdf::render_mesh ALIAS render_mesh)
target_include_directories(render_mesh PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(render_mesh PRIVATE glm::glm fmt::fmt TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader
                                          mdf_warnings)

# CGAL: the periodic Lloyd relaxation of blue-noise pit placement (periodic_lloyd.h) and
# the LSCM charts of a mesh without UVs (mesh_uv.h; its sparse solver is Eigen's).
add_library(render_cgal src/periodic_lloyd.cpp src/mesh_uv_cgal.cpp)
add_library(mdf::render_cgal ALIAS render_cgal)
target_include_directories(render_cgal PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(render_cgal PRIVATE CGAL::CGAL CGAL::Eigen3_support mdf_warnings)

# Embree: the reference renderer (reference.h) on a ray-traced height field
# (ray_scene.h). Every Embree call is in src/ray_scene_embree.cpp.
if(MDF_WITH_EMBREE)
  add_library(render_embree src/ray_scene_embree.cpp src/occlusion_embree.cpp src/reference.cpp src/reference_curved.cpp
              src/reference_pits.cpp)
  add_library(mdf::render_embree ALIAS render_embree)
  target_include_directories(render_embree PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
  target_link_libraries(render_embree PUBLIC mdf::render mdf::mdf mdf::scratch TBB::tbb PRIVATE embree mdf_warnings)
endif()

# Engine-ready texture files: KTX2 containers (written by the project: Debian has no
# libktx), BC4/BC5 through libsquish, tiled mip-mapped OpenEXR through OpenImageIO.
add_library(render_export src/ktx2.cpp src/texture_export.cpp)
add_library(mdf::render_export ALIAS render_export)
target_include_directories(render_export PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(render_export PUBLIC mdf::render PRIVATE Imath::Imath mdf_squish TBB::tbb
                                                               mdf_warnings)
