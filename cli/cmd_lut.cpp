// mdfbake lut: the deformed MDF tabulated into an EXR lookup texture (layout v1,
// docs/lut-format.md), and --report: bake time, lookup time and interpolation error
// against direct evaluation for a list of resolutions.
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "mdf/lut.h"
#include "render/atomic_file.h"
#include "render/image_io.h"

namespace cli {

namespace {

struct LutOptions {
  CommonOptions common;
  MaterialOptions material;
  int deltaRes = 32;
  int hRes = 64;
  std::string content = "mdf";
  bool half = false;
  std::string compression = "zip";
  bool report = false;
  std::string resolutions = "4x16,8x32,16x32,16x64,32x64,64x64";
  int reportPoints = 200000;
  double reportMaxTilt = 0.75;
};

constexpr int kMaxRes = 1 << 15;

mdf::LutLayout layoutFor(mdf::Variant v, mdf::LutContent content, int deltaRes, int hRes) {
  // D alone does not depend on Δ: its table is the single N×N base tile.
  const bool base = content == mdf::LutContent::Mdf && v == mdf::Variant::Aniso;
  return {base ? 1 : deltaRes, hRes};
}

void checkLayout(const mdf::LutLayout& layout, mdf::LutContent content) {
  const double bytes = double(layout.texels()) * mdf::LutLayout::channels(content) * 4.0 * 2.0;
  if (layout.side() > kMaxRes)
    throw UsageError(fmt::format("--delta-res {} x --h-res {} = {} pixels a side; at most {}",
                                 layout.deltaRes, layout.hRes, layout.side(), kMaxRes));
  checkMemory(fmt::format("--delta-res {} --h-res {}", layout.deltaRes, layout.hRes), bytes);
}

mdf::LutImage bake(const LutOptions& o, mdf::Variant v, mdf::LutContent content,
                   const mdf::LutLayout& layout, bool quiet) {
  Progress progress(fmt::format("lut {}x{}", layout.deltaRes, layout.hRes), quiet);
  mdf::TabulateOptions options;
  options.progress = [&](double f) { return progress.update(f); };
  mdf::LutImage lut = mdf::tabulate(content, v, {o.material.ex, o.material.ey}, layout, options);
  progress.finish();
  return lut;
}

int runBake(const LutOptions& o) {
  if (o.common.output.empty()) throw UsageError("-o/--output: give the EXR file to write");
  if (o.common.output.extension() != ".exr")
    throw UsageError("-o " + o.common.output.string() + ": a LUT is written as OpenEXR (.exr)");
  checkOutputPath("-o", o.common.output);
  const mdf::Variant v = o.material.parsedVariant();
  const mdf::LutContent content = o.content == "warp" ? mdf::LutContent::Warp : mdf::LutContent::Mdf;
  const mdf::LutLayout layout = layoutFor(v, content, o.deltaRes, o.hRes);
  checkLayout(layout, content);

  const auto t0 = std::chrono::steady_clock::now();
  mdf::LutImage lut = bake(o, v, content, layout, o.common.quiet);
  if (lut.pixels.empty()) {
    std::fprintf(stderr, "mdfbake lut: interrupted; nothing written\n");
    return kExitInterrupted;
  }
  const double bakeSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  render::FloatImage image;
  image.width = image.height = int(layout.side());
  image.channels = lut.channels;
  image.pixels = std::move(lut.pixels);
  image.channelNames = content == mdf::LutContent::Mdf ? std::vector<std::string>{"Y"}
                                                       : std::vector<std::string>{"R", "G", "B"};
  image.attributes = {
      {"mdfbake:layout", "v1"},
      {"mdfbake:content", std::string(mdf::lutContentName(content))},
      {"mdfbake:variant", content == mdf::LutContent::Mdf ? o.material.variant : "warp"},
      {"mdfbake:ex", formatNumber(o.material.ex)},
      {"mdfbake:ey", formatNumber(o.material.ey)},
      {"mdfbake:deltaRes", std::to_string(layout.deltaRes)},
      {"mdfbake:hRes", std::to_string(layout.hRes)},
      {"mdfbake:version", MDFBAKE_VERSION},
  };
  render::writeImage(o.common.output, image,
                     {o.half ? render::PixelType::Half : render::PixelType::Float, o.compression});
  if (o.common.json)
    std::cout << fmt::format(
        "{{\"command\":\"lut\",\"output\":\"{}\",\"content\":\"{}\",\"variant\":\"{}\",\"deltaRes\":{},"
        "\"hRes\":{},\"width\":{},\"height\":{},\"bakeSeconds\":{:.6f}}}\n",
        o.common.output.string(), o.content, image.attributes["mdfbake:variant"], layout.deltaRes,
        layout.hRes, image.width, image.height, bakeSeconds);
  else if (!o.common.quiet)
    std::fprintf(stderr, "mdfbake lut: wrote %s (%dx%d, %s, %.3f s to bake)\n",
                 o.common.output.c_str(), image.width, image.height, o.content.c_str(), bakeSeconds);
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
      throw UsageError("--resolutions " + text + ": '" + item +
                       "' is not MxN with 1 <= M <= 512 and 2 <= N <= 1024");
    out.emplace_back(m, n);
  }
  if (out.empty()) throw UsageError("--resolutions: give at least one MxN");
  return out;
}

std::vector<ReportRow> runReportRows(const LutOptions& o, mdf::Variant v, mdf::LutContent content) {
  const auto resolutions = parseResolutions(o.resolutions);
  for (auto [m, n] : resolutions) checkLayout(layoutFor(v, content, m, n), content);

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
  const mdf::Lobe<double> lobe{o.material.ex, o.material.ey};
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
  Progress progress("lut --report", o.common.quiet);
  for (size_t r = 0; r < resolutions.size(); ++r) {
    const mdf::LutLayout layout = layoutFor(v, content, resolutions[r].first, resolutions[r].second);
    const auto t0 = std::chrono::steady_clock::now();
    mdf::LutImage lut = bake(o, v, content, layout, true);
    const auto t1 = std::chrono::steady_clock::now();
    if (lut.pixels.empty() || interrupted()) throw std::runtime_error("interrupted");
    std::vector<float> looked(samples.size());
    for (size_t k = 0; k < samples.size(); ++k) looked[k] = mdf::lookupLut(lut, samples[k].q, samples[k].delta);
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
    rows.push_back({layout.deltaRes, layout.hRes, std::chrono::duration<double>(t1 - t0).count(),
                    std::chrono::duration<double, std::nano>(t2 - t1).count() / double(samples.size()),
                    used ? std::sqrt(sum2 / double(used)) : 0.0, maxRel,
                    used ? double(above) / double(used) : 0.0, used});
    progress.update(double(r + 1) / double(resolutions.size()));
  }
  progress.finish();
  return rows;
}

std::string reportCsv(const std::vector<ReportRow>& rows) {
  std::string s = "delta_res,h_res,bake_s,lookup_ns,rms_rel_error,max_rel_error,share_above_1pct,points\n";
  for (const auto& r : rows)
    s += fmt::format("{},{},{:.6f},{:.2f},{:.6g},{:.6g},{:.6g},{}\n", r.deltaRes, r.hRes, r.bakeSeconds,
                     r.lookupNs, r.rmsRel, r.maxRel, r.shareAbove1, r.points);
  return s;
}

std::string reportJson(const LutOptions& o, const std::vector<ReportRow>& rows) {
  std::string s = fmt::format(
      "{{\"command\":\"lut --report\",\"variant\":\"{}\",\"content\":\"{}\",\"ex\":{},\"ey\":{},"
      "\"seed\":{},\"maxTilt\":{},\"rows\":[",
      o.material.variant, o.content, o.material.ex, o.material.ey, o.common.seed, o.reportMaxTilt);
  for (size_t k = 0; k < rows.size(); ++k) {
    const auto& r = rows[k];
    s += fmt::format(
        "{}{{\"deltaRes\":{},\"hRes\":{},\"bakeSeconds\":{:.6f},\"lookupNs\":{:.2f},\"rmsRelError\":{:.6g},"
        "\"maxRelError\":{:.6g},\"shareAbove1pct\":{:.6g},\"points\":{}}}",
        k ? "," : "", r.deltaRes, r.hRes, r.bakeSeconds, r.lookupNs, r.rmsRel, r.maxRel, r.shareAbove1, r.points);
  }
  return s + "]}\n";
}

int runReport(const LutOptions& o) {
  if (!o.common.output.empty()) {
    const auto ext = o.common.output.extension();
    if (ext != ".csv" && ext != ".json")
      throw UsageError("-o " + o.common.output.string() + ": the report is written as .csv or .json");
    checkOutputPath("-o", o.common.output);
  }
  const mdf::Variant v = o.material.parsedVariant();
  const mdf::LutContent content = o.content == "warp" ? mdf::LutContent::Warp : mdf::LutContent::Mdf;
  const auto rows = runReportRows(o, v, content);
  if (!o.common.output.empty())
    render::writeTextAtomically(o.common.output, o.common.output.extension() == ".json"
                                                     ? reportJson(o, rows)
                                                     : reportCsv(rows));
  if (o.common.json) {
    std::cout << reportJson(o, rows);
    return kExitOk;
  }
  std::cout << fmt::format("LUT error against run time: variant {}, content {}, e_x = {}, e_y = {}\n",
                           o.material.variant, o.content, o.material.ex, o.material.ey);
  std::cout << fmt::format("{} random points (seed {}), q on the disk, |Δ| <= {}; {}\n\n",
                           o.reportPoints, o.common.seed, o.reportMaxTilt,
                           content == mdf::LutContent::Mdf
                               ? "relative error where D >= 1% of the lobe's peak"
                               : "error of T⁻¹(q).x relative to max(|x|, 1e-3)");
  std::cout << fmt::format("{:>6} {:>6} {:>10} {:>11} {:>12} {:>12} {:>9}\n", "M", "N", "bake s",
                           "lookup ns", "RMS rel", "max rel", ">1%");
  for (const auto& r : rows)
    std::cout << fmt::format("{:>6} {:>6} {:>10.4f} {:>11.1f} {:>12.3e} {:>12.3e} {:>8.2f}%\n", r.deltaRes,
                             r.hRes, r.bakeSeconds, r.lookupNs, r.rmsRel, r.maxRel, 100 * r.shareAbove1);
  return kExitOk;
}

}  // namespace

Command registerLut(CLI::App& root) {
  auto o = std::make_shared<LutOptions>();
  CLI::App* cmd = root.add_subcommand(
      "lut",
      "Tabulate an MDF variant (or the warp) into an EXR lookup texture, layout v1 "
      "(docs/lut-format.md); --report measures bake time, lookup time and error per resolution.");
  addCommonOptions(*cmd, o->common, kOutput | kThreads | kQuiet | kJson | kSeed,
                   "the EXR file to write (with --report: a .csv or .json copy of the table)");
  addMaterialOptions(*cmd, o->material, false);
  cmd->add_option("--delta-res", o->deltaRes, "M: tilts per side of the table (aniso: always 1)")
      ->check(CLI::Range(1, kMaxRes))
      ->capture_default_str();
  cmd->add_option("--h-res", o->hRes, "N: half-vector texels per side of each tile")
      ->check(CLI::Range(2, kMaxRes))
      ->capture_default_str();
  cmd->add_option("--content", o->content,
                  "mdf: the variant's MDF (1 channel); warp: T^-1(q) and the Jacobian factor (3 channels)")
      ->check(CLI::IsMember({"mdf", "warp"}))
      ->capture_default_str();
  cmd->add_flag("--half", o->half, "store half floats instead of 32-bit floats");
  cmd->add_option("--compression", o->compression, "lossless EXR compression")
      ->check(CLI::IsMember({"zip", "piz"}))
      ->capture_default_str();
  cmd->add_flag("--report", o->report, "measure bake time, lookup time and error for --resolutions");
  cmd->add_option("--resolutions", o->resolutions, "--report: comma list of MxN table sizes")
      ->capture_default_str();
  cmd->add_option("--report-points", o->reportPoints, "--report: random points per resolution")
      ->check(CLI::Range(1, 100000000))
      ->capture_default_str();
  cmd->add_option("--report-max-tilt", o->reportMaxTilt, "--report: largest |Δ| of the random tilts")
      ->check(finiteRange(0, 0.99))
      ->capture_default_str();
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return o->report ? runReport(*o) : runBake(*o);
          }};
}

}  // namespace cli
