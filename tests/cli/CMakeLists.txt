mdf_add_test(test_cli SOURCES test_eval.cpp test_lut.cpp test_man.cpp test_command_line.cpp LIBS mdf::mdf mdf::render)
target_link_libraries(test_cli PRIVATE util)  # forkpty
