// A preview scene (scene.h) as the reference renderer's scene (render/reference.h), on
// the same camera: what `mdfbake reference` and `mdfbake report` trace.
//
// Frames. The preview draws its mesh in the mesh's local frame (the plane in its xy
// plane, u along +x, v along +y, facing +z; the sphere and torus of mesh.h), turned by the
// model rotation M (geometry.rotation: x, then y, then z) into its world frame, where the
// camera, the lights and the environment live. The reference works in the mesh's local
// frame, so everything the preview gives in world coordinates is brought back by Mᵀ, and
// the environment lookup takes directions forward by M (Environment::toEnvironment).
//
// Planes, spheres and tori are traced on their own shape, the pits carved into them
// (MATH.md section 13 for the curved ones); a mesh file is refused.
#pragma once

#include <glm/mat3x3.hpp>

#include <map>
#include <memory>
#include <string>

#include "reference/reference.h"
#include "stage_util.h"

namespace bake {

// The model rotation of the preview (cmd_preview.cpp, makeSetup): Rz · Ry · Rx.
glm::dmat3 sceneRotation(const Scene& scene);

// The built-in scenes as `reference` and `report` use them: as they are, on their own
// shape, except fig3 (no pits, three variations), whose first variation's exponents are
// traced (the reference renders one material).
Scene referenceBuiltinScene(const std::string& name);

// Options of the tessellation: 0 cells is the rule of reference.h.
struct ReferenceSceneOptions {
  int cellsPerTile = 0;
};

struct TracedScene {
  render::ReferenceScene scene;
  std::shared_ptr<const scratch::PitField> pits;  // null: no pits
};

// Throws InputError naming the scene key when the scene cannot be traced: a mesh file, a
// normal-map file without pits (the reference traces the pits' analytic field, not a
// map), unequal tiling in u and v on a plane (the field would be stretched), a torus
// without a hole.
TracedScene referenceScene(const Scene& scene, const SceneAssets& assets,
                           const ReferenceSceneOptions& options);

// One reference render of a traced scene: the BVH built, the image rendered.
struct ReferenceRun {
  render::ReferenceImage image;
  int cells = 0;  // grid cells across one tile
  size_t embreeBytes = 0;
  double buildSeconds = 0;  // sampling the field and building the BVH
};
ReferenceRun runReferenceRender(const TracedScene& traced,
                                const render::ReferenceSettings& settings);

// The image attributes that describe a reference render (command, renderer, spp, seed,
// material, cells, shadows, version, and mdfbake:key, the hash of referenceCacheKey).
// No timings and no paths: the same inputs give the same bytes.
std::map<std::string, std::string> referenceAttributes(const Scene& scene,
                                                       const TracedScene& traced,
                                                       const ReferenceRun& run, int spp,
                                                       uint64_t seed, bool shadows,
                                                       const std::string& key);

// A canonical text of every input the reference image depends on (scene, size, spp,
// seed, tessellation, shadows, version; an environment file by its content, not its
// path): what the reference stage and the report's cache key a reference by.
std::string referenceCacheKey(const Scene& scene, int size, int spp, uint64_t seed,
                              int cellsPerTile, bool shadows = true);

// Grid cells across one tile of the traced surface, and the vertices of its grid (for
// the memory check: about 40 bytes each with Embree's BVH).
int referenceCells(const render::ReferenceScene& scene);
double referenceVertices(const render::ReferenceScene& scene);

// FNV-1a, 64 bits, as 16 hex digits.
std::string hashHex(const std::string& text);

}  // namespace bake
