find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH_TEST REQUIRED IMPORTED_TARGET libxxhash)
mdf_add_test(test_bake SOURCES test_bake.cpp LIBS PkgConfig::XXHASH_TEST)
# The pits and lut stages in process (libbake), their parameter tables (libscene) and the
# mdfbake subcommands built on them.
mdf_add_test(test_stages SOURCES test_stages.cpp
  LIBS mdf::bake mdf::scene mdf::scratch mdf::render OpenImageIO::OpenImageIO)
