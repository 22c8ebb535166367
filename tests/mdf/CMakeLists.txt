# libmdf's GoogleTest suite (MATH.md). Each source holds one subject;
# test_support.h has the quadrature and the chi-square machinery they share. Their own
# code integrates numerically: -O1 under the sanitizers too (MDF_TEST_OPTIMIZATION).
set(MDF_TEST_OPTIMIZATION -O1)
mdf_add_test(mdf_test
  SOURCES warp_test.cpp integral_test.cpp sampling_test.cpp brdf_test.cpp robustness_test.cpp
          filtered_test.cpp lut_test.cpp
  LIBS mdf::mdf TBB::tbb)
