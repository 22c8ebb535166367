# mdfbake as a build system's action: --list-inputs/--list-outputs against what a bake
# writes, --hermetic bakes byte for byte (test_lists.cpp); the Bazel rules
# (bazel/mdfbake.bzl) in Bazel's sandbox with its disk and remote caches, and the Ninja
# file of mdfbake emit (bazel_test.sh, skipped with a message where Bazel, nginx or ninja
# is missing).
mdf_add_test(test_bake_lists SOURCES test_lists.cpp
             LIBS tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
# Bazel and Ninja only drive mdfbake, which the Release run covers: not registered under
# the sanitizers, where a second run would double their share of the time of CI.
if(MDF_SANITIZE)
  return()
endif()
foreach(check "disk-cache;Bazel.DiskCacheHitsEveryActionAfterClean"
              "remote-cache;Bazel.SecondWorkspaceTakesEveryActionFromTheRemoteCache"
              "ninja;Ninja.RebakesExactlyTheSceneWhoseInputWasTouched")
  list(GET check 0 mode)
  list(GET check 1 name)
  add_test(NAME ${name}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bazel_test.sh ${mode} $<TARGET_FILE:mdfbake>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${mode})
  # 77: Bazel, nginx or ninja missing (the test says which); one Bazel at a time.
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 RESOURCE_LOCK bazel)
endforeach()
