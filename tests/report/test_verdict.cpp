// The report's verdict (libbake/src/report/verdict.h) as a pure function: Pareto flags
// against a brute-force sort-and-sweep, which error ranks (the geometry-dominated case),
// the budgets relative to nmap, the timer sentence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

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
