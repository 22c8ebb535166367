# mdfbake report end to end (libbake): numbers recomputed from the EXRs it wrote, the
# reference cache, bad input.
# The verdict (libbake/src/report/verdict.cpp, pure) and the plot's layout compiled into
# the test program.
set(report_sources test_verdict.cpp test_plot.cpp ${PROJECT_SOURCE_DIR}/libbake/src/report/verdict.cpp
                   ${PROJECT_SOURCE_DIR}/libbake/src/report/plot.cpp)
if(MDF_WITH_EMBREE)
  # mdfbake report end to end, and the stability sweep (stability.cpp, pure libmdf).
  list(APPEND report_sources test_report.cpp test_stability.cpp
       ${PROJECT_SOURCE_DIR}/libbake/src/report/stability.cpp)
endif()
mdf_add_test(report_test SOURCES ${report_sources}
             LIBS mdf::mdf mdf::oiio fmt::fmt OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
target_include_directories(report_test PRIVATE ${PROJECT_SOURCE_DIR}/libbake/src)
