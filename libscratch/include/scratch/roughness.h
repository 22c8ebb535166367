// The Ashikhmin–Shirley lobe widened by a texel's LEAN slope covariance (Olano and Baker
// 2010), and the same lobe as glTF's GGX roughness with KHR_materials_anisotropy:
// MATH.md section 10.
//
// Conventions (as pits.h): tangent space, x along +u (t, the brushing direction e_x),
// y along +v (b), OpenGL green; slopes s = (n.x / n.z, n.y / n.z) = -∇H; angles in
// radians, counter-clockwise from t towards b.
//
// Pure math: no I/O.
#pragma once

#include <vector>

#include "scratch/raster.h"

namespace scratch {

// A 2×2 symmetric covariance of slopes.
struct SlopeCovariance {
  double xx = 0, yy = 0, xy = 0;
};

// An Ashikhmin–Shirley lobe (MATH.md section 2) in a frame turned by `rotation` about the
// normal: exponent ex along the direction (cos rotation, sin rotation), ey across it.
struct AsLobe {
  double ex = 0, ey = 0;
  double rotation = 0;  // radians, in [-π/4, π/4] from lobeFromCovariance
};

// The same lobe for glTF 2.0 (GGX, α = roughness²) with KHR_materials_anisotropy: the α
// along `direction` is mix(α, 1, strength²), across it α (the extension's definition).
struct GltfLobe {
  double roughness = 1;           // in [0, 1]
  double anisotropyStrength = 0;  // in [0, 1]
  double direction = 0;           // radians in (-π/2, π/2]: the rougher axis
};

// Exponents below this are read as this: slope variance 1e4 = kDefaultMaxSlope², the
// largest the moments can hold (MATH.md section 10.1).
inline constexpr double kMinLobeExponent = 1.0001;

// Slope variance of an AS exponent along its axis, 1 / (e - 1) (MATH.md section 10.1),
// and its inverse e = 1 + 1 / σ².
double asSlopeVariance(double exponent);
double asExponentFromVariance(double variance);

// GGX (and Beckmann) α of equal slope variance: α² = 2 σ² = 2 / (e - 1) (MATH.md
// section 10.2), and its inverse.
double ggxAlphaFromAsExponent(double exponent);
double asExponentFromGgxAlpha(double alpha);

// The slope covariance of a lobe (R diag(σx², σy²) Rᵀ) and the lobe of a covariance:
// its eigenframe nearest to the tangent frame (|rotation| <= π/4), exponents from the
// variances along and across (section 10.3).
SlopeCovariance lobeCovariance(const AsLobe& lobe);
AsLobe lobeFromCovariance(const SlopeCovariance& c);

// J = n.z [t'ₓ t'ᵧ; b'ₓ b'ᵧ]: macro slope offsets (tangent space) to slopes in the frame
// (t', b', n) about the unit normal n, to first order (section 10.3).
struct NormalFrameJacobian {
  double j11 = 1, j12 = 0, j21 = 0, j22 = 1;
};
NormalFrameJacobian normalFrameJacobian(const Vec3& n);

// A covariance of macro slopes (tangent space) as slopes in the frame (t', b', n) of the
// lobe about the unit normal n (t' = t made orthogonal to n, b' = n × t', the `frame`
// variant's): J C Jᵀ, J = n.z [t'ₓ t'ᵧ; b'ₓ b'ᵧ] (section 10.3). A tilted texel's spread
// of normals is narrower in angle than in macro slope by up to n.z² per axis.
SlopeCovariance covarianceInNormalFrame(const SlopeCovariance& c, const Vec3& n);

// The base lobe (in the frame about the texel's normal) widened by the texel's slope
// covariance in that frame: covariances add (section 10.3).
AsLobe widenedLobe(const AsLobe& base, const SlopeCovariance& texelInNormalFrame);

// The glTF form of a lobe (section 10.2): α per axis from the variances, clamped to 1.
GltfLobe gltfLobe(const AsLobe& lobe);

// The covariance of LEAN moments (E[sx], E[sy], E[sx²], E[sy²], E[sx sy]): E[s sᵀ] -
// E[s] E[s]ᵀ, its diagonal kept >= 0 (float sums may round it below).
SlopeCovariance momentCovariance(const float* moments);

// A map of unit normals with the slope moments of what each texel covers: a rasterised
// map made engine-ready, and each level of a mip chain (mips.h).
struct SurfaceMap {
  int width = 0, height = 0;
  std::vector<float> normal;   // 3 floats a texel, unit length, row-major, row 0 at the top
  std::vector<float> moments;  // 5 floats a texel as RasterMaps::moments; empty: not known
};

// From the rasteriser's maps (either normal length; a band gives a map of its rows, which
// materialMaps takes but a mip chain needs whole): the normals renormalised, the moments
// kept (empty when the rasteriser was not asked for them). Throws std::invalid_argument
// when the maps' sizes disagree.
SurfaceMap surfaceFromRaster(const RasterMaps& maps);
// The same, the normals renormalised in place and moved out with the moments (no copy);
// the maps' other channels (height, ids, coverage) stay in `maps`.
SurfaceMap surfaceFromRaster(RasterMaps&& maps);

// Per texel: the lobe widened by the texel's covariance, as exponents and as glTF. Both
// live in the frame about the texel's unit normal (rotation and direction from t').
struct MaterialMaps {
  int width = 0, height = 0;
  std::vector<float> lobe;  // 3 floats a texel: ex, ey, rotation (radians)
  // 4 floats a texel: roughness, anisotropy strength, and the unit anisotropy direction
  // (cos, sin) of GltfLobe::direction in tangent space (the KHR_materials_anisotropy
  // texture holds (direction + 1) / 2 in RG and the strength in B).
  std::vector<float> gltf;
};

// Throws std::invalid_argument when the map has no moments or the base lobe is not
// finite. Parallel (TBB); the result does not depend on the thread count.
MaterialMaps materialMaps(const SurfaceMap& map, const AsLobe& base);

}  // namespace scratch
