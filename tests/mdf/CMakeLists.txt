# libmdf's GoogleTest suite (MATH.md). Each program holds one subject;
# test_support.h has the quadrature and the chi-square machinery they share. Their own
# code integrates numerically: -O1 under the sanitizers too (MDF_TEST_OPTIMIZATION).
set(MDF_TEST_OPTIMIZATION -O1)
mdf_add_test(mdf_warp_test SOURCES warp_test.cpp LIBS mdf::mdf)
mdf_add_test(mdf_integral_test SOURCES integral_test.cpp LIBS mdf::mdf)
mdf_add_test(mdf_sampling_test SOURCES sampling_test.cpp LIBS mdf::mdf)
mdf_add_test(mdf_brdf_test SOURCES brdf_test.cpp LIBS mdf::mdf)
mdf_add_test(mdf_robustness_test SOURCES robustness_test.cpp LIBS mdf::mdf)
mdf_add_test(mdf_filtered_test SOURCES filtered_test.cpp LIBS mdf::mdf)
mdf_add_test(mdf_lut_test SOURCES lut_test.cpp LIBS mdf::mdf TBB::tbb)
