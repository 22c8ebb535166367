# The Embree reference renderer (reference/reference.h).
if(MDF_WITH_EMBREE)
  mdf_add_test(test_reference SOURCES test_reference.cpp test_reference_curved.cpp test_reference_pits.cpp
               test_cli_reference.cpp
               LIBS mdf::reference mdf::scratch TBB::tbb)
endif()
