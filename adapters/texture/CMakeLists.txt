# Engine-ready texture containers: KTX2 (texture/ktx2.h, written here: Debian has no
# libktx) with BC4/BC5 blocks through libsquish (texture/texture_export.h).
add_library(mdf_texture src/ktx2.cpp src/texture_export.cpp)
add_library(mdf::texture ALIAS mdf_texture)
target_include_directories(mdf_texture PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mdf_texture PUBLIC mdf::oiio PRIVATE mdf::files Imath::Imath mdf_squish TBB::tbb mdf_warnings)
