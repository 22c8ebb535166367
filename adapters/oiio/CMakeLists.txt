# OpenImageIO and OpenEXR: image files (oiio/image_io.h, oiio/image_stream.h), contact
# sheets (oiio/contact_sheet.h, oiio/canvas.h) and tiled mip-mapped OpenEXR
# (oiio/mipmapped_exr.h); a normal map's integrated height (oiio/fourier.h). The front
# (mdf_oiio) checks and writes through libfiles; every call into OpenImageIO is in the
# *_oiio.cpp sources behind src/oiio_backend.h.
add_library(mdf_oiio src/image_io.cpp src/image_stream.cpp src/contact_sheet.cpp src/mipmapped_exr.cpp
                     src/fourier.cpp)
add_library(mdf::oiio ALIAS mdf_oiio)
target_include_directories(mdf_oiio PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mdf_oiio PUBLIC mdf::files mdf::mdf PRIVATE mdf_warnings)
set_target_properties(mdf_oiio PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The codecs. A target with the property MDF_OIIO_MODULE (the mdfbake program) loads them
# at run time from the module mdfbake-oiio.so, built beside the program; every other
# target links them in. Why: see src/oiio_backend.h.
add_library(mdf_oiio_codecs OBJECT src/image_io_oiio.cpp src/image_stream_oiio.cpp src/contact_sheet_oiio.cpp
                                   src/mipmapped_exr_oiio.cpp src/fourier_oiio.cpp src/oiio_backend.cpp)
target_include_directories(mdf_oiio_codecs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                   $<TARGET_PROPERTY:mdf::files,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(mdf_oiio_codecs PRIVATE mdf::mdf OpenImageIO::OpenImageIO OpenEXR::OpenEXR mdf_warnings)
set_target_properties(mdf_oiio_codecs PROPERTIES POSITION_INDEPENDENT_CODE ON)
add_library(mdf_oiio_direct STATIC src/oiio_backend_direct.cpp $<TARGET_OBJECTS:mdf_oiio_codecs>)
target_include_directories(mdf_oiio_direct PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mdf_oiio_direct PUBLIC mdf_oiio PRIVATE mdf::mdf OpenImageIO::OpenImageIO
                                                              OpenEXR::OpenEXR mdf_warnings)
file(RELATIVE_PATH MDF_MODULE_DIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/mdfbake)
add_library(mdf_oiio_loader STATIC src/oiio_backend_loader.cpp)
target_include_directories(mdf_oiio_loader PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(mdf_oiio_loader PRIVATE MDF_MODULE_DIR="${MDF_MODULE_DIR}")
target_link_libraries(mdf_oiio_loader PUBLIC mdf_oiio PRIVATE ${CMAKE_DL_LIBS} mdf_warnings)
target_link_libraries(mdf_oiio INTERFACE
                      $<IF:$<BOOL:$<TARGET_PROPERTY:MDF_OIIO_MODULE>>,mdf_oiio_loader,mdf_oiio_direct>)
# The module: its references to the file layer and the front resolve against the program
# that loads it (ENABLE_EXPORTS there), so that both share one registry of temporaries.
add_library(mdfbake-oiio MODULE $<TARGET_OBJECTS:mdf_oiio_codecs>)
set_target_properties(mdfbake-oiio PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/cli)
target_link_libraries(mdfbake-oiio PRIVATE OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util OpenEXR::OpenEXR)
install(TARGETS mdfbake-oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/mdfbake)
