// Engine-ready exports against their targets: a 4096² normal map to a BC5 KTX2 with
// every mip level in at most 2 s on the 2 cores, and its tiled mip-mapped OpenEXR in at
// most 1.2× the time of `maketx` (Debian openimageio-tools) on the same image, timed
// side by side in this one program. Results: docs/benchmarks.md, section "export".
//
// The map: `mdfbake pits --preset fig4-brushed`'s distribution (500 scratches, radius
// 0.002 to 0.004, stretch 25 to 60 along u) at 4096², 2×2 sub-samples, unit normals;
// rasterised once before the timings and written as a 32-bit float RGB OpenEXR (the
// input both exr/ and maketx/ read).
//
// Families (wall-clock time, UseRealTime; items = base texels; cpu_s = CPU seconds of
// every thread per iteration, from getrusage, maketx's as a child: on a loaded machine
// wall times grow, and cpu_s / 2 is what 2 free cores would take at best):
//   ktx2-bc5/4096          mips (normals only, box), BC5 of every level, the file written
//   mips/4096              the mip chain alone (normals only, box)
//   bc5/4096               BC5 of the base level alone (libsquish, block rows in parallel)
//   exr/4096               read the input, mips, tiled mip-mapped EXR (half, zip, 64²)
//   maketx/4096            maketx on the same input to the same kind of file (a process:
//                          its start is in the time)
// The input and outputs are in $TMPDIR (default /tmp)/mdf_bench_export, removed at exit.
#include <benchmark/benchmark.h>

#include <OpenImageIO/imageio.h>
#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "scratch/generate.h"
#include "scratch/mips.h"
#include "scratch/raster.h"
#include "texture/ktx2.h"
#include "texture/texture_export.h"

namespace {

namespace fs = std::filesystem;

constexpr int kSide = 4096;

fs::path workDir() {
  static const fs::path d = [] {
    const char* t = std::getenv("TMPDIR");
    fs::path p = fs::path(t && *t ? t : "/tmp") / "mdf_bench_export";
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// The base map, made once.
const scratch::SurfaceMap& baseMap() {
  static const scratch::SurfaceMap m = [] {
    scratch::PitDistribution d;
    d.radius = {0.002, 0.004, false};
    d.depth = {0.5, 1, false};
    d.stretch = {25, 60, false};
    d.orientation = scratch::Orientation::Brushed;
    d.jitter = {-2 * std::numbers::pi / 180, 2 * std::numbers::pi / 180, false};
    scratch::GenerateOptions g;
    g.count = 500;
    const scratch::PitField field(scratch::generatePits(d, g));
    scratch::RasterOptions o;
    o.width = o.height = kSide;
    o.samples = 2;
    o.wantHeight = false;
    return scratch::surfaceFromRaster(scratch::rasterize(field, o));
  }();
  return m;
}

fs::path inputExr() {
  static const fs::path p = [] {
    const fs::path f = workDir() / "normal_4096.exr";
    const scratch::SurfaceMap& m = baseMap();
    auto out = OIIO::ImageOutput::create(f.string());
    OIIO::ImageSpec spec(m.width, m.height, 3, OIIO::TypeDesc::FLOAT);
    spec.attribute("compression", "zip");
    if (!out || !out->open(f.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::FLOAT, m.normal.data()) || !out->close())
      throw std::runtime_error("bench_export: cannot write " + f.string());
    return f;
  }();
  return p;
}

// CPU seconds of this process's threads (or of its finished children).
double cpuSeconds(int who = RUSAGE_SELF) {
  rusage u{};
  getrusage(who, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void setCpu(benchmark::State& state, double seconds) {
  state.counters["cpu_s"] = benchmark::Counter(seconds, benchmark::Counter::kAvgIterations);
}

render::MipChainView views(const std::vector<scratch::SurfaceMap>& levels) {
  render::MipChainView v;
  for (const auto& l : levels) v.push_back({l.width, l.height, 3, l.normal.data()});
  return v;
}

scratch::SurfaceMap normalsOnly() {
  scratch::SurfaceMap m;
  m.width = baseMap().width;
  m.height = baseMap().height;
  m.normal = baseMap().normal;
  return m;
}

void ktx2Bc5(benchmark::State& state) {
  const fs::path out = workDir() / "normal_bc5.ktx2";
  double cpu = 0;
  for (auto _ : state) {
    state.PauseTiming();
    scratch::SurfaceMap base = normalsOnly();
    state.ResumeTiming();
    const double c0 = cpuSeconds();
    const auto levels = scratch::surfaceMips(std::move(base));
    render::ktx2::write(out, render::normalTexture(views(levels), render::NormalEncoding::Bc5,
                                                   {{"mdfbake.source", "bench_export"}}));
    cpu += cpuSeconds() - c0;
  }
  setCpu(state, cpu);
  state.SetItemsProcessed(state.iterations() * int64_t(kSide) * kSide);
}

void mips(benchmark::State& state) {
  double cpu = 0;
  for (auto _ : state) {
    state.PauseTiming();
    scratch::SurfaceMap base = normalsOnly();
    state.ResumeTiming();
    const double c0 = cpuSeconds();
    benchmark::DoNotOptimize(scratch::surfaceMips(std::move(base)));
    cpu += cpuSeconds() - c0;
  }
  setCpu(state, cpu);
  state.SetItemsProcessed(state.iterations() * int64_t(kSide) * kSide);
}

void bc5(benchmark::State& state) {
  const scratch::SurfaceMap& m = baseMap();
  const double c0 = cpuSeconds();
  for (auto _ : state)
    benchmark::DoNotOptimize(render::encodeNormals({m.width, m.height, 3, m.normal.data()},
                                                   render::NormalEncoding::Bc5));
  setCpu(state, cpuSeconds() - c0);
  state.SetItemsProcessed(state.iterations() * int64_t(kSide) * kSide);
}

void exr(benchmark::State& state) {
  const fs::path in = inputExr(), out = workDir() / "normal_mip_mdfbake.exr";
  const double c0 = cpuSeconds();
  for (auto _ : state) {
    auto input = OIIO::ImageInput::open(in.string());
    if (!input) throw std::runtime_error("bench_export: cannot read " + in.string());
    scratch::SurfaceMap base;
    base.width = input->spec().width;
    base.height = input->spec().height;
    base.normal.resize(size_t(base.width) * size_t(base.height) * 3);
    input->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, base.normal.data());
    input->close();
    const auto levels = scratch::surfaceMips(std::move(base));
    render::writeMipmappedExr(out, views(levels));
  }
  setCpu(state, cpuSeconds() - c0);
  state.SetItemsProcessed(state.iterations() * int64_t(kSide) * kSide);
}

void maketx(benchmark::State& state) {
  const fs::path in = inputExr(), out = workDir() / "normal_mip_maketx.exr";
  const std::string cmd =
      "maketx " + in.string() + " -o " + out.string() +
      " --filter box --wrap periodic -d half --compression zip --tile 64 64 > /dev/null 2>&1";
  const double c0 = cpuSeconds(RUSAGE_CHILDREN);
  for (auto _ : state)
    if (std::system(cmd.c_str()) != 0) {
      state.SkipWithError("maketx failed or is not installed (Debian openimageio-tools)");
      break;
    }
  setCpu(state, cpuSeconds(RUSAGE_CHILDREN) - c0);
  state.SetItemsProcessed(state.iterations() * int64_t(kSide) * kSide);
}

}  // namespace

BENCHMARK(ktx2Bc5)
    ->Name("ktx2-bc5/4096")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(mips)->Name("mips/4096")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(bc5)->Name("bc5/4096")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
// exr and maketx: three repetitions each; run with --benchmark_enable_random_interleaving
// so that a drift of the machine's speed touches both.
BENCHMARK(exr)
    ->Name("exr/4096")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);
BENCHMARK(maketx)
    ->Name("maketx/4096")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1)
    ->Repetitions(3);

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(workDir(), ec);
  return 0;
}
