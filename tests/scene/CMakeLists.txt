# libscene: the scene reader's errors and warnings, the parameter tables' typed values and
# their places, the man page's key lists against the tables.
mdf_add_test(test_scene SOURCES test_scene.cpp LIBS mdf::scene)
