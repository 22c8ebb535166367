mdf_add_test(test_cli SOURCES test_eval.cpp test_lut.cpp test_man.cpp LIBS mdf::mdf mdf::render)
