# libbake: the bake engine. One typed function per stage (bake/stage.h: pits, lut,
# preview, reference, report), the plan that decides which stages run (bake/plan.h,
# through a file-system interface so that it is tested in process with fakes) and the
# engine that turns a scene's [outputs] into a plan (bake/engine.h).
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
add_library(bake src/stage.cpp src/plan.cpp src/engine.cpp src/engine_stages.cpp src/pits.cpp
                 src/lut.cpp)
add_library(mdf::bake ALIAS bake)
target_include_directories(bake PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(bake PUBLIC mdf::scene mdf::render mdf::scratch mdf::mdf nlohmann_json::nlohmann_json
                           PRIVATE mdf::render_cgal PkgConfig::XXHASH tomlplusplus::tomlplusplus fmt::fmt
                                   mdf_warnings)
# Written into the files' headers (mdfbake:version).
target_compile_definitions(bake PRIVATE MDFBAKE_VERSION="${PROJECT_VERSION}")
