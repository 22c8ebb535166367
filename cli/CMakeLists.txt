# The mdfbake program: subcommands on top of libmdf, libscratch and librender.
add_executable(mdfbake main.cpp common.cpp cmd_eval.cpp cmd_lut.cpp)
target_compile_definitions(mdfbake PRIVATE MDFBAKE_VERSION="${PROJECT_VERSION}")
target_link_libraries(mdfbake PRIVATE mdf::mdf mdf::render CLI11::CLI11 fmt::fmt TBB::tbb mdf_warnings)
install(TARGETS mdfbake RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
