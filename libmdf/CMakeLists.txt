# libmdf: the mathematics of MATH.md. Pure: no I/O, no GL, no Embree.
add_library(mdf src/lut.cpp)
add_library(mdf::mdf ALIAS mdf)
target_include_directories(mdf PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mdf PUBLIC glm::glm TBB::tbb PRIVATE mdf_warnings)
target_compile_features(mdf PUBLIC cxx_std_20)
