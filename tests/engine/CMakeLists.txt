# three.js in headless Chromium on the glTF that mdfbake bake exports, against the
# preview's gltf-aniso (test_three_engine.cpp; the page and its driver are engine.html,
# engine.js and render.mjs here). One CTest test runs the whole program, so that its tests
# share one set of bakes and one browser process. Skipped where node, Chromium or
# build/npm's three and puppeteer-core are missing. Not built under the sanitizers: the
# program only drives mdfbake and the browser, which the Release run covers, and a second
# run would double its share of the time of CI.
if(MDF_SANITIZE)
  return()
endif()
add_executable(test_three_engine test_three_engine.cpp)
target_link_libraries(test_three_engine PRIVATE GTest::gtest_main mdf::oiio
                      OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json mdf_warnings)
target_compile_definitions(test_three_engine PRIVATE MDF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                     MDFBAKE_EXE="$<TARGET_FILE:mdfbake>")
target_compile_options(test_three_engine PRIVATE ${MDF_TEST_OPTIMIZATION})
add_dependencies(test_three_engine mdfbake)
add_test(NAME Engine.ThreeJsAgainstGltfAniso COMMAND test_three_engine)
set_tests_properties(Engine.ThreeJsAgainstGltfAniso PROPERTIES
                     SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" TIMEOUT 300)
