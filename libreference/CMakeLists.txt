# libreference: the reference renderer (reference/reference.h): Ashikhmin–Shirley in the
# frame of the analytic height field's normal, direct and environment light, one bounce,
# on the plane, sphere, torus and carved surfaces (MATH.md section 13), with binned
# queries of a pit field (reference/reference_pits.h). Its rays are traced through
# embree/ray_scene.h, the one interface to Embree (adapters/embree).
add_library(mdf_reference src/occlusion.cpp src/occlusion_horizon.cpp src/reference.cpp src/reference_curved.cpp src/reference_pits.cpp)
add_library(mdf::reference ALIAS mdf_reference)
target_include_directories(mdf_reference PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mdf_reference PUBLIC mdf::embree mdf::oiio mdf::mdf mdf::scratch TBB::tbb
                                    PRIVATE mdf_sleef mdf_warnings)
