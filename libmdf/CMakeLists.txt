# libmdf: the mathematics of MATH.md. Pure: no I/O, no GL, no Embree.
add_library(mdf src/lut.cpp src/batch.cpp src/batch_avx2.cpp)
# The batch kernel alone is built for AVX2 and FMA, and batch.cpp calls it only where the
# CPU has them. No contraction into FMAs: its arithmetic rounds as the scalar path's does.
set_source_files_properties(src/batch_avx2.cpp PROPERTIES COMPILE_OPTIONS
                            "-mavx2;-mfma;-ffp-contract=off")
add_library(mdf::mdf ALIAS mdf)
target_include_directories(mdf PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mdf PUBLIC glm::glm TBB::tbb PRIVATE mdf_sleef mdf_warnings)
target_compile_features(mdf PUBLIC cxx_std_20)
