// Level-0 maps consistent with an engine's box mips (libscratch/fit_mips.h, MATH.md
// section 17.6): the pull-push is the least-squares solution (its gradient vanishes, and
// it beats every other level 0 tried), targets that are box mips give their base back, a
// flat map fits the plain maps bit for bit, and on pits the engine's mips of the
// consistent level 0 come closer to every level's fit than those of level 0's own fit.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>
#include <vector>

#include "pitted_map.h"
#include "scratch/fit.h"
#include "scratch/fit_mips.h"
#include "scratch/mips.h"
#include "scratch/raster.h"
#include "scratch/roughness.h"

namespace {

using Levels = std::vector<std::vector<float>>;

// The engine's box mips of one level 0 (channels floats a texel): `levels` levels.
Levels boxMips(const std::vector<float>& base, int w, int h, int channels, int levels) {
  Levels out = {base};
  for (int l = 1; l < levels; ++l) {
    const std::vector<float>& in = out.back();
    const int wi = w >> (l - 1), wo = w >> l, ho = h >> l;
    std::vector<float> next(size_t(wo) * size_t(ho) * size_t(channels));
    for (int j = 0; j < ho; ++j)
      for (int i = 0; i < wo; ++i)
        for (int c = 0; c < channels; ++c) {
          const auto at = [&](int x, int y) {
            return double(in[(size_t(y) * size_t(wi) + size_t(x)) * size_t(channels) + size_t(c)]);
          };
          next[(size_t(j) * size_t(wo) + size_t(i)) * size_t(channels) + size_t(c)] =
              float(0.25 * (at(2 * i, 2 * j) + at(2 * i + 1, 2 * j) + at(2 * i, 2 * j + 1) +
                            at(2 * i + 1, 2 * j + 1)));
        }
    out.push_back(std::move(next));
  }
  return out;
}

// The objective of section 17.6 for channel c: the sum over the levels of each level's
// mean squared difference between the box mips of `base` and the targets.
double objective(const std::vector<float>& base, const Levels& targets, int w, int h, int channels,
                 int c) {
  const Levels mips = boxMips(base, w, h, channels, int(targets.size()));
  double e = 0;
  for (size_t l = 0; l < targets.size(); ++l) {
    const size_t n = targets[l].size() / size_t(channels);
    double s = 0;
    for (size_t p = 0; p < n; ++p) {
      const double d = double(mips[l][p * size_t(channels) + size_t(c)]) -
                       double(targets[l][p * size_t(channels) + size_t(c)]);
      s += d * d;
    }
    e += s / double(n);
  }
  return e;
}

Levels randomTargets(int w, int h, int channels, int levels, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.2f, 0.8f);
  Levels t;
  for (int l = 0; l < levels; ++l) {
    std::vector<float> v(size_t(w >> l) * size_t(h >> l) * size_t(channels));
    for (float& x : v) x = u(rng);
    t.push_back(std::move(v));
  }
  return t;
}

using testing_export::pittedMap;

TEST(FitMips, BoxMipLevelsCountsTheExactHalvings) {
  EXPECT_EQ(scratch::boxMipLevels(1024, 1024), 11);
  EXPECT_EQ(scratch::boxMipLevels(512, 256), 9);
  EXPECT_EQ(scratch::boxMipLevels(12, 8), 3);
  EXPECT_EQ(scratch::boxMipLevels(7, 8), 1);
}

TEST(FitMips, ThePullPushIsTheLeastSquaresLevelZero) {
  // Random targets at 16×8, 4 levels, within [0, 1] by far: the unclamped minimum.
  const int w = 16, h = 8, ch = 2, levels = 4;
  const Levels t = randomTargets(w, h, ch, levels, 7);
  const std::vector<float> x = scratch::mipConsistentBase(t, w, h, ch, {0}, -10, 10);
  // Channel 1 is not fitted: level 0's.
  for (size_t p = 0; p < t[0].size() / 2; ++p) EXPECT_EQ(x[2 * p + 1], t[0][2 * p + 1]);
  // The gradient of the objective (each level's mean) vanishes: per texel of level 0,
  // Σ_l (B_l x - y_l) at its parent on level l, times 2 / N for every level alike.
  const Levels mips = boxMips(x, w, h, ch, levels);
  double worst = 0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      double g = 0;
      for (int l = 0; l < levels; ++l) {
        const size_t q = size_t(j >> l) * size_t(w >> l) + size_t(i >> l);
        g += double(mips[size_t(l)][2 * q]) - double(t[size_t(l)][2 * q]);
      }
      worst = std::max(worst, std::abs(g));
    }
  EXPECT_LT(worst, 1e-5);
  // And it is the minimum: lower than level 0's target and than any perturbation tried.
  const double e = objective(x, t, w, h, ch, 0);
  EXPECT_LT(e, objective(t[0], t, w, h, ch, 0) - 1e-3);
  std::mt19937 rng(3);
  std::normal_distribution<float> n(0, 0.01f);
  for (int k = 0; k < 20; ++k) {
    std::vector<float> y = x;
    for (size_t p = 0; p < y.size(); p += 2) y[p] += n(rng);
    EXPECT_GT(objective(y, t, w, h, ch, 0), e);
  }
}

TEST(FitMips, BoxMipsAsTargetsGiveTheirBaseBack) {
  const int w = 32, h = 16, ch = 1;
  const Levels base = randomTargets(w, h, ch, 1, 11);
  const Levels t = boxMips(base[0], w, h, ch, scratch::boxMipLevels(w, h));
  const std::vector<float> x = scratch::mipConsistentBase(t, w, h, ch, {0}, 0, 1);
  for (size_t p = 0; p < x.size(); ++p) EXPECT_NEAR(x[p], base[0][p], 2e-7) << p;
}

TEST(FitMips, RefusesLevelsTheHalvingDoesNotReach) {
  EXPECT_THROW(scratch::mipConsistentBase(randomTargets(6, 4, 1, 3, 1), 6, 4, 1, {0}, 0, 1),
               std::invalid_argument);
  Levels t = randomTargets(8, 8, 1, 2, 1);
  t[1].pop_back();
  EXPECT_THROW(scratch::mipConsistentBase(t, 8, 8, 1, {0}, 0, 1), std::invalid_argument);
}

TEST(FitMips, AFlatMapFitsThePlainMapsBitForBit) {
  // Zero slope variance, no tilt: every level's target is the base lobe, so is level 0.
  scratch::SurfaceMap m;
  m.width = m.height = 32;
  for (int t = 0; t < 32 * 32; ++t) {
    m.normal.insert(m.normal.end(), {0.0f, 0.0f, 1.0f});
    m.moments.insert(m.moments.end(), {0.0f, 0.0f, 0.0f, 0.0f, 0.0f});
  }
  for (const scratch::AsLobe& base :
       {scratch::AsLobe{200, 10, 0.35}, scratch::AsLobe{120, 12, 0}, scratch::AsLobe{50, 50, 0}}) {
    const scratch::FittedMaps f = scratch::fitMipConsistent(scratch::surfaceMips(m), base);
    EXPECT_EQ(f.gltf, scratch::materialMaps(m, base).gltf) << base.ex << "/" << base.ey;
  }
}

// A 2×2 map of three flat texels and one steep wall (no spread in any), an isotropic base
// of slope variance v: level 1's mixture is the flat peak N(0, v I) of weight 3/4 and the
// wall far off it, whose overlap with any narrow lobe is nil. The L2-best lobe about z is
// then k I with k = v / (2 sqrt(3/4) - 1) (section 17.6), not the second moment's.
TEST(FitMips, ALevelsFitIsTheL2BestLobeOfItsMixture) {
  const double e = 400, v = 1 / (e - 1), th = 1.2;
  scratch::SurfaceMap m;
  m.width = m.height = 2;
  for (int t = 0; t < 4; ++t) {
    const double sx = t == 3 ? std::tan(th) : 0;
    const float nx = t == 3 ? float(std::sin(th)) : 0.0f, nz = t == 3 ? float(std::cos(th)) : 1.0f;
    m.normal.insert(m.normal.end(), {nx, 0.0f, nz});
    m.moments.insert(m.moments.end(), {float(sx), 0.0f, float(sx * sx), 0.0f, 0.0f});
  }
  const Levels fits =
      scratch::levelFits(scratch::surfaceMips(m), {e, e, 0}, scratch::LevelLobe::Extension);
  ASSERT_EQ(fits.size(), 2u);
  const double k = v / (2 * std::sqrt(0.75) - 1);
  EXPECT_NEAR(fits[1][0], std::sqrt(std::sqrt(2 * k)), 1e-4);
  EXPECT_NEAR(fits[1][1], 0, 1e-3);  // isotropic
  // The second moment about z would be rough (α = 1 on the wall's axis): far from it.
  EXPECT_LT(fits[1][0], 0.4);
}

// One lobe everywhere: every level's mixture is that lobe, and about the normal its fit is
// the lobe itself.
TEST(FitMips, AUniformMapsLevelsFitTheirOwnLobeAboutTheNormal) {
  scratch::SurfaceMap m;
  m.width = m.height = 8;
  const double th = 0.3, sx = std::tan(th);
  for (int t = 0; t < 64; ++t) {
    m.normal.insert(m.normal.end(), {float(std::sin(th)), 0.0f, float(std::cos(th))});
    m.moments.insert(m.moments.end(), {float(sx), 0.0f, float(sx * sx + 0.002), 0.001f, 0.0002f});
  }
  const scratch::AsLobe base{300, 20, 0.4};
  const Levels fits =
      scratch::levelFits(scratch::surfaceMips(m), base, scratch::LevelLobe::AboutNormal);
  ASSERT_EQ(fits.size(), 4u);
  for (size_t l = 1; l < fits.size(); ++l)
    for (size_t t = 0; t < fits[l].size(); ++t)
      EXPECT_NEAR(fits[l][t], fits[0][t % 4], 2e-4) << "level " << l << " channel " << t % 4;
}

TEST(FitMips, OnPitsTheEnginesMipsComeCloserToEveryLevelsFitOnAnyThreadCount) {
  const scratch::SurfaceMap m = pittedMap(128);
  const scratch::AsLobe base{200, 10, 0};
  const std::vector<scratch::SurfaceMap> chain = scratch::surfaceMips(m);
  scratch::FittedMaps one;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = scratch::fitMipConsistent(chain, base);
  }
  const scratch::FittedMaps all = scratch::fitMipConsistent(chain, base);
  EXPECT_EQ(one.gltf, all.gltf);
  // The per-level targets, and the engine's mips of each level 0.
  const scratch::FittedMaps level0 = scratch::fitForStockEngine(m, base);
  ASSERT_EQ(all.model, level0.model);
  const Levels targets = scratch::levelFits(chain, base,
                                            all.model == scratch::StockModel::Extension
                                                ? scratch::LevelLobe::Extension
                                                : scratch::LevelLobe::Isotropic);
  ASSERT_EQ(targets.size(), chain.size());
  for (int c : {0, 1}) {
    // (The direction's channels are fitted in the material's frame: not compared here.)
    const double fitted = objective(all.gltf, targets, 128, 128, 4, c);
    const double own = objective(level0.gltf, targets, 128, 128, 4, c);
    RecordProperty(c == 0 ? "roughness" : "strength",
                   std::to_string(fitted) + " against " + std::to_string(own));
    EXPECT_LT(fitted, 0.8 * own) << "channel " << c;
  }
  // Level 0 moves, its range kept.
  int moved = 0;
  for (size_t t = 0; t < all.gltf.size() / 4; ++t) {
    EXPECT_GE(all.gltf[4 * t], 0.0f);
    EXPECT_LE(all.gltf[4 * t], 1.0f);
    moved += std::abs(all.gltf[4 * t] - level0.gltf[4 * t]) > 0.01f;
  }
  EXPECT_GT(moved, 500);
}

}  // namespace
