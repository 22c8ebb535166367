// mdfbake lut: the deformed MDF tabulated into an EXR lookup texture (layout v1,
// docs/lut-format.md), and --report: bake time, lookup time and interpolation error
// against direct evaluation for a list of resolutions.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bake/lut.h"
#include "commands.h"
#include "common.h"
#include "files/atomic_file.h"
#include "mdf/lut.h"
#include "oiio/image_io.h"
#include "params_cli.h"

namespace cli {

namespace {

struct LutOptions {
  CommonOptions common;
  bake::LutRequest request;
  bool report = false;
  std::string resolutions = "4x16,8x32,16x32,16x64,32x64,64x64";
  int reportPoints = 200000;
  double reportMaxTilt = 0.75;
};

int runBake(LutOptions& o) {
  o.request.output = o.common.output;
  Progress progress("lut", o.common.quiet);
  bake::StageResult result;
  try {
    result = bake::runLut(o.request, progress);
  } catch (const bake::InputError& e) {
    throw UsageError(e.what());
  } catch (const bake::Interrupted&) {
    progress.finish();
    std::fprintf(stderr, "mdfbake lut: interrupted; nothing written\n");
    return kExitInterrupted;
  }
  progress.finish();
  const nlohmann::json& s = result.summary;
  if (o.common.json)
    std::cout << s.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  else if (!o.common.quiet)
    progress.note(fmt::format("wrote {} ({}x{}, {}, {:.3f} s to bake)", o.request.output.string(),
                              s["width"].get<int>(), s["height"].get<int>(),
                              s["content"].get<std::string>(), s["bakeSeconds"].get<double>()));
  return kExitOk;
}

// --- --report -------------------------------------------------------------------------

struct ReportRow {
  int deltaRes, hRes;
  double bakeSeconds, lookupNs;
  double rmsRel, maxRel, shareAbove1;
  int64_t points;
};

std::vector<std::pair<int, int>> parseResolutions(const std::string& text) {
  std::vector<std::pair<int, int>> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    int m = 0, n = 0;
    char x = 0, extra = 0;
    std::istringstream in(item);
    if (!(in >> m >> x >> n) || x != 'x' || (in >> extra) || m < 1 || n < 2 || m > 512 || n > 1024)
      throw UsageError("--lut-resolutions " + text + ": '" + item +
                       "' is not MxN with 1 <= M <= 512 and 2 <= N <= 1024");
    out.emplace_back(m, n);
  }
  if (out.empty()) throw UsageError("--lut-resolutions: give at least one MxN");
  return out;
}

// The parameters of one table of the report, checked as `mdfbake lut` checks them.
scene::ResolvedLut reportLayout(const LutOptions& o, int deltaRes, int hRes) {
  scene::LutParams p = o.request.params;
  p.deltaRes = deltaRes;
  p.hRes = hRes;
  scene::ResolvedLut lut;
  try {
    lut = scene::resolveLut(p);
  } catch (const scene::ParamConflict& e) {
    throw UsageError(scene::lutTable().flagMessage(p, e));
  }
  checkMemory(fmt::format("--lut-resolutions {}x{}", deltaRes, hRes), lut.bytes);
  return lut;
}

std::vector<ReportRow> runReportRows(const LutOptions& o, mdf::Variant v, mdf::LutContent content) {
  const auto resolutions = parseResolutions(o.resolutions);
  for (auto [m, n] : resolutions) reportLayout(o, m, n);

  // Random points that are not nodes: q uniform on the disk, Δ uniform on the disk of
  // radius --report-max-tilt. Only points where the MDF is at least 1% of the lobe's
  // peak value N (the visible part of the lobe) count for the relative error.
  std::mt19937_64 rng(o.common.seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  auto disk = [&](double radius) {
    for (;;) {
      const mdf::Vec2<double> p(uni(rng), uni(rng));
      if (p.x * p.x + p.y * p.y < 1) return p * radius;
    }
  };
  struct Sample {
    mdf::Vec2<double> q, delta;
    double exact;
  };
  const scene::LutParams& params = o.request.params;
  const mdf::Lobe<double> lobe{params.ex, params.ey};
  const double floor = 0.01 * std::exp(mdf::logNormalization(lobe));
  std::vector<Sample> samples;
  samples.reserve(size_t(o.reportPoints));
  for (int k = 0; k < o.reportPoints; ++k) {
    Sample s{disk(1.0), disk(o.reportMaxTilt), 0};
    const auto tilt = mdf::Tilt<double>::fromDelta(s.delta);
    if (content == mdf::LutContent::Mdf) {
      s.exact = mdf::deformedMdf(v, lobe, tilt, s.q);
    } else {  // the warp's first channel, T⁻¹(q).x, against a floor of 1e-3
      s.exact = mdf::inverseRadialWarp(s.q, tilt).p.x;
    }
    samples.push_back(s);
  }

  std::vector<ReportRow> rows;
  Progress progress("lut", o.common.quiet);
  for (size_t r = 0; r < resolutions.size(); ++r) {
    const mdf::LutLayout layout =
        reportLayout(o, resolutions[r].first, resolutions[r].second).layout;
    const auto t0 = std::chrono::steady_clock::now();
    mdf::TabulateOptions options;
    options.progress = [](double) { return !interrupted(); };
    mdf::LutImage lut = mdf::tabulate(content, v, lobe, layout, options);
    const auto t1 = std::chrono::steady_clock::now();
    if (lut.pixels.empty() || interrupted()) throw std::runtime_error("interrupted");
    std::vector<float> looked(samples.size());
    for (size_t k = 0; k < samples.size(); ++k)
      looked[k] = mdf::lookupLut(lut, samples[k].q, samples[k].delta);
    const auto t2 = std::chrono::steady_clock::now();
    double sum2 = 0, maxRel = 0;
    int64_t used = 0, above = 0;
    for (size_t k = 0; k < samples.size(); ++k) {
      const double ref = samples[k].exact;
      const double scale = content == mdf::LutContent::Mdf ? ref : std::max(std::abs(ref), 1e-3);
      if (content == mdf::LutContent::Mdf && ref < floor) continue;
      const double rel = std::abs(double(looked[k]) - ref) / scale;
      sum2 += rel * rel;
      maxRel = std::max(maxRel, rel);
      above += rel > 0.01;
      ++used;
    }
    rows.push_back(
        {layout.deltaRes, layout.hRes, std::chrono::duration<double>(t1 - t0).count(),
         std::chrono::duration<double, std::nano>(t2 - t1).count() / double(samples.size()),
         used ? std::sqrt(sum2 / double(used)) : 0.0, maxRel,
         used ? double(above) / double(used) : 0.0, used});
    progress.update(double(r + 1) / double(resolutions.size()));
  }
  progress.finish();
  return rows;
}

std::string reportCsv(const std::vector<ReportRow>& rows) {
  std::string s =
      "delta_res,h_res,bake_s,lookup_ns,rms_rel_error,max_rel_error,share_above_1pct,points\n";
  for (const auto& r : rows)
    s += fmt::format("{},{},{:.6f},{:.2f},{:.6g},{:.6g},{:.6g},{}\n", r.deltaRes, r.hRes,
                     r.bakeSeconds, r.lookupNs, r.rmsRel, r.maxRel, r.shareAbove1, r.points);
  return s;
}

nlohmann::json reportJson(const LutOptions& o, const std::vector<ReportRow>& rows) {
  const scene::LutParams& p = o.request.params;
  nlohmann::json out = {{"command", "lut --report"},
                        {"variant", p.variant},
                        {"content", p.content},
                        {"ex", p.ex},
                        {"ey", p.ey},
                        {"seed", o.common.seed},
                        {"maxTilt", o.reportMaxTilt}};
  nlohmann::json list = nlohmann::json::array();
  for (const auto& r : rows)
    list.push_back({{"deltaRes", r.deltaRes},
                    {"hRes", r.hRes},
                    {"bakeSeconds", r.bakeSeconds},
                    {"lookupNs", r.lookupNs},
                    {"rmsRelError", r.rmsRel},
                    {"maxRelError", r.maxRel},
                    {"shareAbove1pct", r.shareAbove1},
                    {"points", r.points}});
  out["rows"] = list;
  return out;
}

int runReport(LutOptions& o) {
  if (!o.common.output.empty()) {
    const auto ext = o.common.output.extension();
    if (ext != ".csv" && ext != ".json")
      throw UsageError("-o " + o.common.output.string() +
                       ": the report is written as .csv or .json");
    checkOutputPath("-o", o.common.output);
  }
  const scene::LutParams& p = o.request.params;
  const scene::ResolvedLut lut = reportLayout(o, int(p.deltaRes), int(p.hRes));
  const mdf::Variant v = lut.variant;
  const mdf::LutContent content = lut.content;
  const auto rows = runReportRows(o, v, content);
  if (!o.common.output.empty())
    render::writeTextAtomically(
        o.common.output,
        o.common.output.extension() == ".json"
            ? reportJson(o, rows).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
                  "\n"
            : reportCsv(rows));
  if (o.common.json) {
    std::cout << reportJson(o, rows).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
              << "\n";
    return kExitOk;
  }
  std::cout << fmt::format(
      "LUT error against run time: variant {}, content {}, e_x = {}, e_y = {}\n", p.variant,
      p.content, p.ex, p.ey);
  std::cout << fmt::format("{} random points (seed {}), q on the disk, |Δ| <= {}; {}\n\n",
                           o.reportPoints, o.common.seed, o.reportMaxTilt,
                           content == mdf::LutContent::Mdf
                               ? "relative error where D >= 1% of the lobe's peak"
                               : "error of T⁻¹(q).x relative to max(|x|, 1e-3)");
  std::cout << fmt::format("{:>6} {:>6} {:>10} {:>11} {:>12} {:>12} {:>9}\n", "M", "N", "bake s",
                           "lookup ns", "RMS rel", "max rel", ">1%");
  for (const auto& r : rows)
    std::cout << fmt::format("{:>6} {:>6} {:>10.4f} {:>11.1f} {:>12.3e} {:>12.3e} {:>8.2f}%\n",
                             r.deltaRes, r.hRes, r.bakeSeconds, r.lookupNs, r.rmsRel, r.maxRel,
                             100 * r.shareAbove1);
  return kExitOk;
}

}  // namespace

Command registerLut(CLI::App& root) {
  auto o = std::make_shared<LutOptions>();
  CLI::App* cmd = root.add_subcommand(
      "lut",
      "Tabulate an MDF variant (or the warp) into an EXR lookup texture, layout v1 "
      "(docs/lut-format.md); --report measures bake time, lookup time and error per resolution. "
      "The table's parameters are also the keys of a scene's [lut] (ex, ey: [material]).");
  addCommonOptions(*cmd, o->common, kOutput | kThreads | kQuiet | kJson | kSeed,
                   "the EXR file to write (with --report: a .csv or .json copy of the table)");
  addParams(*cmd, scene::lutTable(), o->request.params);
  cmd->add_flag("--report", o->report,
                "measure bake time, lookup time and error for --lut-resolutions");
  cmd->add_option("--lut-resolutions", o->resolutions, "--report: comma list of MxN table sizes")
      ->capture_default_str();
  cmd->add_option("--report-points", o->reportPoints, "--report: random points per resolution")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--report-max-tilt", o->reportMaxTilt,
                  "--report: largest |Δ| of the random tilts")
      ->check(finiteRange(0, 0.99))
      ->capture_default_str();
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return o->report ? runReport(*o) : runBake(*o);
          }};
}

}  // namespace cli
