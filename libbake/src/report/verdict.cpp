#include "report/verdict.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace bake {

std::vector<bool> paretoFlags(const std::vector<double>& seconds,
                              const std::vector<double>& error) {
  const size_t n = std::min(seconds.size(), error.size());
  auto valid = [&](size_t k) {
    return std::isfinite(seconds[k]) && seconds[k] > 0 && std::isfinite(error[k]);
  };
  std::vector<bool> out(n, false);
  for (size_t k = 0; k < n; ++k) {
    if (!valid(k)) continue;
    bool dominated = false;
    for (size_t j = 0; j < n && !dominated; ++j)
      dominated = j != k && valid(j) && seconds[j] <= seconds[k] && error[j] <= error[k] &&
                  (seconds[j] < seconds[k] || error[j] < error[k]);
    out[k] = !dominated;
  }
  return out;
}

namespace {

std::string ratio(double x) {
  return std::isfinite(x) ? fmt::format("{:.2f}× nmap", x) : std::string("nmap not timed");
}

// What ranks (verdict.h): the shading-only error when twice the geometry term exceeds the
// spread of the rows' shading errors. Sets shadingSpread, geometryDominates, rankedBy.
void chooseRanking(const VerdictInput& in, Verdict& v) {
  double lo = INFINITY, hi = -INFINITY;
  for (const VerdictRow& r : in.rows)
    if (std::isfinite(r.shadingRelRmse)) {
      lo = std::min(lo, r.shadingRelRmse);
      hi = std::max(hi, r.shadingRelRmse);
    }
  v.shadingSpread = hi >= lo ? hi - lo : 0;
  v.geometryDominates = in.hasShadingReference && std::isfinite(in.geometryRelRmse) &&
                        2 * in.geometryRelRmse > v.shadingSpread;
  v.rankedBy = v.geometryDominates ? "shading_rel_rmse" : "rel_rmse";
}

// Each row's ranked error and frame time, and the error's name in the sentences.
struct RowMeasures {
  std::vector<double> error, seconds;
  std::string errorName;
};

RowMeasures rowMeasures(const VerdictInput& in, const Verdict& v) {
  const size_t n = in.rows.size();
  RowMeasures m{std::vector<double>(n), std::vector<double>(n),
                v.geometryDominates ? "shading-only rel. RMSE" : "rel. RMSE"};
  for (size_t k = 0; k < n; ++k) {
    m.error[k] = v.geometryDominates ? in.rows[k].shadingRelRmse : in.rows[k].relRmse;
    m.seconds[k] = in.rows[k].frameSeconds;
  }
  return m;
}

// Rank: by the ranked error, ties by frame time, then by row order.
std::vector<int> ranks(const RowMeasures& m) {
  const size_t n = m.error.size();
  auto errorOrInf = [&](size_t k) { return std::isfinite(m.error[k]) ? m.error[k] : INFINITY; };
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (errorOrInf(a) != errorOrInf(b)) return errorOrInf(a) < errorOrInf(b);
    return m.seconds[a] < m.seconds[b];
  });
  std::vector<int> rank(n, 0);
  for (size_t k = 0; k < n; ++k) rank[order[k]] = int(k + 1);
  return rank;
}

// A row in a sentence: its id, error, frame time and ratio to nmap.
std::string describe(const VerdictInput& in, const Verdict& v, const RowMeasures& m, size_t k) {
  return fmt::format("{} ({} {:.4f}, {:.3f} ms, {})", in.rows[k].id, m.errorName, m.error[k],
                     1e3 * m.seconds[k], ratio(v.vsBaseline[k]));
}

std::string rankingSentence(const VerdictInput& in, const Verdict& v) {
  if (!in.hasShadingReference)
    return "Ranked by rel. RMSE against the reference (rel_rmse): the scene has no pits, so there "
           "is no geometry term to set apart.";
  if (v.geometryDominates)
    return fmt::format(
        "Ranked by the shading-only rel. RMSE (shading_rel_rmse), the error a shading technique "
        "can fix: the real geometry moves the reference {:.4f} from what an exact normal map "
        "gives, and twice that exceeds the {:.4f} spread of the rows' shading errors, so the "
        "full rel. RMSE would order them by parallax, masking and shadows that no normal-map "
        "technique models (both errors are in the table).",
        in.geometryRelRmse, v.shadingSpread);
  return fmt::format(
      "Ranked by rel. RMSE against the full reference (rel_rmse): the real geometry moves it "
      "only {:.4f} from the shading-only reference, under half the {:.4f} spread of the rows' "
      "shading errors, so the full error judges the shading.",
      in.geometryRelRmse, v.shadingSpread);
}

std::string frontSentence(const VerdictInput& in, const Verdict& v, const RowMeasures& m) {
  if (v.front.empty()) return "Pareto front: no row has a positive frame time and a finite error.";
  std::string list;
  for (size_t k : v.front) list += (list.empty() ? "" : ", ") + describe(in, v, m, k);
  return fmt::format(
      "Pareto front of {} against frame time (no other row both as fast and as accurate, one "
      "strictly), fastest first: {}.",
      m.errorName, list);
}

// Each budget's most accurate row within it (by rank) and its sentence; `base` is nmap's
// 1-spp frame time (NaN without it).
void addBudgets(const VerdictInput& in, const RowMeasures& m, double base, Verdict& v) {
  const size_t n = in.rows.size();
  for (double b : in.budgets) {
    BudgetChoice c;
    c.budget = b;
    c.limitSeconds = b * base;
    if (base > 0)
      for (size_t k = 0; k < n; ++k)
        if (std::isfinite(m.error[k]) && m.seconds[k] <= c.limitSeconds * (1 + 1e-12) &&
            (c.row < 0 || v.rank[k] < v.rank[size_t(c.row)]))
          c.row = int(k);
    std::string s;
    if (!(base > 0))
      s = fmt::format("Within {:g}× nmap's frame: no nmap row at 1 spp was timed.", b);
    else if (c.row < 0)
      s = fmt::format("Within {:g}× nmap's frame ({:.3f} ms): no row is that fast.", b,
                      1e3 * c.limitSeconds);
    else
      s = fmt::format("Within {:g}× nmap's frame ({:.3f} ms) the most accurate is {}.", b,
                      1e3 * c.limitSeconds, describe(in, v, m, size_t(c.row)));
    v.budgets.push_back(c);
    v.budgetSentences.push_back(std::move(s));
  }
}

std::string timerSentence(const VerdictInput& in) {
  const bool software =
      in.gl.find("llvmpipe") != std::string::npos || in.gl.find("softpipe") != std::string::npos;
  return fmt::format(
      "Frame times by {} ({}){}",
      in.gpuTimer ? "GL timer queries (GL_TIME_ELAPSED around the "
                    "frames)"
                  : "the CPU clock around glFinish",
      in.gl,
      software ? ": a software rasteriser, whose absolute times and order of cheap techniques "
                 "do not carry over to a GPU; the ratio to nmap, given with each row, is the "
                 "figure that carries over best."
               : ".");
}

}  // namespace

Verdict computeVerdict(const VerdictInput& in) {
  const size_t n = in.rows.size();
  Verdict v;
  v.timer = in.gpuTimer ? "gl-timer-query" : "cpu-clock";
  chooseRanking(in, v);
  const RowMeasures m = rowMeasures(in, v);
  v.rank = ranks(m);
  v.pareto = paretoFlags(m.seconds, m.error);
  for (size_t k = 0; k < n; ++k)
    if (v.pareto[k]) v.front.push_back(k);
  std::stable_sort(v.front.begin(), v.front.end(),
                   [&](size_t a, size_t b) { return m.seconds[a] < m.seconds[b]; });
  for (size_t k = 0; k < n; ++k)
    if (in.rows[k].technique == "nmap" && in.rows[k].samples == 1) v.baseline = int(k);
  const double base = v.baseline >= 0 ? m.seconds[size_t(v.baseline)] : NAN;
  for (size_t k = 0; k < n; ++k) v.vsBaseline.push_back(base > 0 ? m.seconds[k] / base : NAN);
  v.rankingSentence = rankingSentence(in, v);
  v.frontSentence = frontSentence(in, v, m);
  addBudgets(in, m, base, v);
  v.timerSentence = timerSentence(in);
  return v;
}

}  // namespace bake
