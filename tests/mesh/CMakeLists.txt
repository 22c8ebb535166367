# Meshes from files and their tangents: MikkTSpace against analytic frames (plane,
# cylinder, sphere patch, mirrored UVs), the OBJ and glTF readers and their refusals,
# UVs made by LSCM and their stretch, zero-area UV charts, the physical size of the map
# (texel_density, tile_size), and mdfbake preview on a scene's [geometry] mesh.
mdf_add_test(mesh_test
  SOURCES test_tangents.cpp test_mesh_file.cpp test_mesh_cli.cpp test_mesh_uv.cpp
          test_mesh_physical.cpp
  LIBS mdf::bake mdf::meshio mdf::cgal mdf::scratch mdf::scene mdf::oiio TinyGLTF::TinyGLTF
       fmt::fmt nlohmann_json::nlohmann_json)
