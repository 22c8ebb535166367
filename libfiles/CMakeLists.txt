# libfiles: the crash-safe file layer (files/atomic_file.h: temporaries renamed into place,
# output sets committed together, the registry of temporaries removed on a signal) and
# the one way to open an input (files/input_file.h). Everything that writes a file of
# mdfbake writes through it. POSIX only, no outside library.
add_library(mdf_files src/atomic_file.cpp src/input_file.cpp)
add_library(mdf::files ALIAS mdf_files)
target_include_directories(mdf_files PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_features(mdf_files PUBLIC cxx_std_20)
target_link_libraries(mdf_files PRIVATE mdf_warnings)
# Compiled position-independent: the program holds these objects for the OpenImageIO
# module (adapters/oiio) to resolve against.
set_target_properties(mdf_files PROPERTIES POSITION_INDEPENDENT_CODE ON)
