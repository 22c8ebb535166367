// Ray casting against a height field: the one interface to Embree in mdfbake.
//
// Every Embree call lives in src/ray_scene_embree.cpp, so that Embree 4 (which renamed
// its API: rtcIntersect1 lost its context argument, RTCIntersectContext became
// RTCRayQueryContext, ...) touches that one file. Nothing here names an Embree type.
//
// Geometry: z = H(x, y) sampled on a regular grid of vertices, world units, z up, or
// any surface sampled on the regular grid of its parameters (a sphere, a torus), traced
// as Embree's RTC_GEOMETRY_TYPE_GRID (two triangles per cell, about 12 bytes a
// vertex plus a compact BVH, far less than a triangle mesh of the same field). The scene
// is built with RTC_SCENE_FLAG_ROBUST (no cracks or misses between neighbouring cells)
// and high build quality. The interpolated mesh normal is not provided: the caller shades
// with the analytic normal of the field it sampled (reference.h).
//
// Threads: intersect()/occluded() are thread-safe once the scene is built. Callers wrap
// each worker's loop in a DenormalsOff guard (Embree's traversal wants flush-to-zero and
// denormals-are-zero; the guard restores the previous mode on exit, so that other users
// of the same TBB workers are unaffected).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>

namespace render {

// A regular grid of heights: vertex (i, j), 0 <= i < verticesX, 0 <= j < verticesY, lies at
// world (originX + i·spacingX, originY + j·spacingY, height(i, j)). `height` is called once
// per vertex, from several threads at once (it must be thread-safe), and must be finite.
struct HeightGrid {
  double originX = 0, originY = 0;
  double spacingX = 1, spacingY = 1;
  int verticesX = 2, verticesY = 2;  // at least 2 each; each at most 1 << 20
  std::function<float(int i, int j)> height;
};

// A regular grid of vertices at any positions: a parametrised surface P(u, v) sampled on
// its (u, v) grid, vertex (i, j) at position(i, j), world units. Cells may be degenerate
// (a sphere's poles); a closed surface repeats its seam's vertices with bitwise equal
// positions, so that the robust traversal leaves no crack there. `position` is called
// once per vertex, from several threads at once, and must give finite values.
struct VertexGrid {
  int verticesX = 2, verticesY = 2;  // at least 2 each; each at most 1 << 20
  std::function<std::array<float, 3>(int i, int j)> position;
};

// A ray: origin, direction (need not be unit; t is in units of |direction|), and the
// interval [tNear, tFar] searched.
struct Ray {
  float org[3] = {0, 0, 0};
  float dir[3] = {0, 0, 1};
  float tNear = 0;
  float tFar = 1e30f;
};

struct RayHit {
  bool hit = false;
  float t = 0;              // along the ray
  float ng[3] = {0, 0, 0};  // geometric normal of the cell's triangle, not unit, not oriented
  uint32_t primitive = 0;   // grid block that was hit
};

// Restores the MXCSR it found on construction; turns flush-to-zero and denormals-are-zero
// on meanwhile (a no-op off x86).
class DenormalsOff {
 public:
  DenormalsOff();
  ~DenormalsOff();
  DenormalsOff(const DenormalsOff&) = delete;
  DenormalsOff& operator=(const DenormalsOff&) = delete;

 private:
  unsigned saved_;
};

class RayScene {
 public:
  // Builds the BVH. Throws std::invalid_argument for a grid out of range and
  // std::runtime_error with Embree's message when Embree fails (out of memory, ...).
  static std::unique_ptr<RayScene> fromHeightGrid(const HeightGrid& grid);
  // The same for a grid of vertices at any positions.
  static std::unique_ptr<RayScene> fromVertexGrid(const VertexGrid& grid);
  virtual ~RayScene() = default;

  // Closest hit in [tNear, tFar].
  virtual RayHit intersect(const Ray& ray) const = 0;
  // Any hit in [tNear, tFar].
  virtual bool occluded(const Ray& ray) const = 0;
  // The same for many rays at once (Embree's ray streams: rtcIntersect1M). hits.size()
  // must equal rays.size().
  virtual void intersect(std::span<const Ray> rays, std::span<RayHit> hits) const = 0;

  // Bytes Embree allocated for this scene (vertex buffer, BVH), as its memory monitor
  // counted them.
  virtual size_t memoryBytes() const = 0;
  // World bounds of the geometry: {min x, min y, min z, max x, max y, max z}.
  virtual std::array<float, 6> bounds() const = 0;

  // "Embree 3.13.5", the version that was linked.
  static std::string backendName();
};

}  // namespace render
