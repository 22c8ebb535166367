# Fuzz targets (docs/robustness.md). With MDF_FUZZ (preset fuzz: clang, libFuzzer, ASan,
# UBSan) each is a libFuzzer program fuzz_<name>, run by scripts/fuzz.sh; in every other
# build each becomes replay_<name>, a CTest test that feeds its seed corpus
# (tests/fuzz/<name>/) through the same LLVMFuzzerTestOneInput.
option(MDF_FUZZ "Build the libFuzzer targets (clang; see the fuzz preset)" OFF)
# The replays are off in the asan preset: scripts/fuzz.sh runs every seed corpus under
# ASan and UBSan already, as each libFuzzer run starts with its corpus.
option(MDF_FUZZ_REPLAY "Replay the seed corpora as CTest tests (builds without MDF_FUZZ)" ON)
if(NOT MDF_FUZZ AND NOT MDF_FUZZ_REPLAY)
  return()
endif()

# mdf_fuzz_target(NAME SOURCES a.cpp ... CORPUS dir LIBS ... DEFINITIONS ...)
function(mdf_fuzz_target name)
  cmake_parse_arguments(F "" "CORPUS" "SOURCES;LIBS;DEFINITIONS;INCLUDES" ${ARGN})
  if(MDF_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} ${F_SOURCES})
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe replay_${name})
    add_executable(${exe} ${F_SOURCES} replay_main.cpp)
    add_test(NAME Fuzz.Replay.${name} COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/${F_CORPUS})
    set_tests_properties(Fuzz.Replay.${name} PROPERTIES TIMEOUT 300)
  endif()
  # The leak checker (ASan builds) skips OpenImageIO's own PNG leak (lsan.supp).
  target_sources(${exe} PRIVATE ${PROJECT_SOURCE_DIR}/tests/render/lsan_options.cpp)
  target_compile_definitions(${exe} PRIVATE MDF_LSAN_SUPPRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
  target_link_libraries(${exe} PRIVATE ${F_LIBS} mdf_warnings)
  target_compile_definitions(${exe} PRIVATE ${F_DEFINITIONS})
  target_include_directories(${exe} PRIVATE ${F_INCLUDES})
endfunction()

# mdfbake eval's CSV reader.
mdf_fuzz_target(eval_csv SOURCES fuzz_eval_csv.cpp ${PROJECT_SOURCE_DIR}/cli/eval_input.cpp
                CORPUS eval_csv LIBS fmt::fmt INCLUDES ${PROJECT_SOURCE_DIR}/cli)
# readImage's decoder, one target per format mdfbake reads (normal maps, environment
# maps, LUTs).
foreach(format png exr tif)
  mdf_fuzz_target(image_${format} SOURCES fuzz_image_read.cpp CORPUS image_${format}
                  LIBS mdf::oiio DEFINITIONS MDF_FUZZ_FORMAT="${format}")
endforeach()
# loadMeshFile's readers, one target per format mdfbake reads as geometry.mesh: OBJ, and
# glTF (.gltf, or .glb for bytes that start with "glTF").
foreach(format obj gltf)
  mdf_fuzz_target(mesh_${format} SOURCES fuzz_mesh_read.cpp CORPUS mesh_${format}
                  LIBS mdf::meshio DEFINITIONS MDF_FUZZ_FORMAT="${format}")
endforeach()
# The scene loader (libscene): TOML text to a checked scene.
mdf_fuzz_target(scene_toml SOURCES fuzz_scene_toml.cpp CORPUS scene_toml LIBS mdf::scene)
# The bake's state reader (libbake's Plan): a state file of any bytes costs a rebake.
# The plan alone (plan.cpp and the file layer), not all of libbake: the fuzz build in CI
# (scripts/test.sh) then compiles neither the GL, CGAL nor Embree code.
find_package(PkgConfig REQUIRED)
pkg_check_modules(XXHASH_FUZZ REQUIRED IMPORTED_TARGET libxxhash)
mdf_fuzz_target(bake_state SOURCES fuzz_bake_state.cpp ${PROJECT_SOURCE_DIR}/libbake/src/plan.cpp
                CORPUS bake_state LIBS mdf::oiio PkgConfig::XXHASH_FUZZ nlohmann_json::nlohmann_json
                INCLUDES ${PROJECT_SOURCE_DIR}/libbake/include)
