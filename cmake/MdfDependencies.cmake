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
mdf_require(OpenEXR libopenexr-dev)
mdf_require(OpenImageIO libopenimageio-dev)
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
