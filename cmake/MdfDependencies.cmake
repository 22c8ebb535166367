# Every external dependency is found here, once. A missing one stops the configure step
# with the Debian package that provides it, instead of a compiler error later.
include_guard(GLOBAL)

set(MDF_SETUP_HINT "run scripts/setup.sh (or: sudo apt-get install")

macro(mdf_require package debian_package)
  find_package(${package} ${ARGN} QUIET)
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR
      "mdfbake: dependency '${package}' not found. It comes with the Debian package "
      "'${debian_package}': ${MDF_SETUP_HINT} ${debian_package})")
  endif()
endmacro()

mdf_require(glm libglm-dev)
mdf_require(TBB libtbb-dev)
mdf_require(fmt libfmt-dev)
mdf_require(CLI11 libcli11-dev)
mdf_require(tomlplusplus libtomlplusplus-dev)
mdf_require(nlohmann_json nlohmann-json3-dev)  # every JSON output (libbake, cli)
mdf_require(OpenEXR libopenexr-dev)
mdf_require(OpenImageIO libopenimageio-dev)
mdf_require(CGAL libcgal-dev)  # header-only; periodic Lloyd relaxation, LSCM UVs (adapters/cgal)
mdf_require(Eigen3 libeigen3-dev)  # CGAL's sparse solver of the LSCM UVs (adapters/cgal)
include(CGAL_Eigen3_support)
mdf_require(TinyGLTF libtinygltf-dev)  # glTF 2.0: the export stage's writer, the mesh reader (adapters/meshio)
mdf_require(tinyobjloader libtinyobjloader-dev)  # Wavefront OBJ meshes (adapters/meshio/src/mesh_file.cpp)
# SLEEF: the vector log and exp of libmdf's batch evaluator (libmdf/src/batch_avx2.cpp).
find_path(MDF_SLEEF_INCLUDE_DIR sleef.h)
find_library(MDF_SLEEF_LIBRARY sleef)
if(NOT MDF_SLEEF_INCLUDE_DIR OR NOT MDF_SLEEF_LIBRARY)
  message(FATAL_ERROR "mdfbake: dependency 'SLEEF' not found. It comes with the Debian package "
                      "'libsleef-dev': ${MDF_SETUP_HINT} libsleef-dev)")
endif()
add_library(mdf_sleef INTERFACE)
target_include_directories(mdf_sleef INTERFACE ${MDF_SLEEF_INCLUDE_DIR})
target_link_libraries(mdf_sleef INTERFACE ${MDF_SLEEF_LIBRARY})
# libsquish: BC4 and BC5 block compression of KTX2 textures (adapters/texture/src/texture_export.cpp).
find_path(MDF_SQUISH_INCLUDE_DIR squish.h)
find_library(MDF_SQUISH_LIBRARY squish)
if(NOT MDF_SQUISH_INCLUDE_DIR OR NOT MDF_SQUISH_LIBRARY)
  message(FATAL_ERROR "mdfbake: dependency 'libsquish' not found. It comes with the Debian package "
                      "'libsquish-dev': ${MDF_SETUP_HINT} libsquish-dev)")
endif()
add_library(mdf_squish INTERFACE)
target_include_directories(mdf_squish INTERFACE ${MDF_SQUISH_INCLUDE_DIR})
target_link_libraries(mdf_squish INTERFACE ${MDF_SQUISH_LIBRARY})
if(MDF_BUILD_TESTS)
  mdf_require(GTest libgtest-dev)
endif()
if(MDF_BUILD_BENCH)
  mdf_require(benchmark libbenchmark-dev)
endif()

# Debian 12's OpenImageIO config lists /usr/include/opencv4 among its include
# directories although libopenimageio-dev does not pull OpenCV in; CMake refuses a
# target with a missing include path. Keep only the directories that exist.
foreach(target OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${target})
    get_target_property(dirs ${target} INTERFACE_INCLUDE_DIRECTORIES)
    if(dirs)
      set(kept)
      foreach(dir IN LISTS dirs)
        if(EXISTS "${dir}" OR dir MATCHES "^\\$<")
          list(APPEND kept "${dir}")
        endif()
      endforeach()
      set_target_properties(${target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${kept}")
    endif()
  endif()
endforeach()

# The GL preview (adapters/gl/src/gl_*.cpp): OpenGL 4.5 core through OSMesa and/or EGL.
# Each backend is optional so that a Mesa without OSMesa (Mesa >= 25.1 removed it) builds
# with EGL alone; at least one is required. GL entry points are loaded at run time
# through the backend's GetProcAddress, so neither libGL nor libOpenGL is linked: only
# the headers (GL/glcorearb.h) are needed.
option(MDF_WITH_OSMESA "Build the OSMesa backend of mdfbake preview" ON)
option(MDF_WITH_EGL "Build the EGL backend of mdfbake preview (surfaceless Mesa or a device)" ON)
if(NOT MDF_WITH_OSMESA AND NOT MDF_WITH_EGL)
  message(FATAL_ERROR "mdfbake: MDF_WITH_OSMESA and MDF_WITH_EGL are both OFF; "
                      "mdfbake preview needs at least one GL backend")
endif()
find_path(MDF_GLCOREARB_INCLUDE_DIR GL/glcorearb.h)
if(NOT MDF_GLCOREARB_INCLUDE_DIR)
  message(FATAL_ERROR "mdfbake: GL/glcorearb.h not found. It comes with the Debian package "
                      "'libgl-dev': ${MDF_SETUP_HINT} libgl-dev)")
endif()
if(MDF_WITH_OSMESA)
  find_path(MDF_OSMESA_INCLUDE_DIR GL/osmesa.h)
  find_library(MDF_OSMESA_LIBRARY NAMES OSMesa OSMesa16 OSMesa32)
  if(NOT MDF_OSMESA_INCLUDE_DIR OR NOT MDF_OSMESA_LIBRARY)
    message(FATAL_ERROR
      "mdfbake: dependency 'OSMesa' not found. It comes with the Debian package "
      "'libosmesa6-dev': ${MDF_SETUP_HINT} libosmesa6-dev). A Mesa without OSMesa "
      "(25.1 or later): configure with -DMDF_WITH_OSMESA=OFF to build with EGL alone.")
  endif()
  add_library(mdf_osmesa INTERFACE)
  target_include_directories(mdf_osmesa INTERFACE ${MDF_OSMESA_INCLUDE_DIR})
  target_link_libraries(mdf_osmesa INTERFACE ${MDF_OSMESA_LIBRARY})
endif()
if(MDF_WITH_EGL)
  find_package(OpenGL QUIET COMPONENTS EGL)
  if(NOT TARGET OpenGL::EGL)
    message(FATAL_ERROR
      "mdfbake: dependency 'EGL' not found. It comes with the Debian packages "
      "'libegl-dev' and 'libegl-mesa0': ${MDF_SETUP_HINT} libegl-dev libegl-mesa0). "
      "Without EGL: configure with -DMDF_WITH_EGL=OFF to build with OSMesa alone.")
  endif()
endif()

# The reference renderer (adapters/embree/src/ray_scene_embree.cpp, the one file that calls
# Embree): Embree 3 (Embree 4 renamed its API; porting touches that file only).
option(MDF_WITH_EMBREE "Build the Embree reference renderer (mdfbake reference)" ON)
if(MDF_WITH_EMBREE)
  mdf_require(embree libembree-dev 3)
endif()
