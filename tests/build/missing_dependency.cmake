# Configures the project in a scratch directory with one dependency hidden and checks
# that the configure step fails with a message naming the Debian package, not with a
# compiler error later. Run by CTest: cmake -DSOURCE=... -DWORK=... -P this file.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
execute_process(
  COMMAND ${CMAKE_COMMAND} -S "${SOURCE}" -B "${WORK}" -DCMAKE_DISABLE_FIND_PACKAGE_fmt=ON
          -DMDF_BUILD_TESTS=OFF -DMDF_BUILD_BENCH=OFF
  RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(REMOVE_RECURSE "${WORK}")
if(status EQUAL 0)
  message(FATAL_ERROR "configure succeeded although fmt was hidden")
endif()
string(FIND "${err}" "dependency 'fmt' not found" named)
string(FIND "${err}" "libfmt-dev" package)
if(named EQUAL -1 OR package EQUAL -1)
  message(FATAL_ERROR "the configure error does not name fmt and libfmt-dev:\n${err}")
endif()
message(STATUS "configure failed as it should:\n${err}")
