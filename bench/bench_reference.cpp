// The reference renderer (render/reference.h) on a pitted plane:
//   - BM_BareIntersect1: the camera rays of the 512² view through RayScene::intersect
//     (one rtcIntersect1 each, behind the interface's virtual call), the same TBB tiles;
//   - BM_ReferenceRays: the reference's own rays (camera + shadow + environment) per
//     second, same geometry, same view; the ratio of the two is the shading's overhead;
//   - BM_Reference512x64: 512² at 64 spp, the time target (<= 60 s on 2 cores);
//   - BM_HeightGridMemory: Embree's bytes and the process's peak RSS for a 4096² grid.
// Run: build/<dir>/bench/bench_reference [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <numbers>

#include "../tests/reference/pit_fixture.h"
#include "reference/reference.h"

namespace {

using render::Vec3d;

// 400 round pits, radius 0.008 to 0.04 of the tile (log-uniform), depth ratio 0.3 to 1;
// the tessellation rule gives ceil(8 / 0.008) = 1000 cells across the tile.
struct PittedPlane {
  reference_test::RoundPitField field{reference_test::randomPits(400, 0.008, 0.04), 32};
  render::ReferenceScene scene;
  std::unique_ptr<render::RayScene> rays;

  PittedPlane() {
    scene.surface.field = field.surfaceField();
    scene.lobe = {200, 10};
    scene.camera.projection = render::Camera::Projection::Pinhole;
    scene.camera.position = Vec3d(0, -0.35, 0.6);
    scene.camera.target = Vec3d(0, 0, 0);
    scene.camera.up = Vec3d(0, 0, 1);
    scene.camera.fovY = 40;
    scene.directionalLights = {{Vec3d(-0.3, 0.6, 0.5), Vec3d(3)}};
    render::Environment env;
    env.image.width = 256;
    env.image.height = 128;
    env.image.channels = 3;
    env.image.pixels.resize(size_t(256) * 128 * 3);
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 256; ++x)
        for (int c = 0; c < 3; ++c)
          env.image.pixels[(size_t(y) * 256 + x) * 3 + c] = float(
              0.2 + 0.8 * std::pow(std::max(0.0, std::cos(std::numbers::pi * (y + 0.5) / 128)), 2) +
              0.3 * ((x / 16 + y / 16) % 2) * (c == 0 ? 1.0 : 0.5));
    scene.environment = std::move(env);
    rays = render::buildPlaneScene(scene.surface);
  }
};

// CPU seconds of the whole process (every thread): on a shared machine, rays per
// CPU-second compare the two loops where wall time mostly measures the neighbours.
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

PittedPlane& plane() {
  static PittedPlane p;
  return p;
}

void BM_BareIntersect1(benchmark::State& state) {
  PittedPlane& p = plane();
  const int size = 512;
  const double cpu0 = processCpuSeconds();
  for (auto _ : state) {
    std::atomic<uint64_t> hits{0};
    tbb::parallel_for(tbb::blocked_range2d<int>(0, size, 16, 0, size, 16),
                      [&](const tbb::blocked_range2d<int>& r) {
                        render::DenormalsOff ftz;
                        uint64_t local = 0;
                        for (int y = r.rows().begin(); y != r.rows().end(); ++y)
                          for (int x = r.cols().begin(); x != r.cols().end(); ++x) {
                            const render::Ray ray =
                                render::cameraRay(p.scene.camera, size, size, x + 0.5, y + 0.5);
                            local += p.rays->intersect(ray).hit;
                          }
                        hits += local;
                      });
    benchmark::DoNotOptimize(hits.load());
  }
  state.counters["rays/s"] =
      benchmark::Counter(double(size) * size, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rays/cpu-s"] =
      double(size) * size * double(state.iterations()) / (processCpuSeconds() - cpu0);
}
BENCHMARK(BM_BareIntersect1)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_ReferenceRays(benchmark::State& state) {
  PittedPlane& p = plane();
  render::ReferenceSettings st;
  st.width = st.height = 512;
  st.spp = 1;
  uint64_t rays = 0;
  double seconds = 0;
  const double cpu0 = processCpuSeconds();
  for (auto _ : state) {
    const render::ReferenceImage im = render::renderReference(p.scene, *p.rays, st);
    rays += im.stats.rays();
    seconds += im.stats.seconds;
    state.counters["camera"] = double(im.stats.cameraRays);
    state.counters["shadow"] = double(im.stats.shadowRays);
    state.counters["env"] = double(im.stats.environmentRays);
  }
  state.counters["rays/s"] = double(rays) / seconds;
  state.counters["rays/cpu-s"] = double(rays) / (processCpuSeconds() - cpu0);
}
BENCHMARK(BM_ReferenceRays)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_Reference512x64(benchmark::State& state) {
  PittedPlane& p = plane();
  render::ReferenceSettings st;
  st.width = st.height = 512;
  st.spp = 64;
  for (auto _ : state) {
    const double cpu0 = processCpuSeconds();
    const render::ReferenceImage im = render::renderReference(p.scene, *p.rays, st);
    state.counters["cpuSeconds"] = processCpuSeconds() - cpu0;
    state.counters["rays/s"] = double(im.stats.rays()) / im.stats.seconds;
    state.counters["rays"] = double(im.stats.rays());
  }
}
BENCHMARK(BM_Reference512x64)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

void BM_BuildPittedPlane(benchmark::State& state) {
  PittedPlane& p = plane();
  for (auto _ : state) {
    auto rays = render::buildPlaneScene(p.scene.surface);
    benchmark::DoNotOptimize(rays.get());
    state.counters["embreeMiB"] = double(rays->memoryBytes()) / (1 << 20);
  }
  state.counters["cells"] = double(p.scene.surface.cells());
}
BENCHMARK(BM_BuildPittedPlane)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

double peakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;  // Linux: KiB
}

void BM_HeightGridMemory(benchmark::State& state) {
  const int cells = int(state.range(0));
  PittedPlane& p = plane();
  render::PlaneSurface surface = p.scene.surface;
  surface.cellsPerTile = cells;
  for (auto _ : state) {
    const double before = peakRssMiB();
    const auto t0 = std::chrono::steady_clock::now();
    auto rays = render::buildPlaneScene(surface);
    state.counters["buildSeconds"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.counters["embreeMiB"] = double(rays->memoryBytes()) / (1 << 20);
    state.counters["peakRssGrowthMiB"] = peakRssMiB() - before;
    state.counters["bytesPerVertex"] =
        double(rays->memoryBytes()) / (double(cells + 1) * (cells + 1));
  }
}
BENCHMARK(BM_HeightGridMemory)->Arg(4096)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
