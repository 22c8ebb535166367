// glTF 2.0 writing through tinygltf: one mesh, one material (metallicRoughness, normal
// map, optional occlusion and KHR_materials_anisotropy), one camera. The caller says what
// to write; this room says how glTF writes it (libbake/src/export.cpp fills it in).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geom/mesh.h"

namespace render {

struct GltfDocument {
  std::string generator;  // asset.generator
  std::string sceneName, meshName, materialName;

  // The mesh (positions, normals, tangents with the bitangent sign, UVs); each UV is
  // scaled by the tiling and flipped to glTF's t = 1 - v.
  const Mesh* mesh = nullptr;
  double tilingU = 1, tilingV = 1;
  std::optional<std::array<float, 4>> rotation;  // the mesh node's quaternion (x, y, z, w)

  // The textures, in the order normal, metallicRoughness (occlusion in R where
  // `occlusion`), anisotropy (where `anisotropy`): each a URI, or a .glb's PNG bytes
  // carried in its binary chunk.
  std::vector<std::string> textureUris;
  std::vector<std::vector<uint8_t>> embeddedTextures;

  // The material: a metal of base colour `baseColor`.
  std::array<double, 3> baseColor{1, 1, 1};
  bool occlusion = false;
  bool anisotropy = false;  // KHR_materials_anisotropy, strength 1, its texture the third
  double anisotropyRotation = 0;

  // The perspective camera: vertical field of view (radians), its node's place and turn.
  double yfov = 0.6;
  std::array<double, 3> cameraTranslation{0, 0, 3};
  std::array<double, 4> cameraRotation{0, 0, 0, 1};
};

// The document as .gltf JSON text or .glb bytes; throws std::runtime_error where tinygltf
// cannot serialise it. The images are not written here (the caller writes them).
std::string gltfBytes(const GltfDocument& doc, bool binary);

}  // namespace render
