# libbake: the bake engine. One typed function per stage (bake/stage.h: pits, lut,
# preview, reference, report), the plan that decides which stages run (bake/plan.h,
# through a file-system interface so that it is tested in process with fakes) and the
# engine that turns a scene's [outputs] into a plan (bake/engine.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
add_library(bake src/stage.cpp src/stage_util.cpp src/params.cpp src/plan.cpp src/engine.cpp
                 src/engine_stages.cpp src/pits.cpp src/lut.cpp src/framing.cpp src/preview_setup.cpp
                 src/preview.cpp src/reference.cpp src/pits_place.cpp src/surface.cpp src/assets.cpp
                 src/targets.cpp src/target_images.cpp src/shader.cpp src/fit.cpp)
# The report: report.cpp computes; report/ holds its parts and its writers, one a file.
target_sources(bake PRIVATE src/report.cpp src/report/common.cpp src/report/plot.cpp
                            src/report/verdict.cpp src/report/markdown.cpp src/report/csv.cpp
                            src/report/json.cpp src/report/html.cpp src/report/plot_writer.cpp
                            src/report/contact_sheet.cpp)
add_library(mdf::bake ALIAS bake)
target_include_directories(bake PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Written into the files' headers (mdfbake:version).
target_compile_definitions(bake PRIVATE MDFBAKE_VERSION="${PROJECT_VERSION}")
target_link_libraries(bake PUBLIC mdf::scene mdf::oiio mdf::scratch mdf::mdf nlohmann_json::nlohmann_json
                           PRIVATE mdf::gl mdf::cgal mdf::meshio PkgConfig::XXHASH
                                   tomlplusplus::tomlplusplus fmt::fmt
                                   mdf_warnings)
# The reference and the report trace with Embree (libreference); without it
# runReference and computeReport say how to get it.
if(MDF_WITH_EMBREE)
  target_sources(bake PRIVATE src/report/scene_reference.cpp src/report/stability.cpp
                              src/report/glsl_sweep.cpp src/report/reference_cache.cpp
                              src/report/rows.cpp src/report/stability_section.cpp)
  target_compile_definitions(bake PRIVATE MDF_HAVE_EMBREE)
  target_link_libraries(bake PRIVATE mdf::reference)
endif()
# The export stage (bake/export.h): libscratch's lobes and mips through the adapters'
# encoders (KTX2, BC5, tiled mip-mapped EXR) and meshio's glTF writer; tinygltf for the
# base64 of report.html's images (report/html.cpp).
target_sources(bake PRIVATE src/export.cpp src/export_fit.cpp src/moments_mips.cpp)
target_link_libraries(bake PRIVATE mdf::texture TinyGLTF::TinyGLTF)
