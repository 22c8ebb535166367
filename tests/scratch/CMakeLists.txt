# libscratch (pits, placement, rasterisation), the CGAL Lloyd adapter, and mdfbake pits
# end to end (through the built program; files read back with OpenImageIO).
mdf_add_test(test_scratch
  SOURCES test_pits.cpp test_generate.cpp test_raster.cpp test_lloyd.cpp test_image_stream.cpp test_pits_cli.cpp
  LIBS mdf::scratch mdf::oiio mdf::cgal OpenImageIO::OpenImageIO TBB::tbb)
target_include_directories(test_scratch PRIVATE ${PROJECT_SOURCE_DIR}/tests/cli)
