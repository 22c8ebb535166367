// Ambient occlusion of a periodic height field (MATH.md section 10.9): per texel, the
// cosine-weighted share of the hemisphere about its normal from which light reaches it,
// the field wrapped so that the map tiles seamlessly. Estimated from each texel's horizon
// in a set of azimuths (line sweeps, the default), or by rays marched over the field's
// cells or cast with Embree through RayScene (ray_scene.h) against the same triangles,
// the references the horizons are tested against.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace render {

// How the sky is found: each texel's horizon in `rays` azimuths, the arc above it integrated
// in closed form (the default); `rays` cosine-weighted rays marched over the field's cells;
// or the same rays through Embree (RayScene) against the same triangles, the reference the
// march is tested against.
enum class OcclusionTracer { Horizon, March, Embree };

struct OcclusionInput {
  int width = 0, height = 0;
  // width x height, row-major, row 0 at the top (the rows run along -v); tile units (the
  // tile is 1 x 1), z up.
  const float* heights = nullptr;
  const float* normals = nullptr;  // 3 a texel, unit, tangent space, z up, OpenGL (+v up)
  int rays = 64;                   // per texel: azimuths (Horizon) or rays
  uint64_t seed = 1;               // the rays' streams, or the azimuths' common rotation
  // How far a ray looks, tile units: occluders farther away are ignored. A horizon looks at
  // least this far, and at most this plus the line's crossing of the tile (MATH.md 10.9).
  double reach = 0.25;
  OcclusionTracer tracer = OcclusionTracer::Horizon;
  std::function<bool(double)> progress;  // share done; false stops (then empty result)
};

// Occlusion per texel in [0, 1] (1: nothing in the way), row-major; the same bytes for
// any thread count. Empty when progress stopped it. Throws std::invalid_argument for a
// size below 1 or rays below 1.
std::vector<float> ambientOcclusion(const OcclusionInput& input);

// The occlusion's mip chain: each level the mean of its 2 x 2 (an odd side: the
// footprint's overlap) texels of the level above, down to 1 x 1; level 0 is `level0`.
std::vector<std::vector<float>> occlusionMips(std::vector<float> level0, int width, int height);

}  // namespace render
