find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH_TEST REQUIRED IMPORTED_TARGET libxxhash)
mdf_add_test(test_bake SOURCES test_bake.cpp LIBS PkgConfig::XXHASH_TEST)
