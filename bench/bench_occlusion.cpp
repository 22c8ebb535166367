// The occlusion of a 2048² pit map, 64 rays a texel (render::ambientOcclusion, MATH.md
// section 10.9), against its target of at most 4 s on 2 cores: the horizons (64 azimuths,
// the shipped estimator) REPS times, then the rays marched (64 a texel; through Embree
// where OCCLUSION_EMBREE is set) once, in the same run. The map: bench_targets.sh's (4000
// pits, radius 0.004 to 0.012, stretch 1 to 8, brushed, 2×2 sub-samples), drawn once
// before the timing. Prints each run's wall and CPU seconds, the best, each map's mean and
// minimum occlusion, the rays' time over the horizons' and the RMSE between the two maps.
// OCCLUSION_HORIZON_ONLY skips the rays; OUT gets the horizons' raw floats.
//
//   bench_occlusion [SIDE] [RAYS] [THREADS] [REPS] [OUT]     (defaults 2048 64 2 3)
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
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
  // One estimator's best of `runs` (wall seconds, and CPU seconds of all threads).
  struct Timed {
    double wall = 1e30, cpu = 1e30;
    std::vector<float> ao;
  };
  const auto timed = [&](render::OcclusionTracer tracer, int runs, const char* name) {
    in.tracer = tracer;
    Timed t;
    for (int r = 0; r < runs; ++r) {
      const auto w0 = std::chrono::steady_clock::now();
      const std::clock_t c0 = std::clock();
      t.ao = render::ambientOcclusion(in);
      const double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      t.wall = std::min(t.wall, wall);
      t.cpu = std::min(t.cpu, cpu);
      std::printf("%s run %d: %.3f s wall, %.3f s CPU\n", name, r + 1, wall, cpu);
    }
    const double mean = std::accumulate(t.ao.begin(), t.ao.end(), 0.0) / double(t.ao.size());
    std::printf("%s best %.3f s wall, %.3f s CPU; occlusion mean %.6f, min %.6f\n", name, t.wall,
                t.cpu, mean, double(*std::min_element(t.ao.begin(), t.ao.end())));
    return t;
  };
  const Timed horizon = timed(render::OcclusionTracer::Horizon, reps, "horizon");
  if (argc > 5) {  // the horizons' raw floats, to compare two builds texel by texel
    FILE* f = std::fopen(argv[5], "wb");
    if (f) {
      std::fwrite(horizon.ao.data(), sizeof(float), horizon.ao.size(), f);
      std::fclose(f);
    }
  }
  if (std::getenv("OCCLUSION_HORIZON_ONLY")) return 0;
  const bool embree = std::getenv("OCCLUSION_EMBREE") != nullptr;
  const Timed cast =
      timed(embree ? render::OcclusionTracer::Embree : render::OcclusionTracer::March, 1,
            embree ? "embree" : "march");
  double squares = 0;
  for (size_t t = 0; t < horizon.ao.size(); ++t)
    squares += double(horizon.ao[t] - cast.ao[t]) * double(horizon.ao[t] - cast.ao[t]);
  std::printf("%s / horizon: %.1fx wall, %.1fx CPU; RMSE between them %.4f\n",
              embree ? "embree" : "march", cast.wall / horizon.wall, cast.cpu / horizon.cpu,
              std::sqrt(squares / double(horizon.ao.size())));
}
