// mdfbake pits: seamless pit and scratch maps (Kang 2010, section 2.4; MATH.md section 7):
// the pit set (libscratch/generate.h; blue noise through librender/periodic_lloyd.h),
// its rasterisation (libscratch/raster.h) and the files (librender/image_io.h).
#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "commands.h"
#include "common.h"
#include "render/image_io.h"
#include "render/image_stream.h"
#include "render/periodic_lloyd.h"
#include "scratch/generate.h"
#include "scratch/raster.h"

namespace cli {

namespace {

constexpr double kPi = 3.141592653589793238462643383279502884;
constexpr uint64_t kMaxCount = 10'000'000;
constexpr int kMaxSide = 32768;

// The paper's maps. The stored text of the paper has the captions but not the images, so
// these follow its words (section 2.4): the scratch maps of figure 4 (a) are built from
// one operation, a concave hemispherical pit moved, resized, made shallower and
// stretched; stretched in random directions it gives random scratches (figure 9 (c)),
// in one direction brushed metal (figure 9 (d)). Figure 4 has three maps: round pits
// (the "round bumps" of figure 10), random scratches and brushed scratches, fine and
// dense, since they texture whole surfaces (figures 4 (b), 10 to 13). Figure 9 shows the
// idea on a few large hemispheres, so its presets are few and coarse. The brushing
// direction is u, the tangent, along which the MDF's e_x runs (MATH.md section 1).
// Each value is used unless the command line gives the option (man/mdfbake.1).
struct Preset {
  const char* name;
  const char* what;
  const char* size;
  uint64_t count;
  const char* radius;
  const char* radiusDist;
  const char* depth;
  const char* stretch;
  const char* orientation;
  const char* angle;
  const char* jitter;
};

constexpr Preset kPresets[] = {
    {"fig4-pits", "figure 4 (a), round pits: hemispherical pits of varied size and depth", "1024",
     120, "0.012:0.05", "log-uniform", "0.4:1", "1", "random", "0", "0"},
    {"fig4-scratches", "figure 4 (a), random scratches: thin pits stretched in random directions",
     "1024", 300, "0.0025:0.005", "uniform", "0.5:1", "15:50", "random", "0", "0"},
    {"fig4-brushed", "figure 4 (a), brushed: thin pits stretched along the tangent", "1024", 500,
     "0.002:0.004", "uniform", "0.5:1", "25:60", "brushed", "0", "2"},
    {"fig9c", "figure 9 (c): hemispheres stretched in random directions", "512", 24, "0.025:0.04",
     "uniform", "1", "3:6", "random", "0", "0"},
    {"fig9d", "figure 9 (d): hemispheres stretched in one direction (brushed)", "512", 24,
     "0.025:0.04", "uniform", "1", "3:6", "brushed", "0", "4"},
};

const Preset* findPreset(const std::string& name) {
  for (const Preset& p : kPresets)
    if (name == p.name) return &p;
  return nullptr;
}

struct PitsOptions {
  CommonOptions common;
  std::string preset;
  std::string size = "1024";
  uint64_t count = 500;
  double coverage = 0;
  std::string radius = "0.02", radiusDist = "uniform", depth = "1", stretch = "1";
  std::string orientation = "random", angle = "0", jitter = "0";
  std::string placement = "random";
  int relaxIterations = 8;
  std::string samples = "4";
  bool centred = false;
  std::string convention = "opengl";
  std::filesystem::path height, ids, mask, moments;
  int bits = 16;
  std::string exrType = "half";

  // Which options the command line gave (the preset fills the others).
  struct Given {
    CLI::Option *size, *count, *coverage, *radius, *radiusDist, *depth, *stretch, *orientation,
        *angle, *jitter;
  } given{};
};

// --- parsing ----------------------------------------------------------------------------

double parseNumber(const std::string& option, const std::string& whole, const std::string& part) {
  char* end = nullptr;
  const double v = std::strtod(part.c_str(), &end);
  if (part.empty() || *end != '\0' || !std::isfinite(v))
    throw UsageError(fmt::format("{} {}: '{}' is not a finite number", option, whole, part));
  return v;
}

// "v" (fixed) or "lo:hi".
scratch::Range parseRange(const std::string& option, const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) return scratch::Range::fixed(parseNumber(option, text, text));
  const double lo = parseNumber(option, text, text.substr(0, colon));
  const double hi = parseNumber(option, text, text.substr(colon + 1));
  if (lo > hi)
    throw UsageError(fmt::format("{} {}: the range is reversed (give lo:hi)", option, text));
  return {lo, hi, false};
}

std::pair<int, int> parseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> w)) w = 0;
  if (in >> x) {
    if (x != 'x' || !(in >> h) || (in >> extra)) w = 0;
  } else {
    h = w;
  }
  if (w < 1 || h < 1 || w > kMaxSide || h > kMaxSide)
    throw UsageError(
        fmt::format("--size {}: give N or WxH, 1 to {} pixels a side", text, kMaxSide));
  return {w, h};
}

int parseSamples(const std::string& text) {
  int a = 0, b = 0;
  char x = 0, extra = 0;
  std::istringstream in(text);
  if (!(in >> a)) a = 0;
  if (in >> x) {
    if (x != 'x' || !(in >> b) || (in >> extra)) a = 0;
  } else {
    b = a;
  }
  if (a < 1 || a > 16 || a != b)
    throw UsageError(
        fmt::format("--samples {}: give N or NxN (N×N sub-samples a texel), N in [1, 16]", text));
  return a;
}

enum class Format { Png, Tiff, Exr };

Format formatOf(const std::string& option, const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".png") return Format::Png;
  if (ext == ".tif" || ext == ".tiff") return Format::Tiff;
  if (ext == ".exr") return Format::Exr;
  throw UsageError(
      fmt::format("{} {}: write .png (8 or 16 bit), .tif (8 or 16 bit) or .exr (half or float)",
                  option, path.string()));
}

// --- the job ----------------------------------------------------------------------------

struct Output {
  std::string map;     // normal, height, ids, mask, moments
  std::string option;  // the option that named it
  std::filesystem::path path;
  Format format;
  render::PixelType type;
};

std::string typeName(render::PixelType t) {
  switch (t) {
    case render::PixelType::UInt8:
      return "uint8";
    case render::PixelType::UInt16:
      return "uint16";
    case render::PixelType::Half:
      return "half";
    case render::PixelType::Float:
      return "float";
  }
  return "float";
}

struct Job {
  int width = 0, height = 0, samples = 4;
  scratch::PitDistribution dist;
  scratch::GenerateOptions gen;
  std::string radiusText, depthText, stretchText, angleText, jitterText;
  bool directx = false;
  std::vector<Output> outputs;
};

std::string rangeText(const scratch::Range& r) {
  const auto text = [](double v) { return formatNumber(v == 0 ? 0.0 : v); };  // no "-0"
  return r.isFixed() ? text(r.lo) : text(r.lo) + ":" + text(r.hi);
}

Job makeJob(PitsOptions o) {
  const Preset* preset = nullptr;
  if (!o.preset.empty()) {
    preset = findPreset(o.preset);
    if (!preset) throw UsageError("--preset " + o.preset + ": unknown preset");
    const auto& g = o.given;
    if (!g.size->count()) o.size = preset->size;
    if (!g.count->count() && !g.coverage->count()) o.count = preset->count;
    if (!g.radius->count()) o.radius = preset->radius;
    if (!g.radiusDist->count()) o.radiusDist = preset->radiusDist;
    if (!g.depth->count()) o.depth = preset->depth;
    if (!g.stretch->count()) o.stretch = preset->stretch;
    if (!g.orientation->count()) o.orientation = preset->orientation;
    if (!g.angle->count()) o.angle = preset->angle;
    if (!g.jitter->count()) o.jitter = preset->jitter;
  }
  Job job;
  std::tie(job.width, job.height) = parseSize(o.size);
  job.samples = parseSamples(o.samples);
  job.directx = o.convention == "directx";

  // The pits, checked here with the options' names (libscratch checks again).
  auto& d = job.dist;
  d.radius = parseRange("--radius", o.radius);
  d.radius.logUniform = o.radiusDist == "log-uniform";
  d.depth = parseRange("--depth", o.depth);
  d.stretch = parseRange("--stretch", o.stretch);
  if (!(d.radius.lo > 0))
    throw UsageError(fmt::format(
        "--radius {}: a radius must be > 0 (tile units: 0.01 is 1% of the tile)", o.radius));
  if (!(d.depth.lo > 0 && d.depth.hi <= 1))
    throw UsageError(
        fmt::format("--depth {}: the depth ratio must be in (0, 1] (1 is a hemisphere)", o.depth));
  if (!(d.stretch.lo >= 1))
    throw UsageError(fmt::format("--stretch {}: must be >= 1 (1 is a round pit)", o.stretch));
  if (!(d.radius.hi * d.stretch.hi < scratch::kMaxFootprint))
    throw UsageError(fmt::format(
        "--radius {} --stretch {}: a pit must fit in half a tile (radius * stretch = {} * {} = {}; "
        "must be < 0.5)",
        o.radius, o.stretch, formatNumber(d.radius.hi), formatNumber(d.stretch.hi),
        formatNumber(d.radius.hi * d.stretch.hi)));

  // Orientation: --angle or --jitter alone mean brushed; with an explicit random, an error.
  const bool angled = o.given.angle->count() || o.given.jitter->count();
  if (angled && o.given.orientation->count() && o.orientation == "random")
    throw UsageError("--angle and --jitter need --orientation brushed (random draws the angle)");
  if (angled && !o.given.orientation->count()) o.orientation = "brushed";
  d.orientation =
      o.orientation == "brushed" ? scratch::Orientation::Brushed : scratch::Orientation::Random;
  const scratch::Range angleDeg = parseRange("--angle", o.angle);
  scratch::Range jitterDeg = parseRange("--jitter", o.jitter);
  if (jitterDeg.isFixed()) {
    if (jitterDeg.lo < 0)
      throw UsageError("--jitter " + o.jitter + ": a single jitter is a half-width, >= 0");
    jitterDeg = {-jitterDeg.lo, jitterDeg.lo, false};
  }
  d.angle = {angleDeg.lo * kPi / 180, angleDeg.hi * kPi / 180, false};
  d.jitter = {jitterDeg.lo * kPi / 180, jitterDeg.hi * kPi / 180, false};
  try {
    scratch::validateDistribution(d);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  job.radiusText = rangeText(d.radius);
  job.depthText = rangeText(d.depth);
  job.stretchText = rangeText(d.stretch);
  // Random orientation draws the angle: no angle or jitter to record.
  const bool brushed = d.orientation == scratch::Orientation::Brushed;
  job.angleText = brushed ? rangeText(angleDeg) : "";
  job.jitterText = brushed ? rangeText(jitterDeg) : "";

  // The count.
  auto& g = job.gen;
  if (o.given.coverage->count()) {
    if (!(o.coverage > 0 && o.coverage <= 1))
      throw UsageError(fmt::format("--coverage {}: a fraction of the tile, in (0, 1]",
                                   formatNumber(o.coverage)));
    g.coverage = o.coverage;
  }
  g.count = o.count;
  g.seed = o.common.seed;
  g.placement =
      o.placement == "blue-noise" ? scratch::Placement::BlueNoise : scratch::Placement::Random;
  g.coverageGrid = std::min(std::max(job.width, job.height), 4096);
  g.maxCount = kMaxCount;
  const int iterations = o.relaxIterations;
  g.relax = [iterations](std::vector<scratch::Vec2>& centres) {
    std::vector<render::TorusPoint> points(centres.size());
    for (size_t i = 0; i < centres.size(); ++i) points[i] = {centres[i].x, centres[i].y};
    render::relaxPeriodicLloyd(points, iterations, [](double) { return !interrupted(); });
    if (interrupted()) throw scratch::Cancelled();
    for (size_t i = 0; i < centres.size(); ++i) centres[i] = {points[i][0], points[i][1]};
  };

  // The files.
  const auto add = [&](const std::string& map, const std::string& option,
                       const std::filesystem::path& path) {
    if (path.empty()) return;
    Output out{map, option, path, formatOf(option, path), render::PixelType::Float};
    if (out.format == Format::Exr)
      out.type = (o.exrType == "float" || map == "ids") ? render::PixelType::Float
                                                        : render::PixelType::Half;
    else
      out.type = o.bits == 8 ? render::PixelType::UInt8 : render::PixelType::UInt16;
    if (map == "moments" && out.format != Format::Exr)
      throw UsageError(fmt::format("{} {}: the slope moments (5 channels) are written as .exr",
                                   option, path.string()));
    checkOutputPath(option, path);
    for (const Output& other : job.outputs)
      if (std::filesystem::absolute(other.path).lexically_normal() ==
          std::filesystem::absolute(path).lexically_normal())
        throw UsageError(
            fmt::format("{} and {} name the same file {}", other.option, option, path.string()));
    job.outputs.push_back(out);
  };
  add("normal", "-o", o.common.output);
  add("height", "--height", o.height);
  add("ids", "--ids", o.ids);
  add("mask", "--mask", o.mask);
  add("moments", "--moments", o.moments);
  if (job.outputs.empty())
    throw UsageError(
        "nothing to write: give -o (the normal map) and/or --height, --ids, --mask, --moments");
  // An id map holds the count exactly or is refused (checked again once the count is known).
  if (!g.coverage)
    for (const Output& out : job.outputs)
      if (out.map == "ids") {
        const uint64_t most = out.format == Format::Exr              ? (1u << 24)
                              : out.type == render::PixelType::UInt8 ? 255u
                                                                     : 65535u;
        if (g.count > most)
          throw UsageError(fmt::format(
              "--ids {}: {} pits do not fit: this format holds ids up to {}{}", out.path.string(),
              g.count, most, out.format == Format::Exr ? "" : " (use .exr: up to 16777216)"));
      }
  return job;
}

std::string recipe(const PitsOptions& o, const Job& job) {
  std::string s = fmt::format("mdfbake pits --size {}x{}", job.width, job.height);
  if (job.gen.coverage)
    s += " --coverage " + formatNumber(*job.gen.coverage);
  else
    s += fmt::format(" --count {}", job.gen.count);
  s += fmt::format(" --radius {} --radius-dist {} --depth {} --stretch {} --orientation {}",
                   job.radiusText, job.dist.radius.logUniform ? "log-uniform" : "uniform",
                   job.depthText, job.stretchText,
                   job.dist.orientation == scratch::Orientation::Brushed ? "brushed" : "random");
  if (job.dist.orientation == scratch::Orientation::Brushed)
    s += fmt::format(" --angle={} --jitter={}", job.angleText, job.jitterText);
  s += fmt::format(" --placement {}", o.placement);
  if (o.placement == "blue-noise") s += fmt::format(" --relax-iterations {}", o.relaxIterations);
  s += fmt::format(" --samples {}{} --convention {} --seed {}", job.samples,
                   o.centred ? " --centred-samples" : "", o.convention, o.common.seed);
  return s;
}

// The header of one output: channels, and what its values mean (mdfbake:encoding).
render::ImageHeader headerFor(const Output& out, const Job& job, double maxDepth,
                              std::map<std::string, std::string> attributes) {
  render::ImageHeader h;
  h.width = job.width;
  h.height = job.height;
  const bool integer = out.format != Format::Exr;
  if (out.map == "normal") {
    h.channels = 3;
    attributes["mdfbake:encoding"] =
        std::string(
            "RGB = (n + 1) / 2, n the mean of the sub-samples' unit normals (length kept), tangent "
            "space, ") +
        (job.directx ? "DirectX (green down: G = (1 - n.y) / 2)" : "OpenGL (green up)");
  } else if (out.map == "height") {
    h.channels = 1;
    h.channelNames = {"Y"};
    const double scale = maxDepth > 0 ? maxDepth : 1;
    attributes["mdfbake:heightScale"] = formatNumber(scale);
    attributes["mdfbake:encoding"] =
        integer ? fmt::format("Y = 1 + H / {} (H in tile units, <= 0; 1 is the uncarved surface)",
                              formatNumber(scale))
                : "Y = H in tile units (<= 0; 0 is the uncarved surface)";
  } else if (out.map == "mask") {
    h.channels = 1;
    h.channelNames = {"Y"};
    attributes["mdfbake:encoding"] = "Y = share of the texel's sub-samples that a pit carves";
  } else if (out.map == "ids") {
    h.channels = 1;
    h.channelNames = {integer ? "Y" : "id"};
    attributes["mdfbake:encoding"] =
        integer ? fmt::format(
                      "pit index + 1 = value * {} (0: no pit); the pit that carves most of the "
                      "texel's sub-samples",
                      out.type == render::PixelType::UInt8 ? 255 : 65535)
                : "pit index + 1 (0: no pit); the pit that carves most of the texel's sub-samples";
  } else {  // moments
    h.channels = 5;
    h.channelNames = {"slope.x", "slope.y", "slope.xx", "slope.yy", "slope.xy"};
    attributes["mdfbake:encoding"] = fmt::format(
        "E[sx], E[sy], E[sx^2], E[sy^2], E[sx sy] of the slope s = (n.x / n.z, n.y / n.z) = -grad "
        "H over "
        "the texel's sub-samples, |s| limited to {} ({} convention)",
        formatNumber(scratch::kDefaultMaxSlope), job.directx ? "DirectX: y down" : "OpenGL: y up");
  }
  attributes["mdfbake:map"] = out.map;
  h.attributes = std::move(attributes);
  return h;
}

// One band of rows of one output, in the file's encoding.
std::vector<float> bandPixels(const Output& out, const scratch::RasterMaps& maps, const Job& job,
                              double maxDepth) {
  const size_t texels = size_t(maps.width) * size_t(maps.rows);
  const bool integer = out.format != Format::Exr;
  std::vector<float> p;
  if (out.map == "normal") {
    p.resize(texels * 3);
    const float flipY = job.directx ? -1.0f : 1.0f;
    for (size_t t = 0; t < texels; ++t) {
      p[3 * t] = 0.5f * (maps.normal[3 * t] + 1);
      p[3 * t + 1] = 0.5f * (flipY * maps.normal[3 * t + 1] + 1);
      p[3 * t + 2] = 0.5f * (maps.normal[3 * t + 2] + 1);
    }
  } else if (out.map == "height") {
    p.resize(texels);
    const double scale = maxDepth > 0 ? maxDepth : 1;
    for (size_t t = 0; t < texels; ++t)
      p[t] = integer ? float(1 + maps.height[t] / scale) : maps.height[t];
  } else if (out.map == "mask") {
    p = maps.coverage;
  } else if (out.map == "ids") {
    p.resize(texels);
    const double scale = !integer ? 1.0 : out.type == render::PixelType::UInt8 ? 255.0 : 65535.0;
    for (size_t t = 0; t < texels; ++t) p[t] = float(double(maps.ids[t]) / scale);
  } else {  // moments
    p = maps.moments;
    if (job.directx)
      for (size_t t = 0; t < texels; ++t) {
        p[5 * t + 1] = -p[5 * t + 1];
        p[5 * t + 4] = -p[5 * t + 4];
      }
  }
  return p;
}

int interruptedNothingWritten() {
  std::fprintf(stderr, "mdfbake pits: interrupted; nothing written\n");
  return kExitInterrupted;
}

int runPits(const PitsOptions& o) {
  const Job job = makeJob(o);
  const auto t0 = std::chrono::steady_clock::now();

  scratch::GenerateOptions gen = job.gen;
  Progress placing("pits: placing", o.common.quiet);
  gen.progress = [&](double f) { return placing.update(f); };
  scratch::GenerateReport report;
  std::vector<scratch::Pit> pits;
  try {
    pits = scratch::generatePits(job.dist, gen, &report);
  } catch (const scratch::Cancelled&) {
    placing.finish();
    return interruptedNothingWritten();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  placing.finish();
  for (const Output& out : job.outputs)
    if (out.map == "ids") {
      const uint64_t most = out.format == Format::Exr              ? (1u << 24)
                            : out.type == render::PixelType::UInt8 ? 255u
                                                                   : 65535u;
      if (pits.size() > most)
        throw UsageError(
            fmt::format("--ids {}: the {} pits do not fit: this format holds ids up to {}",
                        out.path.string(), pits.size(), most));
    }
  const scratch::PitField field(std::move(pits));
  const auto t1 = std::chrono::steady_clock::now();

  scratch::RasterOptions ro;
  ro.width = job.width;
  ro.height = job.height;
  ro.samples = job.samples;
  ro.centred = o.centred;
  ro.seed = o.common.seed;
  ro.wantHeight = ro.wantIds = ro.wantCoverage = ro.wantMoments = false;
  for (const Output& out : job.outputs) {
    ro.wantHeight |= out.map == "height";
    ro.wantIds |= out.map == "ids";
    ro.wantCoverage |= out.map == "mask";
    ro.wantMoments |= out.map == "moments";
  }
  Progress drawing(fmt::format("pits {}x{}", job.width, job.height), o.common.quiet);
  ro.progress = [&](double f) { return drawing.update(f); };

  // Every generation parameter, in every file (TIFF keeps only ImageDescription: the
  // recipe there rebuilds the file).
  const std::map<std::string, std::string> attributes = {
      {"ImageDescription", recipe(o, job)},
      {"mdfbake:command", "pits"},
      {"mdfbake:version", MDFBAKE_VERSION},
      {"mdfbake:preset", o.preset},
      {"mdfbake:size", fmt::format("{}x{}", job.width, job.height)},
      {"mdfbake:count", std::to_string(field.size())},
      {"mdfbake:coverage", formatNumber(report.coverage)},
      {"mdfbake:coverageTarget", job.gen.coverage ? formatNumber(*job.gen.coverage) : ""},
      {"mdfbake:radius", job.radiusText},
      {"mdfbake:radiusDist", job.dist.radius.logUniform ? "log-uniform" : "uniform"},
      {"mdfbake:depth", job.depthText},
      {"mdfbake:stretch", job.stretchText},
      {"mdfbake:orientation",
       job.dist.orientation == scratch::Orientation::Brushed ? "brushed" : "random"},
      {"mdfbake:angle", job.angleText},
      {"mdfbake:jitter", job.jitterText},
      {"mdfbake:placement", o.placement},
      {"mdfbake:relaxIterations", std::to_string(o.relaxIterations)},
      {"mdfbake:samples", fmt::format("{}x{}", job.samples, job.samples)},
      {"mdfbake:samplePattern", o.centred ? "centred" : "jittered"},
      {"mdfbake:convention", o.convention},
      {"mdfbake:seed", std::to_string(o.common.seed)},
      {"mdfbake:units",
       "tile units (the tile is the unit square of u, v); angles in degrees from +u"},
  };

  // Bands of rows: each computed while the writers' threads encode the previous one. A
  // band of at least 128 rows keeps several EXR chunks (16 rows) per write, which
  // OpenEXR compresses in parallel.
  scratch::BandRasterizer raster(field, ro);
  std::vector<std::unique_ptr<render::ImageRowWriter>> writers;
  for (const Output& out : job.outputs)
    writers.push_back(std::make_unique<render::ImageRowWriter>(
        out.path, headerFor(out, job, field.maxDepth(), attributes),
        render::WriteOptions{out.type, "zip"}));
  const int band =
      raster.bandRows() * std::max(1, (128 + raster.bandRows() - 1) / raster.bandRows());
  double rasterSeconds = 0;
  for (int y = 0; y < job.height; y += band) {
    const int y1 = std::min(job.height, y + band);
    const auto b0 = std::chrono::steady_clock::now();
    const scratch::RasterMaps maps = raster.rows(y, y1);
    rasterSeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - b0).count();
    if (maps.cancelled || interrupted()) {
      drawing.finish();
      writers.clear();  // removes the temporaries
      return interruptedNothingWritten();
    }
    for (size_t k = 0; k < job.outputs.size(); ++k)
      writers[k]->write(y, y1 - y, bandPixels(job.outputs[k], maps, job, field.maxDepth()));
  }
  for (auto& w : writers) w->finish();
  drawing.finish();
  const auto t3 = std::chrono::steady_clock::now();
  const auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };

  if (o.common.json) {
    std::string files;
    for (const Output& out : job.outputs)
      files +=
          fmt::format("{}{{\"map\":\"{}\",\"path\":{},\"type\":\"{}\"}}", files.empty() ? "" : ",",
                      out.map, jsonString(out.path.string()), typeName(out.type));
    std::cout << fmt::format(
        "{{\"command\":\"pits\",\"width\":{},\"height\":{},\"pits\":{},\"coverage\":{},"
        "\"samples\":{},\"seed\":{},\"convention\":\"{}\",\"outputs\":[{}],"
        "\"placeSeconds\":{:.6f},\"rasterSeconds\":{:.6f},\"totalSeconds\":{:.6f}}}\n",
        job.width, job.height, field.size(), formatNumber(report.coverage), job.samples,
        o.common.seed, o.convention, files, seconds(t0, t1), rasterSeconds, seconds(t0, t3));
  } else if (!o.common.quiet) {
    for (const Output& out : job.outputs)
      std::fprintf(stderr, "mdfbake pits: wrote %s (%s, %dx%d, %s)\n", out.path.c_str(),
                   out.map.c_str(), job.width, job.height, typeName(out.type).c_str());
    std::fprintf(
        stderr,
        "mdfbake pits: %zu pits, %.1f%% of the tile carved; %.3f s to place, %.3f s to draw (the "
        "encoding overlaps it), %.3f s in all\n",
        field.size(), 100 * report.coverage, seconds(t0, t1), rasterSeconds, seconds(t0, t3));
  }
  return kExitOk;
}

}  // namespace

Command registerPits(CLI::App& root) {
  auto o = std::make_shared<PitsOptions>();
  CLI::App* cmd = root.add_subcommand(
      "pits",
      "Carve pits and scratches into a seamless tile (Kang 2010, section 2.4) and write its normal "
      "map, "
      "and optionally its height, pit ids, coverage mask and LEAN slope moments.");
  addCommonOptions(*cmd, o->common, kOutput | kThreads | kQuiet | kJson | kSeed,
                   "the normal map to write (.png, .tif or .exr)");
  std::string presets;
  for (const Preset& p : kPresets) presets += fmt::format("\n  {}: {}", p.name, p.what);
  std::vector<std::string> presetNames;
  for (const Preset& p : kPresets) presetNames.emplace_back(p.name);
  cmd->add_option("--preset", o->preset,
                  "a map of the paper; explicit options override it:" + presets)
      ->check(CLI::IsMember(presetNames));
  auto& g = o->given;
  g.size = cmd->add_option("--size", o->size, "pixels: N (square) or WxH")->capture_default_str();
  g.count = cmd->add_option("--count", o->count, "number of pits")
                ->check(CLI::Range(uint64_t(0), kMaxCount))
                ->capture_default_str();
  g.coverage =
      cmd->add_option(
             "--coverage", o->coverage,
             "instead of --count: add pits until this fraction of the tile is carved, in (0, 1]")
          ->check(finiteRange(0, 1))
          ->excludes(g.count);
  g.radius =
      cmd->add_option("--radius", o->radius,
                      "pit radius across, tile units (0.01 = 1% of the tile): R or a range A:B")
          ->capture_default_str();
  g.radiusDist = cmd->add_option("--radius-dist", o->radiusDist, "how a --radius range is drawn")
                     ->check(CLI::IsMember({"uniform", "log-uniform"}))
                     ->capture_default_str();
  g.depth = cmd->add_option("--depth", o->depth, "depth ratio in (0, 1], 1 = hemisphere: D or A:B")
                ->capture_default_str();
  g.stretch = cmd->add_option("--stretch", o->stretch,
                              "length / width of the footprint, >= 1 (large: a scratch): S or A:B")
                  ->capture_default_str();
  g.orientation = cmd->add_option("--orientation", o->orientation,
                                  "random (angle uniform) or brushed (--angle plus --jitter)")
                      ->check(CLI::IsMember({"random", "brushed"}))
                      ->capture_default_str();
  g.angle = cmd->add_option(
                   "--angle", o->angle,
                   "brushed: direction of the long axis, degrees from +u (the tangent): A or A:B "
                   "(write --angle=-10:10 for a negative start)")
                ->capture_default_str();
  g.jitter = cmd->add_option("--jitter", o->jitter,
                             "brushed: added to the angle, degrees: J (uniform in [-J, J]) or A:B")
                 ->capture_default_str();
  cmd->add_option(
         "--placement", o->placement,
         "random (uniform centres) or blue-noise (Lloyd-relaxed on the torus: evenly spread)")
      ->check(CLI::IsMember({"random", "blue-noise"}))
      ->capture_default_str();
  cmd->add_option("--relax-iterations", o->relaxIterations, "blue-noise: Lloyd iterations")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--samples", o->samples,
                  "N (or NxN): N×N stratified sub-samples a texel, N in [1, 16]")
      ->capture_default_str();
  cmd->add_flag("--centred-samples", o->centred,
                "sub-samples at the centres of their strata (no jitter)");
  cmd->add_option("--convention", o->convention,
                  "normal-map green: opengl (up, +v) or directx (down)")
      ->check(CLI::IsMember({"opengl", "directx"}))
      ->capture_default_str();
  cmd->add_option("--height", o->height, "also write the height map (.png, .tif or .exr)");
  cmd->add_option("--ids", o->ids, "also write the pit-id map (0: no pit)");
  cmd->add_option("--mask", o->mask, "also write the coverage mask (share of each texel carved)");
  cmd->add_option("--moments", o->moments, "also write the LEAN slope moments (.exr, 5 channels)");
  cmd->add_option("--bits", o->bits, ".png and .tif: bits a channel")
      ->check(CLI::IsMember({8, 16}))
      ->capture_default_str();
  cmd->add_option("--exr-type", o->exrType,
                  ".exr: half or float (lossless zip either way; ids always float)")
      ->check(CLI::IsMember({"half", "float"}))
      ->capture_default_str();
  return {cmd, [o] {
            ThreadLimit limit(o->common.threads);
            return runPits(*o);
          }};
}

}  // namespace cli
