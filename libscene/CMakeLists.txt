# libscene: the scene model and its TOML loader (scene/scene.h), the declared parameter
# tables of the stages (scene/params.h; pits_params.h, lut_params.h), and the built-in scenes, which are the files of
# docs/scenes embedded at build time.
set(MDF_SCENE_FILES
    ${PROJECT_SOURCE_DIR}/docs/scenes/default.toml ${PROJECT_SOURCE_DIR}/docs/scenes/fig3.toml
    ${PROJECT_SOURCE_DIR}/docs/scenes/fig5.toml ${PROJECT_SOURCE_DIR}/docs/scenes/fig10.toml
    ${PROJECT_SOURCE_DIR}/docs/scenes/fig11.toml ${PROJECT_SOURCE_DIR}/docs/scenes/fig12.toml
    ${PROJECT_SOURCE_DIR}/docs/scenes/fig13.toml)
set(MDF_SCENES_H ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_scenes.h)
string(REPLACE ";" "|" MDF_SCENE_LIST "${MDF_SCENE_FILES}")
add_custom_command(
  OUTPUT ${MDF_SCENES_H}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${MDF_SCENES_H} "-DSOURCES=${MDF_SCENE_LIST}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedScenes.cmake
  DEPENDS ${MDF_SCENE_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedScenes.cmake
  COMMENT "Embedding the scenes of docs/scenes" VERBATIM)
add_library(scene src/scene.cpp src/params.cpp src/pits_params.cpp src/lut_params.cpp ${MDF_SCENES_H})
add_library(mdf::scene ALIAS scene)
target_include_directories(scene PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                 PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# A model only: no CGAL, mesh loaders, GL or rasterising (libbake makes the assets,
# bake/assets.h); libfiles for InputError and the scene file's read.
target_link_libraries(scene PUBLIC mdf::mdf mdf::files mdf::oiio mdf::geom mdf::scratch
                            PRIVATE tomlplusplus::tomlplusplus fmt::fmt mdf_warnings)
