# A project that bakes a material as a build step, as a CMake user's would: the scene and
# its normal map in the source tree, the bake's outputs in the binary directory, and the
# dependencies on the files the bake reads from mdfbake's depfile. Configured by
# out_of_source.cmake with -DMDFBAKE=<the program>.
cmake_minimum_required(VERSION 3.20)  # DEPFILE with the Makefile generators too
project(baked_metal NONE)

set(baked ${CMAKE_CURRENT_BINARY_DIR}/baked)
add_custom_command(
  OUTPUT ${baked}/manifest.json
  COMMAND ${MDFBAKE} bake --quiet -o ${baked} --depfile ${CMAKE_CURRENT_BINARY_DIR}/metal.d
          --depfile-target baked/manifest.json ${CMAKE_CURRENT_SOURCE_DIR}/metal.toml
  DEPFILE ${CMAKE_CURRENT_BINARY_DIR}/metal.d
  COMMENT "mdfbake-oos: baking metal.toml"
  VERBATIM)
add_custom_target(material ALL DEPENDS ${baked}/manifest.json)
