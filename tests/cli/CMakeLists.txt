mdf_add_test(test_cli SOURCES test_eval.cpp test_lut.cpp test_man.cpp test_command_line.cpp
             test_out_dir.cpp test_scene_messages.cpp LIBS mdf::mdf mdf::oiio nlohmann_json::nlohmann_json)
target_link_libraries(test_cli PRIVATE util)  # forkpty

# cmake --install puts the program and the man page where `man mdfbake` finds them.
add_test(NAME Cli.InstallPutsTheProgramAndTheManPageWhereManFindsThem
         COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install-test -P
                 ${CMAKE_CURRENT_SOURCE_DIR}/install.cmake)

# An out-of-source CMake build that bakes through the depfile, rebuilt after touching one
# input (out_of_source.cmake). It tests CMake's use of the depfile, which the Release run
# covers: not registered under the sanitizers.
if(NOT MDF_SANITIZE)
  add_test(NAME Cli.OutOfSourceCMakeBuildRebakesThroughTheDepfile
           COMMAND ${CMAKE_COMMAND} -DMDFBAKE=$<TARGET_FILE:mdfbake>
                   -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/out-of-source-test -P
                   ${CMAKE_CURRENT_SOURCE_DIR}/out_of_source.cmake)
endif()
