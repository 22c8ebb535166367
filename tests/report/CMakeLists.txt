# mdfbake report end to end (libbake): numbers recomputed from the EXRs it wrote, the
# reference cache, bad input.
# The verdict (libbake/src/report/verdict.cpp, pure) and the plot's layout compiled into
# their own test.
mdf_add_test(test_verdict SOURCES test_verdict.cpp test_plot.cpp
             ${PROJECT_SOURCE_DIR}/libbake/src/report/verdict.cpp
             ${PROJECT_SOURCE_DIR}/libbake/src/report/plot.cpp
             LIBS fmt::fmt mdf::oiio OpenImageIO::OpenImageIO)
target_include_directories(test_verdict PRIVATE ${PROJECT_SOURCE_DIR}/libbake/src)
if(MDF_WITH_EMBREE)
  mdf_add_test(test_report SOURCES test_report.cpp LIBS mdf::oiio nlohmann_json::nlohmann_json)
  # The stability sweep (libbake/src/report/stability.cpp, pure libmdf) compiled into its own test.
  mdf_add_test(test_stability SOURCES test_stability.cpp ${PROJECT_SOURCE_DIR}/libbake/src/report/stability.cpp
               LIBS mdf::mdf fmt::fmt)
  target_include_directories(test_stability PRIVATE ${PROJECT_SOURCE_DIR}/libbake/src)
endif()
