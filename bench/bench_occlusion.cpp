// The occlusion of a 2048² pit map, 64 rays a texel (render::ambientOcclusion, MATH.md
// section 10.9), against its target of at most 4 s on 2 cores. The map: bench_targets.sh's
// (4000 pits, radius 0.004 to 0.012, stretch 1 to 8, brushed, 2×2 sub-samples), drawn
// once before the timing. Prints the wall time of each of REPS runs, the best, and the
// map's mean and minimum occlusion (what an estimator change must keep).
//
//   bench_occlusion [SIDE] [RAYS] [THREADS] [REPS]     (defaults 2048 64 2 3)
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <vector>

#include "reference/occlusion.h"
#include "scratch/generate.h"
#include "scratch/raster.h"

int main(int argc, char** argv) {
  const int side = argc > 1 ? std::atoi(argv[1]) : 2048;
  const int rays = argc > 2 ? std::atoi(argv[2]) : 64;
  const int threads = argc > 3 ? std::atoi(argv[3]) : 2;
  const int reps = argc > 4 ? std::atoi(argv[4]) : 3;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
  scratch::PitDistribution d;
  d.radius = {0.004, 0.012, false};
  d.stretch = {1, 8, false};
  d.orientation = scratch::Orientation::Brushed;
  scratch::GenerateOptions g;
  g.count = 4000;
  const scratch::PitField field(scratch::generatePits(d, g));
  scratch::RasterOptions o;
  o.width = o.height = side;
  o.samples = 2;
  const scratch::RasterMaps maps = scratch::rasterize(field, o);
  const size_t flat = size_t(std::count(maps.height.begin(), maps.height.end(), 0.0f));
  std::printf("%d², %d rays a texel, %d threads; %.1f%% of the texels uncarved\n", side, rays,
              threads, 100.0 * double(flat) / double(maps.height.size()));
  render::OcclusionInput in;
  in.width = in.height = side;
  in.heights = maps.height.data();
  in.normals = maps.normal.data();
  in.rays = rays;
  if (std::getenv("OCCLUSION_EMBREE")) in.tracer = render::OcclusionTracer::Embree;
  double best = 1e30;
  std::vector<float> ao;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    ao = render::ambientOcclusion(in);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, s);
    std::printf("run %d: %.3f s\n", r + 1, s);
  }
  const double mean = std::accumulate(ao.begin(), ao.end(), 0.0) / double(ao.size());
  std::printf("best %.3f s (%.1f M rays/s); occlusion mean %.6f, min %.6f\n", best,
              double(ao.size()) * rays / best * 1e-6, mean,
              double(*std::min_element(ao.begin(), ao.end())));
  if (argc > 5) {  // the map's raw floats, to compare two builds texel by texel
    FILE* f = std::fopen(argv[5], "wb");
    if (f) {
      std::fwrite(ao.data(), sizeof(float), ao.size(), f);
      std::fclose(f);
    }
  }
}
