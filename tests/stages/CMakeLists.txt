# libbake's preview, reference and report stages in process: their tables against the
# flags of mdfbake (one key a flag), the scene table and the flag giving the same request,
# byte-identical references, the preview's timing only on request, the report reusing a
# given reference. The GL stages make their own contexts (lsan_options.cpp as in
# tests/render).
if(MDF_WITH_EMBREE)
  mdf_add_test(test_render_stages SOURCES test_render_stages.cpp ${PROJECT_SOURCE_DIR}/tests/render/lsan_options.cpp
               LIBS mdf::bake mdf::scene mdf::oiio CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
  target_include_directories(test_render_stages PRIVATE ${PROJECT_SOURCE_DIR}/cli)
  target_compile_definitions(test_render_stages PRIVATE MDF_LSAN_SUPPRESSIONS="${PROJECT_SOURCE_DIR}/tests/lsan.supp")
endif()
