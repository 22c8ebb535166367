find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH_TEST REQUIRED IMPORTED_TARGET libxxhash)
mdf_add_test(test_bake SOURCES test_bake.cpp LIBS PkgConfig::XXHASH_TEST nlohmann_json::nlohmann_json)
# The plan in process, with a virtual file system and a fake runner.
mdf_add_test(test_plan SOURCES test_plan.cpp LIBS mdf::bake mdf::meshio)
# The engine: scene keys to stages in process, and end to end through mdfbake.
mdf_add_test(test_engine SOURCES test_engine.cpp LIBS mdf::bake)
# The pits and lut stages in process (libbake), their parameter tables (libscene) and the
# mdfbake subcommands built on them.
mdf_add_test(test_stages SOURCES test_stages.cpp
  LIBS mdf::bake mdf::scene mdf::scratch mdf::oiio OpenImageIO::OpenImageIO)
# Faults: a full disk at every write point of a stage's set, signals at random points of
# a bake, two bakes into one directory, the children of bake --jobs (tests/bake/test_faults).
mdf_add_test(test_faults SOURCES test_faults.cpp ${PROJECT_SOURCE_DIR}/tests/render/lsan_options.cpp
             LIBS mdf::bake mdf::scene mdf::oiio nlohmann_json::nlohmann_json)
target_compile_definitions(test_faults PRIVATE MDF_LSAN_SUPPRESSIONS="${PROJECT_SOURCE_DIR}/tests/lsan.supp")
if(MDF_WITH_EMBREE)
  target_compile_definitions(test_faults PRIVATE MDF_HAVE_EMBREE)
endif()
# A mesh's default camera: three-quarters, framed on its bounds.
mdf_add_test(test_framing SOURCES test_framing.cpp LIBS mdf::bake)
