# Embree 3: a triangle scene and its rays (embree/ray_scene.h). src/ray_scene_embree.cpp
# is the only source of mdfbake that includes Embree.
add_library(mdf_embree src/ray_scene_embree.cpp)
add_library(mdf::embree ALIAS mdf_embree)
target_include_directories(mdf_embree PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mdf_embree PRIVATE embree TBB::tbb mdf_warnings)
