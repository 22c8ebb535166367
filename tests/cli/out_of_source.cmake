# An out-of-source build of out_of_source/ (a copy of it under WORK, so that the test can
# touch its inputs) with each generator: the first build bakes into the binary directory;
# a second with nothing touched runs nothing; touching the normal map the scene reads (a
# file only the depfile names), then the scene, reruns the bake each time. Run by CTest:
# cmake -DMDFBAKE=<program> -DSOURCE=<this folder> -DWORK=<scratch dir> -P out_of_source.cmake
set(marker "mdfbake-oos: baking")

function(build dir expect what)
  execute_process(COMMAND "${CMAKE_COMMAND}" --build "${dir}" RESULT_VARIABLE status
                  OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${what}: the build failed (${status}):\n${out}${err}")
  endif()
  string(FIND "${out}" "${marker}" at)
  if(expect AND at EQUAL -1)
    message(FATAL_ERROR "${what}: the bake did not run:\n${out}")
  elseif(NOT expect AND NOT at EQUAL -1)
    message(FATAL_ERROR "${what}: the bake ran with nothing touched:\n${out}")
  endif()
endfunction()

# A modification time later than the outputs' (the build tools compare nanoseconds).
function(touch_later file)
  execute_process(COMMAND "${CMAKE_COMMAND}" -E sleep 0.05)
  execute_process(COMMAND "${CMAKE_COMMAND}" -E touch "${file}")
endfunction()

foreach(generator "Ninja" "Unix Makefiles")
  string(REPLACE " " "_" tag "${generator}")
  set(src "${WORK}/${tag}/src")
  set(bin "${WORK}/${tag}/build")
  file(REMOVE_RECURSE "${WORK}/${tag}")
  file(COPY "${SOURCE}/out_of_source/CMakeLists.txt" DESTINATION "${src}")
  file(WRITE "${src}/metal.toml"
       "[material]\nex = 100\ney = 10\n[[light]]\ndirection = [0, 0.5, 1]\nintensity = 2\n"
       "[normal_map]\nfile = \"maps/n.png\"\n"
       "[preview]\nsize = 16\ntechniques = \"nmap\"\n"
       "[outputs]\npreview = \"preview.png\"\n")
  execute_process(COMMAND "${MDFBAKE}" pits --quiet --size 16 --count 3 -o "${src}/maps/n.png"
                  RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "mdfbake pits failed: ${status}")
  endif()
  execute_process(COMMAND "${CMAKE_COMMAND}" -G "${generator}" -S "${src}" -B "${bin}"
                          "-DMDFBAKE=${MDFBAKE}" RESULT_VARIABLE status OUTPUT_QUIET)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "${generator}: cmake -S -B failed: ${status}")
  endif()

  build("${bin}" TRUE "${generator}, first build")
  foreach(file baked/manifest.json baked/preview.png metal.d)
    if(NOT EXISTS "${bin}/${file}")
      message(FATAL_ERROR "${generator}: the bake wrote no ${bin}/${file}")
    endif()
  endforeach()
  if(EXISTS "${src}/out" OR EXISTS "${src}/baked")
    message(FATAL_ERROR "${generator}: the bake wrote into the source tree")
  endif()
  file(READ "${bin}/metal.d" dep)
  string(FIND "${dep}" "maps/n.png" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${generator}: the depfile does not name the normal map:\n${dep}")
  endif()
  build("${bin}" FALSE "${generator}, second build")

  touch_later("${src}/maps/n.png")
  build("${bin}" TRUE "${generator}, the normal map touched")
  build("${bin}" FALSE "${generator}, after the normal map's rebuild")
  file(READ "${bin}/baked/preview.png" before HEX)
  # A new normal map (other pits): the bake reruns and the preview changes.
  execute_process(COMMAND "${MDFBAKE}" pits --quiet --size 16 --count 9 --seed 7 -o
                          "${src}/maps/n.png" RESULT_VARIABLE status)
  touch_later("${src}/maps/n.png")
  build("${bin}" TRUE "${generator}, a new normal map")
  file(READ "${bin}/baked/preview.png" after HEX)
  if(before STREQUAL after)
    message(FATAL_ERROR "${generator}: a new normal map left the preview as it was")
  endif()
  touch_later("${src}/metal.toml")
  build("${bin}" TRUE "${generator}, the scene touched")
  build("${bin}" FALSE "${generator}, after the scene's rebuild")
endforeach()
file(REMOVE_RECURSE "${WORK}")
