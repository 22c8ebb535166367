// glTF maps fitted for a stock engine (MATH.md section 17): per texel, the roughness,
// anisotropy strength and direction with which glTF's stock model (KHR_materials_anisotropy
// evaluated in the geometric frame, section 11; or core glTF's isotropic GGX about the
// normal map's ñ, the extension left out) comes closest to the texel's widened lobe about
// its unit normal (section 10.3). Closed-form moment matching in slope space. Pure math:
// no I/O.
#pragma once

#include <vector>

#include "scratch/roughness.h"

namespace scratch {

// What a stock engine evaluates from the file.
enum class StockModel {
  // KHR_materials_anisotropy: the lobe about the geometric normal, t and b in the
  // geometric tangent plane, ñ for the cosines only (section 11).
  Extension,
  // Core glTF without the extension: isotropic GGX about ñ.
  Isotropic,
};

// The fitted maps of one level: 4 floats a texel as MaterialMaps::gltf (roughness,
// strength, direction cos and sin in tangent space; Isotropic: strength 0, direction
// (1, 0)), and the estimated error of each stock model summed over the texels (section
// 17.3: the L2 distance between the slope-space Gaussians of the target and of the fit,
// relative to the target's own L2 norm).
struct FittedMaps {
  int width = 0, height = 0;
  StockModel model = StockModel::Extension;
  std::vector<float> gltf;
  double extensionError = 0, isotropicError = 0;  // the mean over the texels
};

// A texel's target (section 17.1): the lobe widened by its slope moments about its unit
// normal n̄, S' = Σ + J C Jᵀ in n̄'s frame, and the same in macro slopes, centred at
// s̄ = (n̄.x, n̄.y) / n̄.z with covariance J⁻¹ S' J⁻ᵀ (section 17.2). `base`: Σ.
struct TexelTarget {
  SlopeCovariance inNormalFrame, macro;
  double mx = 0, my = 0;
};
TexelTarget texelTarget(const float* normal, const float* moments, const SlopeCovariance& base);

// c with its eigenvalues limited to glTF's range (α <= 1, slope variance 1/2 an axis), as
// the written lobe holds it.
SlopeCovariance clampedToGltf(const SlopeCovariance& c);

// The fit of one level (a base or a mip level with its moments, mips.h) for `model`.
// Throws std::invalid_argument as materialMaps. Parallel (TBB); the result does not
// depend on the thread count (the error sums are reduced in a fixed order).
FittedMaps fitStockMaps(const SurfaceMap& map, const AsLobe& base, StockModel model);

// The stock model of lower estimated error on `map` (section 17.4): the file's choice.
StockModel chooseStockModel(const FittedMaps& fitted);

// The file's fit (section 17.4): the extension's, or the isotropic one where its estimated
// error is lower (both errors in the result).
FittedMaps fitForStockEngine(const SurfaceMap& map, const AsLobe& base);

// The fit of every level of a mip chain (surfaceMips with moments), each for `model`.
std::vector<FittedMaps> fitStockMips(const std::vector<SurfaceMap>& chain, const AsLobe& base,
                                     StockModel model);

}  // namespace scratch
