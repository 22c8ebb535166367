# Engine-ready outputs: unit normals with the widened lobe, mip chains filtered for
# normals (libscratch), and their encoders (adapters/texture: KTX2, BC4/BC5,
# tiled mip-mapped EXR). These programs test libraries only and do not need mdfbake.
# Their own code compares maps texel by texel: -O1 under the sanitizers too.
set(MDF_TEST_OPTIMIZATION -O1)
function(mdf_add_export_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${T_LIBS} mdf_warnings)
  target_compile_options(${name} PRIVATE ${MDF_TEST_OPTIMIZATION})
  set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  target_compile_definitions(${name} PRIVATE MDF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endfunction()

# The lobes, mips and fits (libscratch), the encoders (adapters/texture) and, with Embree,
# the ambient occlusion of a periodic height field (reference/occlusion.h).
set(export_sources test_roughness.cpp test_mips.cpp test_fit.cpp test_fit_mips.cpp test_ktx2.cpp
                   test_texture_export.cpp)
set(export_libs mdf::texture mdf::scratch mdf_squish Imath::Imath OpenImageIO::OpenImageIO TBB::tbb)
if(MDF_WITH_EMBREE)
  list(APPEND export_sources test_occlusion.cpp)
  list(APPEND export_libs mdf::reference mdf::oiio)
endif()
mdf_add_export_test(export_test SOURCES ${export_sources} LIBS ${export_libs})

# The export stage (bake/export.h) in process and through mdfbake export and bake, a
# scene's mesh in its glTF read back by the mesh loader (adapters/meshio; the source mesh
# written by tinygltf); the Khronos glTF-Validator runs on its glTF where node and
# build/npm's gltf-validator are.
mdf_add_test(test_export_stage SOURCES test_export_stage.cpp test_targets.cpp test_file_surface.cpp
  LIBS mdf::bake mdf::scene mdf::scratch mdf::oiio mdf::meshio TinyGLTF::TinyGLTF
       OpenImageIO::OpenImageIO Imath::Imath TBB::tbb nlohmann_json::nlohmann_json)
