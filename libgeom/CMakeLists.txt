# libgeom: pure geometry of meshes, no I/O: the mesh type and its built-in shapes
# (geom/mesh.h), MikkTSpace tangents (geom/mesh_tangents.h, MATH.md section 12) and the
# stretch of a mesh's UVs (geom/mesh_uv.h, MATH.md section 14).
add_library(mdf_geom src/mesh.cpp src/mesh_tangents.cpp src/mesh_uv.cpp)
add_library(mdf::geom ALIAS mdf_geom)
target_include_directories(mdf_geom PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(mdf_geom PUBLIC cxx_std_20)
target_link_libraries(mdf_geom PRIVATE glm::glm mdf_warnings)
