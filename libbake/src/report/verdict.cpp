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

}  // namespace

Verdict computeVerdict(const VerdictInput& in) {
  const size_t n = in.rows.size();
  Verdict v;
  v.timer = in.gpuTimer ? "gl-timer-query" : "cpu-clock";

  // What ranks: see verdict.h.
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
  std::vector<double> error(n), seconds(n);
  for (size_t k = 0; k < n; ++k) {
    error[k] = v.geometryDominates ? in.rows[k].shadingRelRmse : in.rows[k].relRmse;
    seconds[k] = in.rows[k].frameSeconds;
  }
  auto errorOrInf = [&](size_t k) { return std::isfinite(error[k]) ? error[k] : INFINITY; };

  // Rank: by the ranked error, ties by frame time, then by row order.
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (errorOrInf(a) != errorOrInf(b)) return errorOrInf(a) < errorOrInf(b);
    return seconds[a] < seconds[b];
  });
  v.rank.assign(n, 0);
  for (size_t k = 0; k < n; ++k) v.rank[order[k]] = int(k + 1);

  v.pareto = paretoFlags(seconds, error);
  for (size_t k = 0; k < n; ++k)
    if (v.pareto[k]) v.front.push_back(k);
  std::stable_sort(v.front.begin(), v.front.end(),
                   [&](size_t a, size_t b) { return seconds[a] < seconds[b]; });

  for (size_t k = 0; k < n; ++k)
    if (in.rows[k].technique == "nmap" && in.rows[k].samples == 1) v.baseline = int(k);
  const double base = v.baseline >= 0 ? seconds[size_t(v.baseline)] : NAN;
  for (size_t k = 0; k < n; ++k) v.vsBaseline.push_back(base > 0 ? seconds[k] / base : NAN);

  const std::string errorName = v.geometryDominates ? "shading-only rel. RMSE" : "rel. RMSE";
  auto describe = [&](size_t k) {
    return fmt::format("{} ({} {:.4f}, {:.3f} ms, {})", in.rows[k].id, errorName, error[k],
                       1e3 * seconds[k], ratio(v.vsBaseline[k]));
  };

  // The sentences.
  if (!in.hasShadingReference)
    v.rankingSentence =
        "Ranked by rel. RMSE against the reference (rel_rmse): the scene has no pits, so there "
        "is no geometry term to set apart.";
  else if (v.geometryDominates)
    v.rankingSentence = fmt::format(
        "Ranked by the shading-only rel. RMSE (shading_rel_rmse), the error a shading technique "
        "can fix: the real geometry moves the reference {:.4f} from what an exact normal map "
        "gives, and twice that exceeds the {:.4f} spread of the rows' shading errors, so the "
        "full rel. RMSE would order them by parallax, masking and shadows that no normal-map "
        "technique models (both errors are in the table).",
        in.geometryRelRmse, v.shadingSpread);
  else
    v.rankingSentence = fmt::format(
        "Ranked by rel. RMSE against the full reference (rel_rmse): the real geometry moves it "
        "only {:.4f} from the shading-only reference, under half the {:.4f} spread of the rows' "
        "shading errors, so the full error judges the shading.",
        in.geometryRelRmse, v.shadingSpread);

  if (v.front.empty()) {
    v.frontSentence = "Pareto front: no row has a positive frame time and a finite error.";
  } else {
    std::string list;
    for (size_t k : v.front) list += (list.empty() ? "" : ", ") + describe(k);
    v.frontSentence = fmt::format(
        "Pareto front of {} against frame time (no other row both as fast and as accurate, one "
        "strictly), fastest first: {}.",
        errorName, list);
  }

  for (double b : in.budgets) {
    BudgetChoice c;
    c.budget = b;
    c.limitSeconds = b * base;
    if (base > 0)
      for (size_t k = 0; k < n; ++k)
        if (std::isfinite(error[k]) && seconds[k] <= c.limitSeconds * (1 + 1e-12) &&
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
                      1e3 * c.limitSeconds, describe(size_t(c.row)));
    v.budgets.push_back(c);
    v.budgetSentences.push_back(std::move(s));
  }

  const bool software =
      in.gl.find("llvmpipe") != std::string::npos || in.gl.find("softpipe") != std::string::npos;
  v.timerSentence = fmt::format(
      "Frame times by {} ({}){}",
      in.gpuTimer ? "GL timer queries (GL_TIME_ELAPSED around the "
                    "frames)"
                  : "the CPU clock around glFinish",
      in.gl,
      software ? ": a software rasteriser, whose absolute times and order of cheap techniques "
                 "do not carry over to a GPU; the ratio to nmap, given with each row, is the "
                 "figure that carries over best."
               : ".");
  return v;
}

}  // namespace bake
