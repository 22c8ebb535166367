# The adapters to the outside world: one folder, one target and one include prefix per
# outside library. Nothing above them calls those libraries directly.
add_subdirectory(oiio)     # OpenImageIO and OpenEXR: image files, contact sheets, mipped EXR
add_subdirectory(texture)  # KTX2 containers (written here: Debian has no libktx), BC4/BC5 (libsquish)
add_subdirectory(gl)       # OpenGL 4.5 core through OSMesa and/or EGL: the preview
add_subdirectory(meshio)   # tinyobjloader and tinygltf: mesh files
add_subdirectory(cgal)     # CGAL: periodic Lloyd relaxation, LSCM charts
if(MDF_WITH_EMBREE)
  add_subdirectory(embree)  # Embree 3: the reference's rays
endif()
