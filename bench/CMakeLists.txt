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
