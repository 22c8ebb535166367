// The maps fitted for a stock engine (libscratch/fit.h, MATH.md section 17): the fit
// equals the plain maps where the surface is flat, the extension's fit is the second
// moment about the geometric normal in closed form, the isotropic one keeps the trace, the
// file's choice follows the estimated errors, and every mip level is fitted as a base.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "pitted_map.h"
#include "scratch/fit.h"
#include "scratch/mips.h"
#include "scratch/raster.h"
#include "scratch/roughness.h"

namespace {

using scratch::AsLobe;
using scratch::StockModel;
using scratch::SurfaceMap;

// A map of one normal and one covariance everywhere (moments of slopes s̄ and C).
SurfaceMap uniformMap(int side, scratch::Vec3 n, scratch::SlopeCovariance c = {}) {
  SurfaceMap m;
  m.width = m.height = side;
  const double sx = n.x / n.z, sy = n.y / n.z;
  for (int t = 0; t < side * side; ++t) {
    m.normal.insert(m.normal.end(), {float(n.x), float(n.y), float(n.z)});
    m.moments.insert(m.moments.end(), {float(sx), float(sy), float(c.xx + sx * sx),
                                       float(c.yy + sy * sy), float(c.xy + sx * sy)});
  }
  return m;
}

// A pitted map drawn with its moments (round and stretched pits, strong walls).
using testing_export::pittedMap;

TEST(Fit, AFlatMapFitsThePlainMapsExactlyAtEveryLevel) {
  // At zero slope variance and no tilt the target is the base lobe about z, which the
  // extension holds exactly: fitted equals plain, bit for bit, and the estimate is 0.
  const AsLobe base{200, 10, 0.35};
  const std::vector<SurfaceMap> chain = scratch::surfaceMips(uniformMap(16, {0, 0, 1}));
  const std::vector<scratch::FittedMaps> fits =
      scratch::fitStockMips(chain, base, StockModel::Extension);
  ASSERT_EQ(fits.size(), chain.size());
  for (size_t l = 0; l < chain.size(); ++l) {
    EXPECT_EQ(fits[l].gltf, scratch::materialMaps(chain[l], base).gltf) << "level " << l;
    EXPECT_NEAR(fits[l].extensionError, 0, 1e-12) << "level " << l;
    EXPECT_GT(fits[l].isotropicError, 0.3) << "an isotropic lobe loses the anisotropy";
  }
  EXPECT_EQ(scratch::fitForStockEngine(chain[0], base).model, StockModel::Extension);
}

TEST(Fit, TheExtensionsFitIsTheSecondMomentAboutTheGeometricNormal) {
  // n tilted by θ about b, no spread, isotropic base σ²: J = diag(cos²θ, cos θ), so the
  // target in macro slopes has covariance diag(σ²/cos⁴θ, σ²/cos²θ) about s̄ = (tan θ, 0),
  // and the lobe about z of its second moment K = that + s̄ s̄ᵀ (section 17.2).
  const double e = 400, s2 = 1 / (e - 1), th = 0.2;
  const SurfaceMap m = uniformMap(2, {std::sin(th), 0, std::cos(th)});
  const scratch::FittedMaps f = scratch::fitStockMaps(m, {e, e, 0}, StockModel::Extension);
  const double c = std::cos(th), kx = s2 / (c * c * c * c) + std::tan(th) * std::tan(th),
               ky = s2 / (c * c);
  const double aHi = std::sqrt(2 * kx), aLo = std::sqrt(2 * ky);
  EXPECT_NEAR(f.gltf[0], std::sqrt(aLo), 1e-6);                      // roughness
  EXPECT_NEAR(f.gltf[1], std::sqrt((aHi - aLo) / (1 - aLo)), 1e-6);  // strength
  EXPECT_NEAR(std::abs(f.gltf[2]), 1, 1e-6);                         // along t
  EXPECT_NEAR(f.gltf[3], 0, 1e-6);
  // The isotropic model: the trace of the target about n, α² = σ²_x + σ²_y = 2σ².
  const scratch::FittedMaps g = scratch::fitStockMaps(m, {e, e, 0}, StockModel::Isotropic);
  EXPECT_NEAR(g.gltf[0], std::sqrt(std::sqrt(2 * s2)), 1e-6);
  EXPECT_EQ(g.gltf[1], 0.0f);
  EXPECT_EQ(g.gltf[2], 1.0f);
  EXPECT_EQ(g.gltf[3], 0.0f);
  // A narrow lobe on a tilt: about ñ the isotropic model is exact, the extension is not.
  EXPECT_NEAR(g.isotropicError, 0, 1e-9);
  EXPECT_GT(g.extensionError, 0.7);  // measured 0.81
  EXPECT_EQ(scratch::chooseStockModel(g), StockModel::Isotropic);
}

TEST(Fit, TheRoughnessIsClampedAtAlphaOne) {
  // A wall steeper than glTF can widen for (θ = 1.2): α = 1 on both axes, so roughness 1
  // and strength 0 (glTF's pair of α_lo = 1, section 10.2).
  const SurfaceMap m = uniformMap(1, {std::sin(1.2), 0, std::cos(1.2)});
  const scratch::FittedMaps f = scratch::fitStockMaps(m, {200, 10, 0}, StockModel::Extension);
  EXPECT_EQ(f.gltf[0], 1.0f);
  EXPECT_EQ(f.gltf[1], 0.0f);
  EXPECT_TRUE(std::isfinite(f.extensionError) && std::isfinite(f.isotropicError));
}

TEST(Fit, APittedMapIsFittedTheSameOnAnyThreadCountAndWidensItsTiltedTexels) {
  const SurfaceMap m = pittedMap(64);
  const AsLobe base{200, 10, 0};
  scratch::FittedMaps one, all;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = scratch::fitStockMaps(m, base, StockModel::Extension);
  }
  all = scratch::fitStockMaps(m, base, StockModel::Extension);
  EXPECT_EQ(one.gltf, all.gltf);
  EXPECT_EQ(one.extensionError, all.extensionError);
  EXPECT_EQ(one.isotropicError, all.isotropicError);
  // Never narrower than the plain lobe on its smooth axis: K >= J⁻¹ S' J⁻ᵀ adds s̄ s̄ᵀ.
  const scratch::MaterialMaps plain = scratch::materialMaps(m, base);
  int wider = 0;
  for (size_t t = 0; t < all.gltf.size() / 4; ++t) {
    EXPECT_GE(all.gltf[4 * t], plain.gltf[4 * t] - 1e-6) << t;
    wider += all.gltf[4 * t] > plain.gltf[4 * t] + 0.01;
  }
  EXPECT_GT(wider, 100) << "the pits' walls are widened";
}

TEST(Fit, RefusesAMapWithoutMoments) {
  SurfaceMap m;
  m.width = m.height = 2;
  m.normal.assign(12, 0.0f);
  EXPECT_THROW(scratch::fitStockMaps(m, {10, 10, 0}, StockModel::Extension), std::invalid_argument);
}

}  // namespace
