# The file layer and the inputs: fault injection at every write point, special files,
# output sets, image read limits; mdfbake as a process: signals mid-write, standard
# output's errors, eval's streaming input.
mdf_add_test(test_io SOURCES test_file_layer.cpp test_image_read.cpp test_cli_robustness.cpp
             test_eval_reader.cpp test_input_faults.cpp ${PROJECT_SOURCE_DIR}/cli/eval_input.cpp
             ${PROJECT_SOURCE_DIR}/tests/render/lsan_options.cpp LIBS mdf::oiio fmt::fmt
             nlohmann_json::nlohmann_json)
target_include_directories(test_io PRIVATE ${PROJECT_SOURCE_DIR}/cli)
# ASan builds: OpenImageIO's leak on truncated PNGs is the library's (tests/fuzz/lsan.supp).
target_compile_definitions(test_io PRIVATE MDF_LSAN_SUPPRESSIONS="${PROJECT_SOURCE_DIR}/tests/fuzz/lsan.supp")
