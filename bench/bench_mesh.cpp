// Load plus MikkTSpace tangents of a 1 M-triangle mesh (target: <= 1.5 s on 2 cores):
// a 708 x 707 grid of a wavy sheet (1 000 912 triangles) written once as OBJ and as
// .glb without tangents (and as .gltf, its buffer a data: URI or a .bin beside it), then
// read by render::loadMeshFile; generateTangents alone; the glTF buffer listing alone.
// And UVs made by LSCM charts (render::generateUvs, target: <= 5 s for 100 k
// triangles on 2 cores): a sphere of 100 480 triangles (many charts) and a wavy sheet of
// 100 352 (one chart, one large solve).
// Results: docs/benchmarks.md, section "meshes".
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "../tests/mesh/mesh_writers.h"
#include "cgal/uv_charts.h"
#include "geom/mesh_tangents.h"
#include "geom/mesh_uv.h"
#include "meshio/mesh_file.h"

namespace {

namespace fs = std::filesystem;

// The files, written on first use and removed at exit.
struct Files {
  fs::path dir;
  ~Files() { fs::remove_all(dir); }
};

const fs::path& files() {
  static const Files f{[] {
    const fs::path d =
        fs::temp_directory_path() / ("mdfbake-bench-mesh-" + std::to_string(::getpid()));
    fs::create_directories(d);
    testing_mesh::Soup s = testing_mesh::gridPlane(708, 707);
    for (size_t i = 0; i < s.p.size(); i += 3)
      s.p[i + 2] = 0.05f * std::sin(7 * s.p[i]) * std::cos(5 * s.p[i + 1]);
    s.n.clear();  // normals from the faces
    s.t.clear();  // tangents by MikkTSpace
    testing_mesh::writeObj(d / "sheet.obj", {{"sheet", s}});
    testing_mesh::writeGltf(d / "sheet.glb", {{"sheet", s}}, true);
    testing_mesh::writeGltf(d / "sheet.gltf", {{"sheet", s}}, false);  // a data: URI
    testing_mesh::writeGltf(d / "sheet-bin.gltf", {{"sheet", s}}, false, "sheet.bin");
    return d;
  }()};
  return f.dir;
}

void BM_LoadWithTangents(benchmark::State& state, const char* file) {
  const fs::path p = files() / file;
  size_t triangles = 0;
  for (auto _ : state) {
    const render::LoadedMesh m = render::loadMeshFile(p);
    triangles = m.mesh.indices.size() / 3;
    benchmark::DoNotOptimize(m.mesh.vertices.data());
  }
  state.counters["triangles"] = double(triangles);
}

void BM_TangentsOnly(benchmark::State& state) {
  const render::Mesh base = render::loadMeshFile(files() / "sheet.glb").mesh;
  for (auto _ : state) {
    state.PauseTiming();
    render::Mesh m = base;
    state.ResumeTiming();
    render::generateTangents(m);
    benchmark::DoNotOptimize(m.vertices.data());
  }
}

// A latitude-longitude sphere of radius 1 (rows bands, cols sectors, one vertex at each
// pole) or a wavy sheet of cols x rows quads, without UVs.
render::Mesh lscmInput(bool sphere, int cols, int rows) {
  render::Mesh m;
  auto add = [&](double x, double y, double z, double nx, double ny, double nz) {
    m.vertices.insert(m.vertices.end(), {float(x), float(y), float(z), float(nx), float(ny),
                                         float(nz), 0, 0, 0, 1, 0, 0});
  };
  if (sphere) {
    add(0, 1, 0, 0, 1, 0);
    for (int r = 1; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const double th = std::numbers::pi * r / rows, ph = 2 * std::numbers::pi * c / cols;
        const double x = std::sin(th) * std::cos(ph), y = std::cos(th),
                     z = -std::sin(th) * std::sin(ph);
        add(x, y, z, x, y, z);
      }
    add(0, -1, 0, 0, -1, 0);
    const uint32_t south = uint32_t(m.vertexCount() - 1);
    auto at = [&](int r, int c) { return uint32_t(1 + (r - 1) * cols + c % cols); };
    for (int c = 0; c < cols; ++c) m.indices.insert(m.indices.end(), {0u, at(1, c), at(1, c + 1)});
    for (int r = 1; r < rows - 1; ++r)
      for (int c = 0; c < cols; ++c)
        m.indices.insert(m.indices.end(), {at(r, c), at(r + 1, c), at(r + 1, c + 1), at(r, c),
                                           at(r + 1, c + 1), at(r, c + 1)});
    for (int c = 0; c < cols; ++c)
      m.indices.insert(m.indices.end(), {at(rows - 1, c), south, at(rows - 1, c + 1)});
  } else {
    for (int r = 0; r <= rows; ++r)
      for (int c = 0; c <= cols; ++c) {
        const double x = 2.0 * c / cols - 1, y = 2.0 * r / rows - 1;
        add(x, y, 0.05 * std::sin(7 * x) * std::cos(5 * y), 0, 0, 1);
      }
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const uint32_t a = uint32_t(r * (cols + 1) + c), b = a + 1, d = a + uint32_t(cols + 1),
                       e = d + 1;
        m.indices.insert(m.indices.end(), {a, b, e, a, e, d});
      }
  }
  return m;
}

void BM_Lscm(benchmark::State& state, bool sphere) {
  const render::Mesh base = sphere ? lscmInput(true, 320, 158) : lscmInput(false, 224, 224);
  render::UvCharts charts;
  render::UvStretch stretch;
  for (auto _ : state) {
    state.PauseTiming();
    render::Mesh m = base;
    state.ResumeTiming();
    charts = render::generateUvs(m);
    state.PauseTiming();
    stretch = render::uvStretch(m);
    state.ResumeTiming();
  }
  state.counters["triangles"] = double(base.indices.size() / 3);
  state.counters["charts"] = double(charts.charts);
  state.counters["anisotropy_p99"] = stretch.anisotropyP99;
  state.counters["anisotropy_max"] = stretch.anisotropyMax;
}

BENCHMARK_CAPTURE(BM_Lscm, sphere, true)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3);
BENCHMARK_CAPTURE(BM_Lscm, sheet, false)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3);

// What listing and checking a glTF's buffer files costs (render::meshFileBuffers): the
// pass over its JSON that loadMeshFile makes before tinygltf's, and the bake makes when it
// plans the stages that read the mesh.
void BM_BufferFiles(benchmark::State& state, const char* file) {
  const fs::path p = files() / file;
  for (auto _ : state) benchmark::DoNotOptimize(render::meshFileBuffers(p).size());
}

BENCHMARK_CAPTURE(BM_LoadWithTangents, obj, "sheet.obj")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->Repetitions(3);
BENCHMARK_CAPTURE(BM_LoadWithTangents, glb, "sheet.glb")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->Repetitions(3);
BENCHMARK_CAPTURE(BM_LoadWithTangents, gltf_bin, "sheet-bin.gltf")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->Repetitions(3);
BENCHMARK(BM_TangentsOnly)->Unit(benchmark::kMillisecond)->Iterations(3)->Repetitions(3);
BENCHMARK_CAPTURE(BM_BufferFiles, glb, "sheet.glb")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->Repetitions(3);
BENCHMARK_CAPTURE(BM_BufferFiles, gltf_data_uri, "sheet.gltf")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->Repetitions(3);
BENCHMARK_CAPTURE(BM_BufferFiles, gltf_bin, "sheet-bin.gltf")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3)
    ->Repetitions(3);

}  // namespace

BENCHMARK_MAIN();
