// Load plus MikkTSpace tangents of a 1 M-triangle mesh (issue target: <= 1.5 s on 2 cores):
// a 708 x 707 grid of a wavy sheet (1 000 912 triangles) written once as OBJ and as
// .glb without tangents (and as .gltf, its buffer a data: URI or a .bin beside it), then
// read by render::loadMeshFile; generateTangents alone; the glTF buffer listing alone.
// Results: docs/benchmarks.md, section "meshes".
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "../tests/mesh/mesh_writers.h"
#include "render/mesh_file.h"
#include "render/mesh_tangents.h"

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
