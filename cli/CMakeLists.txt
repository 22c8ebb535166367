# The mdfbake program: subcommands on top of libmdf, libscratch and librender.
add_executable(mdfbake main.cpp common.cpp cmd_eval.cpp cmd_lut.cpp)
target_compile_definitions(mdfbake PRIVATE MDFBAKE_VERSION="${PROJECT_VERSION}")
target_link_libraries(mdfbake PRIVATE mdf::mdf mdf::render mdf::bake CLI11::CLI11 fmt::fmt TBB::tbb mdf_warnings)
# mdfbake eval's streaming CSV reader (also the fuzz target fuzz_eval_csv's entry, tests/fuzz).
target_sources(mdfbake PRIVATE eval_input.cpp)
# mdfbake pits: libscratch, and CGAL's periodic Lloyd relaxation for blue-noise placement.
target_sources(mdfbake PRIVATE cmd_pits.cpp)
target_link_libraries(mdfbake PRIVATE mdf::scratch mdf::render_cgal)
# mdfbake preview: the GL preview (librender's render_gl) and the scene model (scene.h),
# whose pits come from libscratch.
target_sources(mdfbake PRIVATE cmd_preview.cpp preview_setup.cpp)
target_link_libraries(mdfbake PRIVATE mdf::render_gl mdf::scratch mdf::scene tomlplusplus::tomlplusplus)
# mdfbake reference: the Embree ground truth (librender's render_embree) on libscratch's pits.
# Without Embree the subcommand stays and says how to get it.
target_sources(mdfbake PRIVATE cmd_reference.cpp)
# mdfbake report: the reference against the preview's techniques (cli/report/, callable as
# cli::runReport from other subcommands). Needs Embree as reference does.
target_sources(mdfbake PRIVATE cmd_report.cpp)
target_include_directories(mdfbake PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(MDF_WITH_EMBREE)
  target_compile_definitions(mdfbake PRIVATE MDF_HAVE_EMBREE)
  target_link_libraries(mdfbake PRIVATE mdf::render_embree mdf::scratch)
  target_sources(mdfbake PRIVATE report/scene_reference.cpp report/report.cpp report/stability.cpp report/plot.cpp
                                 report/glsl_sweep.cpp)
endif()
# mdfbake bake: the incremental engine (bake/plan.h) over the other subcommands; state
# files in TOML (toml++), content hashes with XXH3 (libxxhash).
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash)
target_sources(mdfbake PRIVATE cmd_bake.cpp bake/plan.cpp)
target_include_directories(mdfbake PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mdfbake PRIVATE PkgConfig::XXHASH)
install(TARGETS mdfbake RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
