# librender: the adapters to the outside world. Each external library sits behind one
# small interface here (images: OpenImageIO; later GL, Embree, CGAL).
add_library(render src/atomic_file.cpp src/image_io.cpp)
add_library(mdf::render ALIAS render)
target_include_directories(render PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(render PUBLIC mdf::mdf PRIVATE OpenImageIO::OpenImageIO mdf_warnings)
