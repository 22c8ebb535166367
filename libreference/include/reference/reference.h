// The reference renderer: a ray-traced ground truth of the real micro-geometry (the
// height field of the pits, not its normal map, carved into a plane, a sphere or a
// torus), against which the preview's techniques are measured.
//
// What it computes, per pixel, is the mean over the pixel's footprint of the radiance
// reflected once by the surface:
//   - at each hit, the undeformed Ashikhmin–Shirley BRDF (Ashikhmin & Shirley 2000;
//     mdf::specularBrdf with Variant::Frame) in the local frame (t', b', ñ): ñ the
//     ANALYTIC normal of the height field at the hit (not the interpolated mesh normal),
//     t' the brushing tangent +x made orthogonal to ñ;
//   - direct light from directional and point lights, with shadow rays (pits shadow
//     themselves);
//   - the environment map by importance sampling of the BRDF with libmdf's exact sampler
//     (mdf::sampleMdf, Variant::Frame): h ~ D, l = reflect(v, h), weight
//     f·(ñ·l)/pdf_l with pdf_l = pdf_h / (4 h·v), a visibility ray towards l.
// No interreflection: light that reaches the hit after another bounce is not counted
// (the preview does not count it either).
//
// Frames and units. World = the surface's tangent frame: +x the tangent t (brushing, e_x
// of the lobe), +y the bitangent b, +z the macro normal n, lengths in world units. The
// surface is the plane z = 0 with the height field carved into it; the field's tile
// (u, v) ∈ [0, 1)² (libscratch's tile units, OpenGL: v up) maps to the world square
// x ∈ [x0, x0 + tileSize), y ∈ [y0, y0 + tileSize), repeated tilesX × tilesY times (not
// necessarily whole numbers: 1.5 tiles is the preview's tiling 1.5), the whole centred on
// the origin. Heights are tile units times tileSize. When a scene gives a brushing angle,
// the e_x direction of the lobe is +x turned by it about +z (the preview's convention).
// A sphere or torus (CurvedSurface) is traced in its model frame instead, and the same
// holds in its tangent frame (t, b, n) at each hit: the BRDF, the brushing and the
// field's normal are taken there (MATH.md section 13).
//
// Samples and determinism. Each pixel draws spp samples on its footprint, stratified
// (an n×n jittered grid when spp = n², else Latin-hypercube strata); the light and
// environment dimensions are independent uniforms. Every random number of pixel k comes
// from a SplitMix64 stream seeded by (seed, k) alone, and each pixel is computed by one
// thread in a fixed order: the image is bitwise the same whatever the thread count.
//
// Variance. The variance image holds, per pixel and channel, the variance of the pixel
// mean: s²/N with s² the unbiased sample variance of the N = spp sample values (0 when
// spp = 1). Stratification makes it an overestimate (conservative for z-tests).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <glm/mat3x3.hpp>

#include "embree/ray_scene.h"
#include "mdf/brdf.h"
#include "oiio/image_io.h"

namespace render {

using Vec3d = mdf::Vec3<double>;

// The height field of one periodic tile, in tile units (libscratch's conventions).
// Both functions take any real (u, v) (period 1) and are called from several threads.
struct SurfaceField {
  // H(u, v) <= 0 where carved. Empty: the flat plane.
  std::function<double(double u, double v)> height;
  // The analytic unit normal at (u, v), tangent space (x along +u, y along +v, z out of
  // the surface), z >= 0. Empty: (0, 0, 1).
  std::function<Vec3d(double u, double v)> normal;
  // The smallest feature, tile units (the smallest pit radius across): sets the
  // tessellation (tessellationCells). 0 for a flat field.
  double smallestFeature = 0;
};

// The tessellation rule: at least 8 vertices across the smallest radius, i.e. a vertex
// spacing of at most r/8, so ceil(8/r) cells across the tile (1 for a flat field), at
// most 32768.
int tessellationCells(double smallestFeature);

struct PlaneSurface {
  SurfaceField field;
  double tileSize = 1;  // world units per tile
  // Tiles across the plane, each way; fractional counts end the grid at the next vertex
  // (at most one cell beyond tileSize · tiles). At least 1/cells each way.
  double tilesX = 1, tilesY = 1;
  int cellsPerTile = 0;  // grid cells across one tile; 0: tessellationCells(field.smallestFeature)

  double originX() const { return -0.5 * tileSize * tilesX; }
  double originY() const { return -0.5 * tileSize * tilesY; }
  int cells() const;  // cellsPerTile, or the rule when 0
};

// Samples the field on the grid of PlaneSurface::cells() per tile and builds the ray
// scene (one Embree grid over all tiles). Throws std::invalid_argument for a surface out
// of range.
std::unique_ptr<RayScene> buildPlaneScene(const PlaneSurface& surface);

// A sphere or torus of the preview (mesh.h: makeSphere, makeTorus), traced on its own
// shape in its model frame (the mesh's coordinates): the field's pits carved into it by a
// displacement along the normal, or, with no height, the smooth shape shaded with the
// field's normals in its tangent frame, as the preview reads a normal map (MATH.md
// section 13: parametrisation, tile coordinates, displacement and normal).
//   sphere: P = R (sin θ cos φ, cos θ, -sin θ sin φ), φ = 2π u, θ = π (1 - v), u, v in [0, 1];
//   torus:  P = ((R + r cos β) cos α, r sin β, -(R + r cos β) sin α), α = 2π u / U,
//           β = 2π v, u in [0, U] (U = uRepeat), v in [0, 1].
// The tangent frame is t = ∂P/∂u / |∂P/∂u|, b = ∂P/∂v / |∂P/∂v| (orthogonal on both
// shapes), n = t × b, outward; the field's tile coordinates are (tilingU u, tilingV v)
// modulo 1 (the preview's vUv · uTiling).
struct CurvedSurface {
  enum class Shape { Sphere, Torus };
  Shape shape = Shape::Sphere;
  double radius = 1;         // the sphere's; the torus's major radius (to the tube's centre)
  double minorRadius = 0.4;  // the torus's tube
  int uRepeat = 3;           // the torus's u range [0, U] around the ring (makeTorus's uRepeat)
  double tilingU = 1, tilingV = 1;  // tiles per unit of u and v
  // The pits. With a height: carved into the shape (the full reference); without one
  // (height empty): the smooth shape, shaded with `normal` (the shading-only reference).
  SurfaceField field;
  int cellsPerTile = 0;  // grid cells across one tile; 0: tessellationCells(field.smallestFeature)

  int cells() const;  // cellsPerTile, or the rule when 0
  // The (u, v) grid traced: at least 512 cells around u and 256 along v (the smooth shape
  // to 5e-5 of its radius), else cells() per tile. {cells along u, cells along v}.
  std::array<int64_t, 2> grid() const;
  // World length of one tile along v (|∂P/∂v| / tilingV: πR / tilingV on the sphere,
  // 2πr / tilingV on the torus): the displacement is H times it (MATH.md section 13).
  double tileLength() const;
};

// Samples the displaced (or smooth) shape on CurvedSurface::grid() and builds the ray
// scene. Throws std::invalid_argument for a surface out of range (radii, tiling, a torus
// whose pits would cross its axis, more than 2^20 vertices a side).
std::unique_ptr<RayScene> buildCurvedScene(const CurvedSurface& surface);

struct Camera {
  enum class Projection { Orthographic, Pinhole };
  Projection projection = Projection::Orthographic;
  Vec3d position{0, 0, 1};
  Vec3d target{0, 0, 0};
  Vec3d up{0, 1, 0};       // need not be orthogonal to the view direction
  double fovY = 40;        // Pinhole: vertical field of view, degrees
  double orthoHeight = 1;  // Orthographic: world height of the image
};

// A light at infinity: `direction` points from the surface towards the light (need not be
// unit); `irradiance` is the linear-RGB irradiance on a surface facing the light.
struct DirectionalLight {
  Vec3d direction{0, 0, 1};
  Vec3d irradiance{1, 1, 1};
};

// An isotropic point light: radiant intensity in linear RGB; irradiance I·cos/d².
struct PointLight {
  Vec3d position{0, 0, 1};
  Vec3d intensity{1, 1, 1};
};

// A lat-long environment in the preview's convention (shaders/preview.frag,
// environment()): a direction d of our frame is first taken to the environment's frame,
// w = toEnvironment · d (the preview's world frame, +y up), then
// u = 0.5 + atan2(w.x, -w.z)/(2π), v = acos(w.y)/π, row 0 straight up (+y), filtered
// bilinearly, wrapping in u. The default toEnvironment, w = (d.x, d.z, -d.y), is the
// preview's plane laid flat (geometry.rotation = [-90, 0, 0]): our +z is its up, and the
// lookup reads u = 0.5 + atan2(d.x, d.y)/(2π), v = acos(d.z)/π. A scene with another
// rotation passes its model rotation (surface frame to world). The image is linear RGB
// (at least 3 channels; the first 3 are used).
struct Environment {
  FloatImage image;
  double intensity = 1;
  // Column-major (glm): columns are the images of our +x, +y, +z. Must be a rotation.
  glm::dmat3 toEnvironment{glm::dvec3(1, 0, 0), glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0)};
};

// The environment's radiance towards the unit direction d (intensity applied).
Vec3d environmentRadiance(const Environment& env, Vec3d d);

struct ReferenceScene {
  PlaneSurface surface;
  // When set, the surface traced is this sphere or torus and `surface` is not used; the
  // frame of the scene (camera, lights, environment) is then the shape's model frame.
  std::optional<CurvedSurface> curved;
  mdf::Lobe<double> lobe{200, 10};
  Vec3d f0{0.913, 0.922, 0.924};  // aluminium (mdf/metals.h)
  Camera camera;
  std::vector<DirectionalLight> directionalLights;
  std::vector<PointLight> pointLights;
  std::optional<Environment> environment;
  // Camera rays that miss the surface see `background` when set (the preview's clear
  // colour), else the environment (when there is one and environmentVisible) or black.
  bool environmentVisible = true;
  std::optional<Vec3d> background;
  // The brushing angle, radians: the lobe's e_x direction is +x turned counter-clockwise
  // by it about +z (the preview's material.brushing). Rotates the lobe only: the field
  // and its normals stay where they are.
  double brushing = 0;
};

// The ray scene of scene.surface, or of scene.curved when set (buildPlaneScene,
// buildCurvedScene).
std::unique_ptr<RayScene> buildReferenceRays(const ReferenceScene& scene);

// The shading-only version of a scene: the surface without its height (the plane z = 0,
// or the smooth sphere or torus), shaded with the field's normals as a perfect normal map
// would give them. Trace it without shadow rays.
ReferenceScene shadingOnlyScene(const ReferenceScene& scene);

struct ReferenceSettings {
  int width = 256, height = 256;  // pixels, 1 to 32768
  int spp = 16;                   // samples per pixel, at least 1
  uint64_t seed = 1;
  bool shadows = true;  // false: no shadow or visibility rays (for tests)
  int tileSize = 16;    // pixels a side of a work unit
  // Called from worker threads with the share done in [0, 1]; returning false cancels.
  std::function<bool(double)> progress;
};

struct ReferenceStats {
  double seconds = 0;  // the render, the BVH build excluded
  uint64_t cameraRays = 0, shadowRays = 0, environmentRays = 0;
  // Samples whose estimate was not finite, counted as 0 (none is expected: a non-zero
  // count is a bug to report, and the CLI prints it).
  uint64_t nonFiniteSamples = 0;
  uint64_t rays() const { return cameraRays + shadowRays + environmentRays; }
};

struct ReferenceImage {
  FloatImage radiance;  // RGB, linear, row 0 at the top
  FloatImage variance;  // RGB: the variance of each pixel's mean (see above)
  ReferenceStats stats;
  bool cancelled = false;  // then the images are incomplete
};

// Throws std::invalid_argument for settings or a scene out of range (the message names
// the field). `rays` must have been built from the scene's surface (buildReferenceRays).
ReferenceImage renderReference(const ReferenceScene& scene, const RayScene& rays,
                               const ReferenceSettings& settings);

// The radiance one camera ray carries (the per-sample estimator of renderReference, for
// one camera ray and the uniforms u of the environment sample): exposed so that tests and
// tools can probe single paths. Adds the rays it traced to `stats` when not null.
Vec3d traceReferenceRay(const ReferenceScene& scene, const RayScene& rays, const Ray& cameraRay,
                        bool shadows, double u0, double u1, ReferenceStats* stats = nullptr);

// The camera ray through the image point (x, y) in pixels (x right, y down, (0, 0) the
// top-left corner of the image) of a width × height image.
Ray cameraRay(const Camera& camera, int width, int height, double x, double y);

}  // namespace render
