// The reference stage: the ray-traced ground truth (render/reference.h) of a plane, sphere
// or torus scene on the preview's camera: the real micro-geometry of the scene's
// libscratch pits carved into its shape and traced with Embree, the undeformed Ashikhmin–Shirley
// BRDF in the frame of the analytic normal, direct light with shadow rays, the environment by
// importance sampling. Writes the radiance and the variance of each pixel's mean as EXR, with no
// timings or paths in them: the same inputs give the same bytes (any thread count, any directory).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bake/stage.h"
#include "bake/surface.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace bake {

struct ReferenceParams {
  int size = 0;   // image side, pixels; 0: the scene's render.size
  int spp = 64;   // samples per pixel, stratified over the pixel
  int cells = 0;  // grid cells across a tile; 0: ceil(8 / smallest radius)
  uint64_t seed = 1;
  bool noShadows = false;  // no shadow or visibility rays (a diagnostic)
};

// The parameters of [reference] (and of the flags of mdfbake reference).
const scene::ParamTable<ReferenceParams>& referenceTable();

struct ReferenceRequest {
  scene::Scene scene;  // a plane, sphere or torus scene (loadReferenceScene for the built-ins)
  ReferenceParams params;
  fs::path output;    // radiance, .exr
  fs::path variance;  // .exr; empty: output with .variance.exr
  // The bake's surface of [normal_map.pits] (bake/surface.h), for its pits; null: placed here.
  std::shared_ptr<SurfaceSource> surface;
};

// The scene of reference and report: the file when given, else the built-in `name`
// ("default" when empty), on its own shape (fig3: its first variation). Throws
// SceneError, InputError.
scene::Scene loadReferenceScene(const std::string& file, const std::string& name);

// The variance file of a request (given, or beside the output).
fs::path variancePath(const ReferenceRequest& request);

// {output, variance}.
std::vector<fs::path> outputsOf(const ReferenceRequest& request);

// Extensions, distinct writable outputs, a traceable scene (a plane, sphere or torus with
// pits or none, no mesh file or normal-map file). Throws InputError.
void validate(const ReferenceRequest& request);

// The key a reference is known by (attribute mdfbake:key of its EXRs): the hash of the
// scene's traced content and the parameters. The report reuses a reference whose key is
// its own.
std::string referenceKey(const scene::Scene& scene, const ReferenceParams& params);

// Traces and writes (step "tracing"). summary: scene, output, variance, width, height,
// spp, seed, cells, key, embreeBytes, buildSeconds, renderSeconds, rays, raysPerSecond,
// nonFiniteSamples. Throws InputError, Interrupted, std::runtime_error (built without
// Embree, files).
StageResult runReference(const ReferenceRequest& request, Progress& progress);

}  // namespace bake
