# `cmake --install` into a fresh prefix: the program, its image module and the man page
# land where `man mdfbake` finds them (man(1) derives PREFIX/share/man from PREFIX/bin on
# the PATH). Run by CTest: cmake -DBUILD=<build dir> -DWORK=<scratch dir> -P install.cmake
file(REMOVE_RECURSE "${WORK}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD}" --prefix "${WORK}"
                RESULT_VARIABLE status OUTPUT_QUIET)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${status}")
endif()
foreach(file bin/mdfbake share/man/man1/mdfbake.1 lib/mdfbake/mdfbake-oiio.so)
  if(NOT EXISTS "${WORK}/${file}")
    message(FATAL_ERROR "cmake --install wrote no ${file}")
  endif()
endforeach()
execute_process(COMMAND "${WORK}/bin/mdfbake" --version RESULT_VARIABLE status OUTPUT_QUIET)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "the installed mdfbake --version exited ${status}")
endif()
# The installed program writes a PNG: it finds its image module from where it was put.
execute_process(COMMAND "${WORK}/bin/mdfbake" pits --quiet --size 16 --count 3 -o "${WORK}/n.png"
                RESULT_VARIABLE status)
if(NOT status EQUAL 0 OR NOT EXISTS "${WORK}/n.png")
  message(FATAL_ERROR "the installed mdfbake could not write a PNG: ${status}")
endif()
find_program(MAN man)
if(MAN)
  set(ENV{PATH} "${WORK}/bin:$ENV{PATH}")
  unset(ENV{MANPATH})
  execute_process(COMMAND "${MAN}" -w mdfbake OUTPUT_VARIABLE page RESULT_VARIABLE status
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT status EQUAL 0 OR NOT page STREQUAL "${WORK}/share/man/man1/mdfbake.1")
    message(FATAL_ERROR "man -w mdfbake found '${page}' (${status}), not the installed page")
  endif()
endif()
file(REMOVE_RECURSE "${WORK}")
