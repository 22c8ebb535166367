include(GoogleTest)

# mdf_add_test(NAME SOURCES a.cpp b.cpp LIBS mdf::mdf ...): one GoogleTest program,
# its tests discovered by CTest.
#
# Like the program, a test loads OpenImageIO from the module mdfbake-oiio.so on its first
# image (adapters/oiio/src/oiio_backend.h), linked beside it: CTest starts a process per
# test, and OpenImageIO's 260 shared libraries would otherwise cost every one of them
# about 0.3 s before its first line (1 s under ASan).
function(mdf_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${T_LIBS} mdf::oiio mdf_warnings)
  target_compile_options(${name} PRIVATE ${MDF_TEST_OPTIMIZATION})
  # All of a program's sources compiled as one unit: they share gtest's, fmt's and the
  # libraries' headers, whose inline code would otherwise be compiled once a source.
  set_target_properties(${name} PROPERTIES MDF_OIIO_MODULE ON ENABLE_EXPORTS ON UNITY_BUILD ON
                                           UNITY_BUILD_BATCH_SIZE 0)
  target_sources(${name} PRIVATE $<TARGET_OBJECTS:mdf_files> $<TARGET_OBJECTS:mdf_oiio>)
  add_dependencies(${name} mdfbake-oiio)
  add_custom_command(TARGET ${name} POST_BUILD
                     COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:mdfbake-oiio>
                             $<TARGET_FILE_DIR:${name}>/mdfbake-oiio.so VERBATIM)
  target_compile_definitions(${name} PRIVATE MDF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             MDFBAKE_EXE="$<TARGET_FILE:mdfbake>")
  add_dependencies(${name} mdfbake)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(mdf)  # libmdf
add_subdirectory(cli)  # the mdfbake program, end to end
add_subdirectory(scene)  # libscene: scene errors and warnings, parameter tables
add_subdirectory(scratch)  # libscratch, the Lloyd adapter and mdfbake pits
add_subdirectory(render)  # the GL preview: contexts, GLSL against libmdf, goldens

# The configure step names the Debian package of a missing dependency.
add_test(NAME Build.MissingDependencyNamesThePackage
         COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/missing-dependency -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/build/missing_dependency.cmake)
add_subdirectory(reference)  # the Embree reference renderer
add_subdirectory(report)  # mdfbake report
add_subdirectory(bake)  # mdfbake bake
add_subdirectory(bazel)  # mdfbake bake as a build action: lists, hermetic, Bazel, Ninja
add_subdirectory(export)  # engine-ready outputs: unit normals, roughness, mips, KTX2, EXR
add_subdirectory(stages)  # libbake's preview, reference and report stages
add_subdirectory(io)  # the file layer and inputs: faults at every write point, signals, limits
add_subdirectory(mesh)  # meshes from files, MikkTSpace tangents, preview on a mesh
add_subdirectory(engine)  # three.js in headless Chromium on the exported glTF, against gltf-aniso
add_subdirectory(fuzz)  # fuzz targets, and the replay of their seed corpora (tests/fuzz/*/)
