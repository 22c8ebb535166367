# Meshes from files and their tangents: MikkTSpace against analytic frames (plane,
# cylinder, sphere patch, mirrored UVs), the OBJ and glTF readers and their refusals,
# and mdfbake preview on a scene's [geometry] mesh.
mdf_add_test(mesh_test SOURCES test_tangents.cpp test_mesh_file.cpp LIBS mdf::render_mesh TinyGLTF::TinyGLTF)
mdf_add_test(mesh_cli_test SOURCES test_mesh_cli.cpp LIBS mdf::render TinyGLTF::TinyGLTF fmt::fmt)
