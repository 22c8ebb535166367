// The report's verdict (bake/report.h): which rows are on the Pareto front of error
// against frame time, each row's rank, the most accurate row within each frame budget
// (a multiple of nmap's frame at 1 spp), and which error ranks them, with one sentence
// each. Pure: numbers in, numbers and sentences out (tested without rendering).
//
// The error ranked: rel_rmse against the full reference, unless the scene has pits and
// the geometry dominates: by the triangle inequality a row's rel_rmse lies within about
// geometryRelRmse (the shading-only reference against the full one) of its
// shading_rel_rmse, so when 2 · geometryRelRmse exceeds the spread of shading_rel_rmse
// over the rows (max - min), the full error can reorder even the best and the worst
// technique by parallax, masking and shadows that no normal-map technique models. The
// verdict then ranks by shading_rel_rmse, the error a shading technique can fix.
//
// The reference's noise (MATH.md section 15): each row's error is uncertain through the
// reference's Monte Carlo noise; two rows whose errors differ by no more than twice the
// standard deviation of their difference are called equal within it. A row whose error is
// no better than a flat image's (the reference's mean colour) is left off the front.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace render {
struct FloatImage;
}

namespace bake {

// The noise of rel_rmse against one reference (MATH.md section 15), from its per-pixel
// variance of the mean: each row's standard deviation, each pair's standard deviation of
// the difference, the reference's own rel. RMSE sqrt(Σ var) / sqrt(Σ R²) (it adds to every
// row's error in quadrature), and the rel_rmse of a flat image of the reference's mean
// colour. Without a variance (an empty image) only flatRelRmse is set.
struct ErrorNoise {
  std::vector<double> rowSigma;
  std::vector<std::vector<double>> pairSigma;
  double ownRelRmse = 0;
  double flatRelRmse = 0;
};
ErrorNoise errorNoise(const std::vector<const render::FloatImage*>& rows,
                      const render::FloatImage& reference, const render::FloatImage& variance);

struct VerdictRow {
  std::string id, technique;
  int samples = 1;
  double frameSeconds = 0;
  double relRmse = 0, shadingRelRmse = 0;
};

struct VerdictInput {
  std::vector<VerdictRow> rows;
  bool hasShadingReference = false;  // a scene with pits: shadingRelRmse and the geometry term
  double geometryRelRmse = 0;        // the shading-only reference against the full one
  std::vector<double> budgets;       // frame budgets, multiples of nmap's 1-spp frame
  bool gpuTimer = false;             // timed by GL timer queries; else by the CPU clock
  std::string gl;  // the context's description (GL_RENDERER: llvmpipe is named as software)
  // The noise of each error (errorNoise against the full and the shading-only reference);
  // empty sigmas: unknown, nothing said of the noise; flatRelRmse 0: no flat check.
  ErrorNoise fullNoise, shadingNoise;
};

struct BudgetChoice {
  double budget = 0;        // multiple of nmap's 1-spp frame
  double limitSeconds = 0;  // budget × nmap's frame
  int row = -1;             // the most accurate row within it (-1: none)
};

struct Verdict {
  std::string rankedBy;  // the CSV column: "rel_rmse" or "shading_rel_rmse"
  bool geometryDominates = false;
  double shadingSpread = 0;        // max - min shading_rel_rmse over the rows
  std::vector<bool> pareto;        // per row
  std::vector<bool> flat;          // per row: ranked error no better than a flat image's
  ErrorNoise noise;                // that of the ranked error (fullNoise or shadingNoise)
  std::vector<int> rank;           // per row, 1 = the smallest ranked error
  std::vector<size_t> front;       // the Pareto rows by increasing frame time
  int baseline = -1;               // nmap's 1-spp row (-1: none)
  std::vector<double> vsBaseline;  // per row: frame time / nmap's (NaN without nmap)
  std::vector<BudgetChoice> budgets;
  std::string timer;  // "gl-timer-query" or "cpu-clock"
  // Pairs of rows (by rank, the better first) whose errors are equal within the noise.
  std::vector<std::pair<size_t, size_t>> withinNoise;
  // The verdict in plain words, first: which technique to ship within each budget (and
  // which are as good within the noise), the reference's noise, the rows no better than a
  // flat image. Then one sentence each: what ranks, the front, each budget, the timer.
  std::vector<std::string> plainSentences;
  std::string rankingSentence, frontSentence, timerSentence;
  std::vector<std::string> budgetSentences;
};

// Pareto flags of points (seconds, error): a point is on the front when no other point is
// at most as slow and at most as wrong and better in one of the two. Points with a
// non-finite or non-positive time, or a non-finite error, are not on it.
std::vector<bool> paretoFlags(const std::vector<double>& seconds, const std::vector<double>& error);

Verdict computeVerdict(const VerdictInput& input);

}  // namespace bake
