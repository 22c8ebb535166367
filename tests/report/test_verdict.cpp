// The report's verdict (libbake/src/report/verdict.h) as a pure function: Pareto flags
// against a brute-force sort-and-sweep, which error ranks (the geometry-dominated case),
// the budgets relative to nmap, the timer sentence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "oiio/image_io.h"
#include "report/verdict.h"

namespace {

using bake::computeVerdict;
using bake::paretoFlags;
using bake::VerdictInput;
using bake::VerdictRow;

TEST(ReportVerdict, ParetoFlagsOfAHandMadeSet) {
  // (time, error): b and e are dominated (a is as fast and better / d is faster and better);
  // c and c2 are equal and both on the front; f has a NaN error.
  const std::vector<double> t = {1, 1, 2, 2, 3, 4, 5}, e = {0.5, 0.6, 0.3, 0.3, 0.1, 0.2, NAN};
  const std::vector<bool> f = paretoFlags(t, e);
  EXPECT_EQ(f, (std::vector<bool>{true, false, true, true, true, false, false}));
}

TEST(ReportVerdict, ParetoFlagsMatchASortAndSweep) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.01, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const size_t n = 1 + rng() % 30;
    std::vector<double> t(n), e(n);
    for (size_t k = 0; k < n; ++k) {
      t[k] = (1 + std::round(u(rng) * 20)) / 20;  // ties in both coordinates, all positive
      e[k] = std::round(u(rng) * 20) / 20;
    }
    // Sweep: by time then error; a point is on the front when its error is below every
    // error of a strictly faster point, and the smallest among its own time.
    std::vector<size_t> order(n);
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return t[a] != t[b] ? t[a] < t[b] : e[a] < e[b]; });
    std::vector<bool> want(n, false);
    double bestFaster = INFINITY;
    for (size_t i = 0; i < n;) {
      size_t j = i;
      while (j < n && t[order[j]] == t[order[i]]) ++j;
      const double minHere = e[order[i]];
      for (size_t m = i; m < j; ++m)
        want[order[m]] = e[order[m]] == minHere && minHere < bestFaster;
      bestFaster = std::min(bestFaster, minHere);
      i = j;
    }
    EXPECT_EQ(paretoFlags(t, e), want) << "trial " << trial;
  }
}

// Rows of a pitted scene: the full error orders them one way, the shading error the
// other (as the geometry does on a deep-pit, oblique view).
VerdictInput pitted(double geometry) {
  VerdictInput in;
  in.hasShadingReference = true;
  in.geometryRelRmse = geometry;
  in.budgets = {1, 1.5, 3, 0.4};
  in.gl = "osmesa: llvmpipe (LLVM 15.0.6, 256 bits); OpenGL 4.5";
  //          id            technique  spp  seconds  rel    shading
  in.rows = {{"gouraud_1spp", "gouraud", 1, 0.5e-3, 0.80, 0.60},
             {"aniso_1spp", "aniso", 1, 0.6e-3, 0.81, 0.58},
             {"nmap_1spp", "nmap", 1, 1.0e-3, 0.90, 0.30},
             {"mdf_1spp", "mdf", 1, 1.4e-3, 0.95, 0.12},
             {"frame_1spp", "frame", 1, 2.5e-3, 0.97, 0.05},
             {"frame_ss4", "frame", 16, 20e-3, 0.96, 0.02}};
  return in;
}

TEST(ReportVerdict, GeometryDominatedRanksByTheShadingError) {
  // Spread of the shading errors 0.58; 2 × 0.7 exceeds it.
  const bake::Verdict v = computeVerdict(pitted(0.7));
  EXPECT_TRUE(v.geometryDominates);
  EXPECT_EQ(v.rankedBy, "shading_rel_rmse");
  EXPECT_NEAR(v.shadingSpread, 0.58, 1e-12);
  EXPECT_EQ(v.rank, (std::vector<int>{6, 5, 4, 3, 2, 1}));
  // Every row is faster or more accurate (shading error) than the others: all on the front.
  EXPECT_EQ(v.pareto, std::vector<bool>(6, true));
  EXPECT_NE(v.rankingSentence.find("geometry"), std::string::npos) << v.rankingSentence;
  EXPECT_NE(v.rankingSentence.find("0.7000"), std::string::npos) << v.rankingSentence;
  // Budgets of nmap's 1 ms: 1× nmap itself, 1.5× mdf, 3× frame at 1 spp, 0.4× none.
  ASSERT_EQ(v.budgets.size(), 4u);
  EXPECT_EQ(v.budgets[0].row, 2);
  EXPECT_EQ(v.budgets[1].row, 3);
  EXPECT_EQ(v.budgets[2].row, 4);
  EXPECT_EQ(v.budgets[3].row, -1);
  EXPECT_NEAR(v.budgets[2].limitSeconds, 3e-3, 1e-15);
  EXPECT_NE(v.budgetSentences[1].find("mdf_1spp"), std::string::npos) << v.budgetSentences[1];
  EXPECT_NE(v.budgetSentences[1].find("1.40× nmap"), std::string::npos) << v.budgetSentences[1];
  EXPECT_NE(v.budgetSentences[3].find("no row is that fast"), std::string::npos);
  EXPECT_NEAR(v.vsBaseline[5], 20, 1e-12);
}

TEST(ReportVerdict, SmallGeometryRanksByTheFullError) {
  // 2 × 0.02 is under the 0.58 spread: the full error judges the shading.
  const bake::Verdict v = computeVerdict(pitted(0.02));
  EXPECT_FALSE(v.geometryDominates);
  EXPECT_EQ(v.rankedBy, "rel_rmse");
  EXPECT_EQ(v.rank, (std::vector<int>{1, 2, 3, 4, 6, 5}));
  // By the full error only gouraud (fastest, most accurate) is on the front.
  EXPECT_EQ(v.pareto, (std::vector<bool>{true, false, false, false, false, false}));
  EXPECT_EQ(v.front, (std::vector<size_t>{0}));
  EXPECT_EQ(v.budgets[2].row, 0);
}

TEST(ReportVerdict, NoPitsMeansTheFullErrorWhateverTheGeometryField) {
  VerdictInput in = pitted(5.0);
  in.hasShadingReference = false;
  const bake::Verdict v = computeVerdict(in);
  EXPECT_FALSE(v.geometryDominates);
  EXPECT_EQ(v.rankedBy, "rel_rmse");
  EXPECT_NE(v.rankingSentence.find("no pits"), std::string::npos);
}

TEST(ReportVerdict, WithoutNmapNoBudgetIsChosen) {
  VerdictInput in = pitted(0.7);
  in.rows.erase(in.rows.begin() + 2);
  const bake::Verdict v = computeVerdict(in);
  EXPECT_EQ(v.baseline, -1);
  for (const bake::BudgetChoice& b : v.budgets) EXPECT_EQ(b.row, -1);
  EXPECT_TRUE(std::isnan(v.vsBaseline[0]));
  EXPECT_NE(v.budgetSentences[0].find("no nmap row"), std::string::npos);
}

TEST(ReportVerdict, TheTimerIsNamed) {
  VerdictInput in = pitted(0.7);
  bake::Verdict v = computeVerdict(in);
  EXPECT_EQ(v.timer, "cpu-clock");
  EXPECT_NE(v.timerSentence.find("CPU clock"), std::string::npos) << v.timerSentence;
  EXPECT_NE(v.timerSentence.find("software rasteriser"), std::string::npos) << v.timerSentence;
  EXPECT_NE(v.timerSentence.find("ratio to nmap"), std::string::npos) << v.timerSentence;
  in.gpuTimer = true;
  in.gl = "egl: NVIDIA H100 PCIe/PCIe/SSE2; OpenGL 4.6.0 NVIDIA";
  v = computeVerdict(in);
  EXPECT_EQ(v.timer, "gl-timer-query");
  EXPECT_NE(v.timerSentence.find("GL timer queries"), std::string::npos) << v.timerSentence;
  EXPECT_EQ(v.timerSentence.find("software"), std::string::npos) << v.timerSentence;
}

}  // namespace

namespace {

render::FloatImage image(int w, int h, std::vector<float> px) {
  render::FloatImage im;
  im.width = w;
  im.height = h;
  im.channels = 3;
  im.pixels = std::move(px);
  return im;
}

// errorNoise against Monte Carlo: a true image T, two rows A and B near it, and 4000
// references R = T + ε with ε normal of the per-value variance given. The measured
// standard deviations of rel(A), rel(B) and rel(A) - rel(B) over the references match
// the delta-method figures (computed from one R and the variance) within 8 %; the
// reference's own rel. RMSE is sqrt(Σ var / Σ T²) within 2 %; the mean of rel(A)² exceeds
// rel_T(A)² by that own rel. RMSE squared (the quadrature bias) within 5 %.
TEST(ReportNoise, TheDeltaMethodMatchesMonteCarlo) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.2f, 1.0f);
  const int w = 24, h = 16;
  const size_t n = size_t(w) * h * 3;
  std::vector<float> t(n), a(n), b(n), var(n);
  for (size_t i = 0; i < n; ++i) {
    t[i] = u(rng);
    a[i] = t[i] * (1 + 0.2f * (u(rng) - 0.6f));
    b[i] = t[i] * (1 + 0.25f * (u(rng) - 0.6f));
    var[i] = 0.01f * u(rng) * t[i];
  }
  const render::FloatImage A = image(w, h, a), B = image(w, h, b), V = image(w, h, var);
  const auto rel = [&](const std::vector<float>& x, const std::vector<float>& r) {
    double e = 0, s = 0;
    for (size_t i = 0; i < n; ++i) {
      e += std::pow(double(x[i]) - r[i], 2);
      s += double(r[i]) * r[i];
    }
    return std::sqrt(e / s);
  };
  const int trials = 4000;
  std::vector<double> ra, rb;
  std::vector<float> r(n);
  bake::ErrorNoise predicted;
  for (int k = 0; k < trials; ++k) {
    for (size_t i = 0; i < n; ++i)
      r[i] = t[i] + std::sqrt(var[i]) * std::normal_distribution<float>(0, 1)(rng);
    ra.push_back(rel(a, r));
    rb.push_back(rel(b, r));
    if (k == 0) predicted = bake::errorNoise({&A, &B}, image(w, h, r), V);
  }
  const auto sd = [](const std::vector<double>& x) {
    const double m = std::accumulate(x.begin(), x.end(), 0.0) / double(x.size());
    double s = 0;
    for (double v : x) s += (v - m) * (v - m);
    return std::sqrt(s / double(x.size() - 1));
  };
  std::vector<double> diff(trials);
  for (int k = 0; k < trials; ++k) diff[size_t(k)] = ra[size_t(k)] - rb[size_t(k)];
  ASSERT_EQ(predicted.rowSigma.size(), 2u);
  EXPECT_NEAR(predicted.rowSigma[0] / sd(ra), 1, 0.08) << predicted.rowSigma[0] << " " << sd(ra);
  EXPECT_NEAR(predicted.rowSigma[1] / sd(rb), 1, 0.08) << predicted.rowSigma[1] << " " << sd(rb);
  EXPECT_NEAR(predicted.pairSigma[0][1] / sd(diff), 1, 0.08)
      << predicted.pairSigma[0][1] << " " << sd(diff);
  EXPECT_EQ(predicted.pairSigma[0][1], predicted.pairSigma[1][0]);
  // The difference is measured more finely than either error: the noise it shares cancels.
  EXPECT_LT(predicted.pairSigma[0][1], std::min(predicted.rowSigma[0], predicted.rowSigma[1]));
  double sumVar = 0, sumT = 0;
  for (size_t i = 0; i < n; ++i) {
    sumVar += var[i];
    sumT += double(t[i]) * t[i];
  }
  const double own = std::sqrt(sumVar / sumT);
  EXPECT_NEAR(predicted.ownRelRmse / own, 1, 0.02);
  double meanSq = 0;
  for (double x : ra) meanSq += x * x / trials;
  EXPECT_NEAR((meanSq - std::pow(rel(a, t), 2)) / (own * own), 1, 0.05);
}

// The flat image: a reference of two values 1 and 3 in equal parts has mean 2, so the flat
// image's rel_rmse is sqrt(1 + 1) / sqrt(1 + 9) per pair of pixels.
TEST(ReportNoise, TheFlatImagesError) {
  std::vector<float> px;
  for (int p = 0; p < 8; ++p)
    for (int c = 0; c < 3; ++c) px.push_back(p % 2 ? 3.0f : 1.0f);
  const bake::ErrorNoise e = bake::errorNoise({}, image(4, 2, px), render::FloatImage{});
  EXPECT_NEAR(e.flatRelRmse, std::sqrt(2.0 / 10.0), 1e-12);
  EXPECT_TRUE(e.rowSigma.empty());
}

// Gouraud at an error of 1.0, over a flat image's 0.9, is on no front and chosen by no
// budget though it is the fastest; mdf and mobius, 0.01 apart with a 2σ of 0.03, are equal
// within the noise, and the plain verdict says both, first.
TEST(ReportVerdict, FlatRowsLeaveTheFrontAndNoiseTiesAreNamed) {
  VerdictInput in;
  in.budgets = {1, 2};
  //          id            technique  spp  seconds  rel   shading
  in.rows = {{"gouraud_1spp", "gouraud", 1, 0.5e-3, 1.00, 1.00},
             {"nmap_1spp", "nmap", 1, 1.0e-3, 0.50, 0.50},
             {"mdf_1spp", "mdf", 1, 1.5e-3, 0.20, 0.20},
             {"mobius_1spp", "mobius", 1, 1.8e-3, 0.21, 0.21},
             {"frame_1spp", "frame", 1, 3.0e-3, 0.10, 0.10}};
  const size_t n = in.rows.size();
  in.fullNoise.flatRelRmse = 0.9;
  in.fullNoise.ownRelRmse = 0.05;
  in.fullNoise.rowSigma.assign(n, 0.02);
  in.fullNoise.pairSigma.assign(n, std::vector<double>(n, 0.015));
  const bake::Verdict v = computeVerdict(in);
  EXPECT_EQ(v.flat, (std::vector<bool>{true, false, false, false, false}));
  EXPECT_EQ(v.pareto, (std::vector<bool>{false, true, true, false, true}));
  ASSERT_EQ(v.budgets.size(), 2u);
  EXPECT_EQ(v.budgets[0].row, 1);  // nmap: gouraud is faster but flat
  EXPECT_EQ(v.budgets[1].row, 2);  // mdf, with mobius as good
  EXPECT_EQ(v.withinNoise, (std::vector<std::pair<size_t, size_t>>{{2, 3}}));
  ASSERT_GE(v.plainSentences.size(), 4u);
  EXPECT_NE(v.plainSentences[0].find("ship nmap_1spp"), std::string::npos) << v.plainSentences[0];
  // mdf is the most accurate within 2 ms, and the faster of it and mobius (equal within the
  // noise): shipped, and said to be.
  EXPECT_NE(v.plainSentences[1].find("ship mdf_1spp: its error (rel. RMSE) 0.200 is the lowest"),
            std::string::npos)
      << v.plainSentences[1];
  EXPECT_NE(v.plainSentences[1].find("the fastest of those as good within the reference's noise"),
            std::string::npos)
      << v.plainSentences[1];
  EXPECT_NE(v.plainSentences[2].find("rel. RMSE of 0.050"), std::string::npos)
      << v.plainSentences[2];
  EXPECT_NE(v.plainSentences[3].find("mdf_1spp and mobius_1spp (differ by 0.01, 2σ 0.03)"),
            std::string::npos)
      << v.plainSentences[3];
  EXPECT_NE(v.plainSentences.back().find("gouraud_1spp (1.000)"), std::string::npos)
      << v.plainSentences.back();
  // mobius made faster than mdf: within 2 ms it is shipped, mdf named as the most accurate.
  {
    VerdictInput faster = in;
    faster.rows[3].frameSeconds = 1.2e-3;
    const bake::Verdict f = computeVerdict(faster);
    EXPECT_NE(f.plainSentences[1].find("ship mobius_1spp (rel. RMSE 0.210, 1.20× nmap): the most "
                                       "accurate row that fast is mdf_1spp (0.200)"),
              std::string::npos)
        << f.plainSentences[1];
  }
  // With a smaller difference's noise no tie; without a flat error gouraud is back on.
  in.fullNoise.pairSigma.assign(n, std::vector<double>(n, 0.001));
  in.fullNoise.flatRelRmse = 0;
  const bake::Verdict w = computeVerdict(in);
  EXPECT_TRUE(w.withinNoise.empty());
  EXPECT_TRUE(w.pareto[0]);
}

}  // namespace
