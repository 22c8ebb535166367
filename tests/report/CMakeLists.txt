# mdfbake report end to end (libbake): numbers recomputed from the EXRs it wrote, the
# reference cache, bad input.
if(MDF_WITH_EMBREE)
  mdf_add_test(test_report SOURCES test_report.cpp LIBS mdf::render)
  # The stability sweep (libbake/src/report/stability.cpp, pure libmdf) compiled into its own test.
  mdf_add_test(test_stability SOURCES test_stability.cpp ${PROJECT_SOURCE_DIR}/libbake/src/report/stability.cpp
               LIBS mdf::mdf fmt::fmt)
  target_include_directories(test_stability PRIVATE ${PROJECT_SOURCE_DIR}/libbake/src)
endif()
