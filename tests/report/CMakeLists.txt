# mdfbake report end to end (cli/report/): numbers recomputed from the EXRs it wrote, the
# reference cache, bad input.
if(MDF_WITH_EMBREE)
  mdf_add_test(test_report SOURCES test_report.cpp LIBS mdf::render)
endif()
