# The mdfbake program: subcommands on top of libbake (the stages and the bake engine),
# libscene, libmdf, libscratch, libreference and the adapters.
add_executable(mdfbake main.cpp common.cpp cmd_eval.cpp cmd_lut.cpp)
target_compile_definitions(mdfbake PRIVATE MDFBAKE_VERSION="${PROJECT_VERSION}")
target_link_libraries(mdfbake PRIVATE mdf::mdf mdf::oiio mdf::bake CLI11::CLI11 fmt::fmt TBB::tbb mdf_warnings)
# mdfbake eval's streaming CSV reader (also the fuzz target fuzz_eval_csv's entry, tests/fuzz).
target_sources(mdfbake PRIVATE eval_input.cpp)
# mdfbake pits: libscratch, and CGAL's periodic Lloyd relaxation for blue-noise placement.
target_sources(mdfbake PRIVATE cmd_pits.cpp)
target_link_libraries(mdfbake PRIVATE mdf::scratch mdf::cgal)
# mdfbake preview, reference, report: thin shells over libbake's stages (bake/preview.h,
# reference.h, report.h); the scene model from libscene.
target_sources(mdfbake PRIVATE cmd_preview.cpp cmd_reference.cpp cmd_report.cpp)
target_link_libraries(mdfbake PRIVATE mdf::gl mdf::scratch mdf::scene tomlplusplus::tomlplusplus
                                      nlohmann_json::nlohmann_json)
target_include_directories(mdfbake PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
if(MDF_WITH_EMBREE)
  target_compile_definitions(mdfbake PRIVATE MDF_HAVE_EMBREE)
  target_link_libraries(mdfbake PRIVATE mdf::reference mdf::scratch)
endif()
# mdfbake bake: a shell over libbake's engine (bake/engine.h).
target_sources(mdfbake PRIVATE cmd_bake.cpp bake_progress.cpp)
# mdfbake emit: a Ninja or Bazel file of hermetic bakes, from the same plans.
target_sources(mdfbake PRIVATE cmd_emit.cpp)
target_include_directories(mdfbake PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# mdfbake export: a shell over libbake's export stage (bake/export.h).
target_sources(mdfbake PRIVATE cmd_export.cpp)
install(TARGETS mdfbake RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# OpenImageIO is loaded on first use from the module mdfbake-oiio.so beside the program
# (adapters/oiio/src/oiio_backend.h); the module resolves the file layer (libfiles) and the
# front of adapters/oiio against the program, which therefore exports its symbols and
# holds all of their objects.
set_target_properties(mdfbake PROPERTIES MDF_OIIO_MODULE ON ENABLE_EXPORTS ON)
target_sources(mdfbake PRIVATE $<TARGET_OBJECTS:mdf_files> $<TARGET_OBJECTS:mdf_oiio>)
add_dependencies(mdfbake mdfbake-oiio)
# One translation unit for the subcommands: each source includes CLI11, a header-only
# library whose every inclusion costs about 17 s of compiling under ASan (Debian's CLI11
# has no precompiled mode), so the program compiles it once instead of eleven times.
set_target_properties(mdfbake PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
