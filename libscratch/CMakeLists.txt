# libscratch: pit and scratch fields (MATH.md section 7), their placement and their
# rasterisation into in-memory maps. Pure: no I/O, no CGAL (blue-noise relaxation is a
# callback; cgal/periodic_lloyd.h provides it).
add_library(scratch src/pits.cpp src/generate.cpp src/raster.cpp)
add_library(mdf::scratch ALIAS scratch)
target_include_directories(scratch PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(scratch PUBLIC glm::glm TBB::tbb PRIVATE mdf_warnings)
target_compile_features(scratch PUBLIC cxx_std_20)
# sqrt without errno lets the raster's and the mip fit's inner loops vectorise; it changes no result
# (this is not fast-math: no reassociation, no contraction, IEEE semantics kept).
set_source_files_properties(src/raster.cpp src/fit_mips.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# Engine-ready maps (MATH.md section 10): unit normals with the widened lobe as
# exponents and as glTF roughness / anisotropy, and mip chains filtered for normals.
target_sources(scratch PRIVATE src/roughness.cpp src/mips.cpp src/fit.cpp src/fit_mips.cpp)
