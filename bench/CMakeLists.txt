# Google Benchmark programs (scripts/bench.sh builds Release and runs them; results in
# docs/benchmarks.md). Timings live here, never in pass/fail tests.
add_executable(bench_mdf bench_mdf.cpp)
target_link_libraries(bench_mdf PRIVATE mdf::mdf benchmark::benchmark mdf_warnings)

add_executable(bench_lut bench_lut.cpp)
target_link_libraries(bench_lut PRIVATE mdf::mdf benchmark::benchmark TBB::tbb mdf_warnings)

# Diagnostic prototype (not a libmdf benchmark): the cost of the libm functions libmdf
# is built from. Not built by default: cmake --build <dir> --target proto_math
add_executable(proto_math EXCLUDE_FROM_ALL proto_math.cpp)
target_link_libraries(proto_math PRIVATE benchmark::benchmark mdf_warnings)

# PROTOTYPE (not built by default): lookupLut with the proposed change L1, timed against
# libmdf's in the same run; proto_lut --check compares the two. See docs/benchmarks.md.
add_executable(proto_lut EXCLUDE_FROM_ALL proto_lut.cpp)
target_link_libraries(proto_lut PRIVATE mdf::mdf benchmark::benchmark TBB::tbb mdf_warnings)

# DIAGNOSTIC (not built by default): a fixed sweep of libmdf evaluations for callgrind's
# instruction counts, which a loaded machine does not disturb.
add_executable(proto_count EXCLUDE_FROM_ALL proto_count.cpp)
target_link_libraries(proto_count PRIVATE mdf::mdf benchmark::benchmark mdf_warnings)

# The Embree reference renderer: ray rate against bare intersection, 512² at 64 spp, the
# memory of a 4096² height grid. Results: docs/benchmarks.md, section "reference".
if(MDF_WITH_EMBREE)
  add_executable(bench_reference bench_reference.cpp)
  target_link_libraries(bench_reference PRIVATE mdf::reference benchmark::benchmark TBB::tbb mdf_warnings)
endif()

# Pit maps (libscratch): the field at 1024² to 4096², 1 000 to 1 000 000 pits, and the
# placement (random, blue noise through CGAL). Results: docs/benchmarks.md, section "pits".
add_executable(bench_pits bench_pits.cpp)
target_link_libraries(bench_pits PRIVATE mdf::scratch mdf::cgal benchmark::benchmark TBB::tbb mdf_warnings)

# Engine-ready exports: a 4096² normal map to BC5 KTX2 with every mip, and its tiled
# mip-mapped EXR beside maketx's. Results: docs/benchmarks.md, section "export".
add_executable(bench_export bench_export.cpp)
target_link_libraries(bench_export PRIVATE mdf::texture mdf::scratch OpenImageIO::OpenImageIO benchmark::benchmark
                                           mdf_warnings)
# The same EXR export as a whole process, to time beside maketx's (bench/export_exr.cpp).
add_executable(export_exr export_exr.cpp)
target_link_libraries(export_exr PRIVATE mdf::texture mdf::scratch OpenImageIO::OpenImageIO mdf_warnings)

# Meshes from files: load plus MikkTSpace tangents of 1 M triangles, OBJ and glb; UVs
# by LSCM charts for 100 k triangles. Results: docs/benchmarks.md, section "meshes".
add_executable(bench_mesh bench_mesh.cpp)
target_link_libraries(bench_mesh PRIVATE mdf::meshio mdf::cgal TinyGLTF::TinyGLTF benchmark::benchmark
                                         mdf_warnings)

# The maps fitted for a stock engine: a 2048² map with its mips (MATH.md section 17).
# Results: docs/benchmarks.md, section "fit".
add_executable(bench_fit bench_fit.cpp)
target_link_libraries(bench_fit PRIVATE mdf::scratch benchmark::benchmark TBB::tbb mdf_warnings)
# The occlusion of a 2048² pit map, 64 rays a texel (the horizons, then the march in the same
# run), against its target of 4 s on 2 cores.
# Results: docs/benchmarks.md, section "engine targets".
if(MDF_WITH_EMBREE)
  add_executable(bench_occlusion bench_occlusion.cpp)
  target_link_libraries(bench_occlusion PRIVATE mdf::reference mdf::scratch TBB::tbb mdf_warnings)
endif()
