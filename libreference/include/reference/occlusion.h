// Ambient occlusion of a periodic height field (MATH.md section 10.9): per texel, the
// cosine-weighted share of the hemisphere about its normal from which light reaches it,
// the field wrapped so that the map tiles seamlessly. Rays are marched over the field's
// cells, or cast with Embree through RayScene (ray_scene.h) against the same triangles.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace render {

// How rays are cast: marched over the field's cells (the default), or through Embree
// (RayScene) against the same triangles, the reference the march is tested against.
enum class OcclusionTracer { March, Embree };

struct OcclusionInput {
  int width = 0, height = 0;
  // width x height, row-major, row 0 at the top (the rows run along -v); tile units (the
  // tile is 1 x 1), z up.
  const float* heights = nullptr;
  const float* normals = nullptr;  // 3 a texel, unit, tangent space, z up, OpenGL (+v up)
  int rays = 64;                   // per texel
  uint64_t seed = 1;
  // How far a ray looks, tile units: occluders farther away are ignored.
  double reach = 0.25;
  OcclusionTracer tracer = OcclusionTracer::March;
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
