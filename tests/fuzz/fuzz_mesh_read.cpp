// libFuzzer target: loadMeshFile (meshio/mesh_file.h), through which mdfbake reads a
// scene's geometry.mesh, on bytes of the format MDF_FUZZ_FORMAT: "obj" (the strict number
// check, then tinyobjloader) or "gltf" (bytes that start with "glTF" as a .glb, any
// other as a .gltf: the buffer URI check, tinygltf, the view, accessor and node checks).
// The bytes are written to a file, as the reader reads files; the byte limit is set low,
// so that counts the file claims are refused, never allocated. A mesh without UVs gets
// planar ones, so that the checks and tangents after the reader run too.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "meshio/mesh_file.h"

namespace {

// One directory per process (libFuzzer's workers run side by side), removed at exit.
struct Scratch {
  std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("mdfbake-fuzz-mesh-" + std::to_string(::getpid()));
  Scratch() { std::filesystem::create_directories(dir); }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

const std::filesystem::path& scratch() {
  static const Scratch s;
  return s.dir;
}

void planarUvs(render::Mesh& m) {
  for (size_t i = 0; i < m.vertexCount(); ++i) {
    float* v = &m.vertices[i * render::Mesh::kFloatsPerVertex];
    v[render::Mesh::kUv] = v[render::Mesh::kPosition];
    v[render::Mesh::kUv + 1] = v[render::Mesh::kPosition + 1];
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const bool glb =
      std::string(MDF_FUZZ_FORMAT) == "gltf" && size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  const std::filesystem::path file =
      scratch() / (std::string("fuzz.") + (glb ? "glb" : MDF_FUZZ_FORMAT));
  if (std::FILE* f = std::fopen(file.c_str(), "wb")) {
    const bool written = std::fwrite(data, 1, size, f) == size;
    if (std::fclose(f) != 0 || !written) return 0;
  } else {
    return 0;
  }
  render::MeshFileLimits limits;
  limits.maxBytes = 1 << 20;
  try {
    const render::LoadedMesh m = render::loadMeshFile(file, "", limits, planarUvs);
    if (m.mesh.vertices.size() != m.mesh.vertexCount() * render::Mesh::kFloatsPerVertex ||
        m.mesh.indices.empty() || m.mesh.indices.size() % 3 != 0)
      __builtin_trap();
    for (const uint32_t i : m.mesh.indices)
      if (i >= m.mesh.vertexCount()) __builtin_trap();
  } catch (const render::MeshFileError&) {
    // a refused file: the expected outcome for most inputs
  }
  return 0;
}
