# CGAL: the periodic Lloyd relaxation of blue-noise pit placement (cgal/periodic_lloyd.h)
# and the LSCM charts of a mesh without UVs (cgal/uv_charts.h; its sparse solver is Eigen's).
add_library(mdf_cgal src/periodic_lloyd.cpp src/uv_charts.cpp)
add_library(mdf::cgal ALIAS mdf_cgal)
target_include_directories(mdf_cgal PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mdf_cgal PUBLIC mdf::geom PRIVATE CGAL::CGAL CGAL::Eigen3_support mdf_warnings)
# Two CGAL packages with nothing in common but the kernel: nothing to share in one unit.
set_target_properties(mdf_cgal PROPERTIES UNITY_BUILD OFF)
