# OpenGL 4.5 core, headless: contexts through OSMesa and/or EGL (gl/gl_context.h),
# programs assembled from the embedded shaders/ (gl/gl_program.h, gl/shader_sources.h),
# the preview renderer (gl/preview_renderer.h), the shader include an engine takes
# (gl/shader_include.h) and GLSL evaluated at points (gl/glsl_points.h). GL entry points
# are loaded at run time (gl/gl_api.h), so only the backends' own libraries are linked.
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
add_library(mdf_gl src/gl_context.cpp src/gl_program.cpp src/glsl_points.cpp src/preview_renderer.cpp
                   src/shader_include.cpp ${MDF_SHADERS_CPP})
add_library(mdf::gl ALIAS mdf_gl)
target_include_directories(mdf_gl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         ${MDF_GLCOREARB_INCLUDE_DIR})
target_link_libraries(mdf_gl PUBLIC mdf::oiio mdf::geom mdf::mdf PRIVATE mdf::scratch mdf::files fmt::fmt mdf_warnings)
if(MDF_WITH_OSMESA)
  target_sources(mdf_gl PRIVATE src/gl_osmesa.cpp)
  target_compile_definitions(mdf_gl PRIVATE MDF_HAVE_OSMESA)
  target_link_libraries(mdf_gl PRIVATE mdf_osmesa)
endif()
if(MDF_WITH_EGL)
  target_sources(mdf_gl PRIVATE src/gl_egl.cpp)
  target_compile_definitions(mdf_gl PRIVATE MDF_HAVE_EGL)
  target_link_libraries(mdf_gl PRIVATE OpenGL::EGL)
endif()
