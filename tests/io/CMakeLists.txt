# The file layer and the inputs: fault injection at every write point, special files,
# output sets, image read limits; mdfbake as a process: signals mid-write, standard
# output's errors, eval's streaming input.
mdf_add_test(test_io SOURCES test_file_layer.cpp test_image_read.cpp test_cli_robustness.cpp
             test_eval_reader.cpp ${PROJECT_SOURCE_DIR}/cli/eval_input.cpp LIBS mdf::render fmt::fmt)
target_include_directories(test_io PRIVATE ${PROJECT_SOURCE_DIR}/cli)
