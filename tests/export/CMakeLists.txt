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
  target_compile_definitions(${name} PRIVATE MDF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endfunction()

mdf_add_export_test(export_maps_test
  SOURCES test_roughness.cpp test_mips.cpp test_fit.cpp
  LIBS mdf::scratch TBB::tbb)

mdf_add_export_test(export_files_test
  SOURCES test_ktx2.cpp test_texture_export.cpp
  LIBS mdf::texture mdf::scratch mdf_squish Imath::Imath OpenImageIO::OpenImageIO TBB::tbb)

# The export stage (bake/export.h) in process and through mdfbake export and bake, a
# scene's mesh in its glTF read back by the mesh loader (adapters/meshio; the source mesh
# written by tinygltf); the Khronos glTF-Validator runs on its glTF where node and
# build/npm's gltf-validator are.
mdf_add_test(test_export_stage SOURCES test_export_stage.cpp test_targets.cpp test_file_surface.cpp
  LIBS mdf::bake mdf::scene mdf::scratch mdf::oiio mdf::meshio TinyGLTF::TinyGLTF
       OpenImageIO::OpenImageIO Imath::Imath TBB::tbb nlohmann_json::nlohmann_json)

# The ambient occlusion of a periodic height field (reference/occlusion.h) on Embree.
if(MDF_WITH_EMBREE)
  mdf_add_export_test(export_occlusion_test SOURCES test_occlusion.cpp
    LIBS mdf::reference mdf::oiio TBB::tbb)
endif()
