# Mesh files (meshio/mesh_file.h): OBJ through tinyobjloader, glTF 2.0 through tinygltf,
# checked, completed (normals, MikkTSpace tangents from libgeom) and packed; and the
# glTF 2.0 an export writes (meshio/gltf_writer.h).
add_library(mdf_meshio src/mesh_file.cpp src/gltf_writer.cpp)
add_library(mdf::meshio ALIAS mdf_meshio)
target_include_directories(mdf_meshio PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mdf_meshio PUBLIC mdf::geom mdf::files
                                 PRIVATE glm::glm fmt::fmt nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF
                                         tinyobjloader::tinyobjloader mdf_warnings)
