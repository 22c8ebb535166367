# The file layer and the inputs: fault injection at every write point, special files,
# output sets, image read limits.
mdf_add_test(test_io SOURCES test_file_layer.cpp test_image_read.cpp LIBS mdf::render)
