#include "report/verdict.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "oiio/image_io.h"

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

ErrorNoise errorNoise(const std::vector<const render::FloatImage*>& rows,
                      const render::FloatImage& reference, const render::FloatImage& variance) {
  ErrorNoise out;
  const size_t n = size_t(reference.width) * size_t(reference.height);
  const int rc = reference.channels;
  if (n == 0 || rc < 3) return out;
  // The flat image of the reference's mean colour (per channel), and sqrt(Σ R²).
  double mean[3] = {0, 0, 0}, sumR2 = 0;
  for (size_t p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c) {
      const double r = reference.pixels[p * rc + c];
      mean[c] += r / double(n);
      sumR2 += r * r;
    }
  double flat2 = 0;
  for (size_t p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c) flat2 += std::pow(reference.pixels[p * rc + c] - mean[c], 2);
  const double normR = std::sqrt(sumR2);
  out.flatRelRmse = normR > 0 ? std::sqrt(flat2) / normR : 0;
  const int vc = variance.channels;
  if (normR <= 0 || vc < 3 || size_t(variance.width) * size_t(variance.height) != n) return out;
  double sumVar = 0;
  for (size_t p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c) sumVar += std::max(0.0f, variance.pixels[p * vc + c]);
  out.ownRelRmse = std::sqrt(sumVar) / normR;
  // The delta method of MATH.md section 15 at the reference as measured:
  // -||R|| d rel_k / dR_i = alpha_k A_i + gamma_k R_i, alpha_k = 1 / ||A - R||,
  // gamma_k = rel_k / ||R|| - alpha_k; the quadratic form Σ var (alpha A + gamma R)² holds
  // gamma² Σ var² of noise, of which half stays as the second-order spread of ||ε||².
  double sumVar2 = 0;
  for (size_t p = 0; p < n; ++p)
    for (int c = 0; c < 3; ++c) sumVar2 += std::pow(std::max(0.0f, variance.pixels[p * vc + c]), 2);
  const size_t m = rows.size();
  std::vector<double> alpha(m), gamma(m);
  for (size_t k = 0; k < m; ++k) {
    const render::FloatImage& a = *rows[k];
    if (size_t(a.width) * size_t(a.height) != n || a.channels < 3) {
      out.rowSigma.clear();
      return out;
    }
    double e2 = 0;
    for (size_t p = 0; p < n; ++p)
      for (int c = 0; c < 3; ++c)
        e2 += std::pow(double(a.pixels[p * a.channels + c]) - reference.pixels[p * rc + c], 2);
    alpha[k] = e2 > 0 ? 1 / std::sqrt(e2) : 0;
    gamma[k] = std::sqrt(e2) / sumR2 - alpha[k];
  }
  // Σ var (X + g R)² - g² Σ var² / 2, X = a_k A_k - a_j A_j (j = k: the row alone).
  const auto spread = [&](size_t k, size_t j) {
    const render::FloatImage &a = *rows[k], &b = *rows[j];
    const double ak = alpha[k], aj = j == k ? 0 : alpha[j];
    const double g = gamma[k] - (j == k ? 0 : gamma[j]);
    double s = 0;
    for (size_t p = 0; p < n; ++p)
      for (int c = 0; c < 3; ++c) {
        const double x = ak * a.pixels[p * a.channels + c] - aj * b.pixels[p * b.channels + c] +
                         g * reference.pixels[p * rc + c];
        s += std::max(0.0f, variance.pixels[p * vc + c]) * x * x;
      }
    // The correction assumes the noise the variance states; where a row lies nearer the
    // reference than that noise allows, it is kept to half (MATH.md section 15).
    return std::sqrt(std::max(0.5 * s, s - 0.5 * g * g * sumVar2)) / normR;
  };
  out.rowSigma.assign(m, 0);
  out.pairSigma.assign(m, std::vector<double>(m, 0));
  for (size_t k = 0; k < m; ++k) {
    out.rowSigma[k] = spread(k, k);
    for (size_t j = k + 1; j < m; ++j) out.pairSigma[k][j] = out.pairSigma[j][k] = spread(k, j);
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
      s = fmt::format(
          "Within {:g}× nmap's frame ({:.3f} ms): no row is that fast and better than a "
          "flat image.",
          b, 1e3 * c.limitSeconds);
    else
      s = fmt::format("Within {:g}× nmap's frame ({:.3f} ms) the most accurate is {}.", b,
                      1e3 * c.limitSeconds, describe(in, v, m, size_t(c.row)));
    v.budgets.push_back(c);
    v.budgetSentences.push_back(std::move(s));
  }
}

// Whether rows a and b differ by no more than twice the noise of their difference.
bool equalWithinNoise(const ErrorNoise& noise, const RowMeasures& m, size_t a, size_t b) {
  if (noise.pairSigma.size() <= std::max(a, b)) return false;
  return std::abs(m.error[a] - m.error[b]) <= 2 * noise.pairSigma[a][b];
}

// The plain-words verdict (verdict.h): the budgets' choices with the rows as good within
// the noise, the noise itself, the rows no better than a flat image.
std::vector<std::string> plainSentences(const VerdictInput& in, const Verdict& v,
                                        const RowMeasures& m, const ErrorNoise& noise,
                                        double base) {
  std::vector<std::string> out;
  const size_t n = in.rows.size();
  const auto err = [&](size_t k) { return fmt::format("{:.3f}", m.error[k]); };
  for (const BudgetChoice& c : v.budgets) {
    if (!(base > 0)) {
      out.push_back(fmt::format("No budget can be judged: no nmap row at 1 spp was timed."));
      break;
    }
    const std::string within =
        fmt::format("Within {:g}× nmap's frame ({:.3f} ms)", c.budget, 1e3 * c.limitSeconds);
    if (c.row < 0) {
      out.push_back(within + ": no technique that fast does better than a flat image.");
      continue;
    }
    // The most accurate row that fast, and the fastest of those as good within the noise.
    const size_t best = size_t(c.row);
    std::vector<size_t> equals;
    for (size_t k = 0; k < n; ++k)
      if (k != best && !v.flat[k] && std::isfinite(m.error[k]) &&
          m.seconds[k] <= c.limitSeconds * (1 + 1e-12) && equalWithinNoise(noise, m, best, k))
        equals.push_back(k);
    size_t ship = best;
    for (size_t k : equals)
      if (m.seconds[k] < m.seconds[ship]) ship = k;
    if (ship == best) {
      out.push_back(
          fmt::format("{}, ship {}: its error ({}) {} is the lowest of the rows that "
                      "fast{}.",
                      within, in.rows[best].id, m.errorName, err(best),
                      equals.empty() ? ""
                                     : ", and it is the fastest of those as good "
                                       "within the reference's noise"));
      continue;
    }
    std::string others;
    for (size_t k : equals)
      if (k != ship)
        others += fmt::format("{}{} ({})", others.empty() ? "" : ", ", in.rows[k].id, err(k));
    out.push_back(fmt::format(
        "{}, ship {} ({} {}, {:.2f}× nmap): the most accurate row that fast is {} ({}), and {} "
        "is as good within the reference's noise and the fastest of those{}.",
        within, in.rows[ship].id, m.errorName, err(ship), v.vsBaseline[ship], in.rows[best].id,
        err(best), in.rows[ship].id, others.empty() ? "" : " (also as good: " + others + ")"));
  }
  if (!noise.rowSigma.empty() && noise.rowSigma.size() == n) {
    double lo = INFINITY, hi = 0;
    for (size_t k = 0; k < n; ++k)
      if (!v.flat[k] && std::isfinite(m.error[k])) {
        lo = std::min(lo, 2 * noise.rowSigma[k]);
        hi = std::max(hi, 2 * noise.rowSigma[k]);
      }
    if (hi >= lo && hi < 1e-4)
      out.push_back(fmt::format(
          "The reference's noise, from its per-pixel variance (MATH.md section 15), is "
          "negligible here (its own rel. RMSE {:.2g}, each row's error uncertain by under "
          "±0.0001): the differences in the table are the techniques'.",
          noise.ownRelRmse));
    std::string below;
    for (size_t k = 0; k < n; ++k)
      if (!v.flat[k] && m.error[k] < noise.ownRelRmse && below.size() < 200)
        below += fmt::format("{}{} {}", below.empty() ? "" : ", ", in.rows[k].id, err(k));
    if (hi >= lo && hi >= 1e-4 && !below.empty())
      out.push_back(fmt::format(
          "The reference's per-pixel variance (MATH.md section 15) states a noise of rel. RMSE "
          "{:.3f}, but rows measure below it ({}): the samples of a pixel are not independent "
          "(a stratified or edge-dominated variance), so the figures below, ±{:.2g} to ±{:.2g} "
          "(2σ) on each row's error, are upper bounds.",
          noise.ownRelRmse, below, lo, hi));
    else if (hi >= lo)
      out.push_back(fmt::format(
          "The reference's own noise, from its per-pixel variance (MATH.md section 15), is a "
          "rel. RMSE of {:.3f}: every row's error holds it in quadrature, so none measures "
          "below it; it makes each row's error uncertain by ±{:.2g} to ±{:.2g} (2σ), and a "
          "difference between two rows, which share the reference, by its own 2σ, given "
          "below where it explains the difference.",
          noise.ownRelRmse, lo, hi));
    std::string pairs;
    for (const auto& [a, b] : v.withinNoise)
      pairs += fmt::format("{}{} and {} (differ by {:.2g}, 2σ {:.2g})", pairs.empty() ? "" : "; ",
                           in.rows[a].id, in.rows[b].id, std::abs(m.error[a] - m.error[b]),
                           2 * noise.pairSigma[a][b]);
    out.push_back(pairs.empty()
                      ? std::string("Each row differs from the next in the ranking by more than "
                                    "twice the noise of the difference: the order is not the "
                                    "reference's noise.")
                      : "Equal within the reference's noise, so their order is chance: " + pairs +
                            ".");
  } else {
    out.push_back(
        "The reference's noise is unknown (no variance image): nothing is said of which "
        "differences it explains.");
  }
  std::string flat;
  for (size_t k = 0; k < n; ++k)
    if (v.flat[k])
      flat += fmt::format("{}{} ({})", flat.empty() ? "" : ", ", in.rows[k].id, err(k));
  if (!flat.empty())
    out.push_back(fmt::format(
        "No better than a flat image of the reference's mean colour (error {:.3f}), and so left "
        "off the front and the budgets: {}.",
        noise.flatRelRmse, flat));
  return out;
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
  v.noise = v.geometryDominates ? in.shadingNoise : in.fullNoise;
  const ErrorNoise& noise = v.noise;
  v.rank = ranks(m);
  // A row no better than a flat image is on no front and in no budget.
  RowMeasures kept = m;
  for (size_t k = 0; k < n; ++k) {
    v.flat.push_back(noise.flatRelRmse > 0 && m.error[k] >= noise.flatRelRmse);
    if (v.flat[k]) kept.error[k] = NAN;
  }
  v.pareto = paretoFlags(m.seconds, kept.error);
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
  addBudgets(in, kept, base, v);
  // Neighbours in the ranking (flat rows left out) equal within the noise.
  std::vector<size_t> byRank;
  for (size_t k = 0; k < n; ++k)
    if (std::isfinite(kept.error[k])) byRank.push_back(k);
  std::sort(byRank.begin(), byRank.end(),
            [&](size_t a, size_t b) { return v.rank[a] < v.rank[b]; });
  for (size_t i = 1; i < byRank.size(); ++i)
    if (equalWithinNoise(noise, m, byRank[i - 1], byRank[i]))
      v.withinNoise.emplace_back(byRank[i - 1], byRank[i]);
  v.plainSentences = plainSentences(in, v, m, noise, base);
  v.timerSentence = timerSentence(in);
  return v;
}

}  // namespace bake
