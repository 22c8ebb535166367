find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH_TEST REQUIRED IMPORTED_TARGET libxxhash)
# mdfbake bake: the plan in process with a virtual file system and a fake runner
# (test_plan), the engine's scene keys to stages (test_engine), the pits and lut stages and
# their parameter tables (test_stages), a mesh's default camera (test_framing), faults (a
# full disk at every write point of a stage's set, signals at random points of a bake, two
# bakes into one directory, the children of bake --jobs: test_faults), and end to end
# through mdfbake (test_bake).
mdf_add_test(bake_test
  SOURCES test_bake.cpp test_plan.cpp test_engine.cpp test_stages.cpp test_faults.cpp
          test_framing.cpp ${PROJECT_SOURCE_DIR}/tests/render/lsan_options.cpp
  LIBS mdf::bake mdf::scene mdf::scratch mdf::oiio mdf::meshio OpenImageIO::OpenImageIO
       PkgConfig::XXHASH_TEST nlohmann_json::nlohmann_json)
target_compile_definitions(bake_test PRIVATE MDF_LSAN_SUPPRESSIONS="${PROJECT_SOURCE_DIR}/tests/lsan.supp")
if(MDF_WITH_EMBREE)
  target_compile_definitions(bake_test PRIVATE MDF_HAVE_EMBREE)
endif()
