#include "scene/pits_params.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <sstream>
#include <tuple>

namespace scene {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int64_t kMaxCount = 10'000'000;
constexpr int kMaxMapSide = 32768;

// The paper's maps. The stored text of the paper has the captions but not the images, so
// these follow its words (section 2.4): the scratch maps of figure 4 (a) are built from
// one operation, a concave hemispherical pit moved, resized, made shallower and
// stretched; stretched in random directions it gives random scratches (figure 9 (c)),
// in one direction brushed metal (figure 9 (d)). Figure 4 has three maps: round pits
// (the "round bumps" of figure 10), random scratches and brushed scratches, fine and
// dense, since they texture whole surfaces (figures 4 (b), 10 to 13). Figure 9 shows the
// idea on a few large hemispheres, so its presets are few and coarse. The brushing
// direction is u, the tangent, along which the MDF's e_x runs (MATH.md section 1).
// Each value is used unless the scene or the command line gives the key.
struct Preset {
  const char* name;
  const char* what;
  PixelSize size;
  int64_t count;
  ParamRange radius;
  const char* radiusDist;
  ParamRange depth;
  ParamRange stretch;
  const char* orientation;
  ParamRange angle;
  ParamRange jitter;
};

constexpr ParamRange one(double v) {
  return {v, v, true};
}
constexpr ParamRange span(double lo, double hi) {
  return {lo, hi, false};
}

constexpr Preset kPresets[] = {
    {"fig4-pits",
     "figure 4 (a), round pits: hemispherical pits of varied size and depth",
     {1024, 1024},
     120,
     span(0.012, 0.05),
     "log-uniform",
     span(0.4, 1),
     one(1),
     "random",
     one(0),
     one(0)},
    {"fig4-scratches",
     "figure 4 (a), random scratches: thin pits stretched in random directions",
     {1024, 1024},
     300,
     span(0.0025, 0.005),
     "uniform",
     span(0.5, 1),
     span(15, 50),
     "random",
     one(0),
     one(0)},
    {"fig4-brushed",
     "figure 4 (a), brushed: thin pits stretched along the tangent",
     {1024, 1024},
     500,
     span(0.002, 0.004),
     "uniform",
     span(0.5, 1),
     span(25, 60),
     "brushed",
     one(0),
     one(2)},
    {"fig9c",
     "figure 9 (c): hemispheres stretched in random directions",
     {512, 512},
     24,
     span(0.025, 0.04),
     "uniform",
     one(1),
     span(3, 6),
     "random",
     one(0),
     one(0)},
    {"fig9d",
     "figure 9 (d): hemispheres stretched in one direction (brushed)",
     {512, 512},
     24,
     span(0.025, 0.04),
     "uniform",
     one(1),
     span(3, 6),
     "brushed",
     one(0),
     one(4)},
};

std::string num(double v) {
  return detail::toText(v == 0 ? 0.0 : v);
}  // no "-0"

// A number computed from the values given (a product), to 12 significant digits: what
// was written as 0.3 and 3 gives 0.9, not its binary neighbour 0.8999999999999999.
std::string computed(double v) {
  return fmt::format("{:.12g}", v == 0 ? 0.0 : v);
}

std::string rangeText(const scratch::Range& r, bool single) {
  return single ? num(r.lo) : num(r.lo) + ":" + num(r.hi);
}

// What each range allows, checked on its own by the table (throws ParamError).
void checkRadius(const ParamRange& r) {
  if (!(r.lo > 0)) throw ParamError("a radius must be > 0 (tile units: 0.01 is 1% of the tile)");
}
void checkDepth(const ParamRange& r) {
  if (!(r.lo > 0 && r.hi <= 1))
    throw ParamError("the depth ratio must be in (0, 1] (1 is a hemisphere)");
}
void checkStretch(const ParamRange& r) {
  if (!(r.lo >= 1)) throw ParamError("must be >= 1 (1 is a round pit)");
}
// Degrees, within ten turns either way: any direction, and finite once in radians.
constexpr double kMaxDegrees = 3600;
void checkAngle(const ParamRange& r) {
  if (!(r.lo >= -kMaxDegrees && r.hi <= kMaxDegrees))
    throw ParamError(
        fmt::format("an angle must be in [{}, {}] degrees", -kMaxDegrees, kMaxDegrees));
}
void checkJitter(const ParamRange& r) {
  if (r.single && r.lo < 0) throw ParamError("a single jitter is a half-width, >= 0");
  checkAngle(r);
}

// "N" or "AxB": returns {A, B}, 0 when malformed.
std::pair<int, int> parsePair(std::string_view text) {
  int a = 0, b = 0;
  char x = 0, extra = 0;
  std::istringstream in{std::string(text)};
  if (!(in >> a)) return {0, 0};
  if (in >> x) {
    if (x != 'x' || !(in >> b) || (in >> extra)) return {0, 0};
  } else {
    b = a;
  }
  return {a, b};
}

PixelSize parseSize(std::string_view text) {
  const auto [w, h] = parsePair(text);
  if (w < 1 || h < 1 || w > kMaxMapSide || h > kMaxMapSide)
    throw ParamError(fmt::format("give N or WxH, 1 to {} pixels a side", kMaxMapSide));
  return {w, h};
}
std::string sizeText(const PixelSize& s) {
  return s.width == s.height ? std::to_string(s.width) : fmt::format("{}x{}", s.width, s.height);
}

int parseSamples(std::string_view text) {
  const auto [a, b] = parsePair(text);
  if (a < 1 || a > 16 || a != b)
    throw ParamError("give N or NxN (N×N sub-samples a texel), N in [1, 16]");
  return a;
}
std::string samplesText(const int& n) {
  return std::to_string(n);
}

}  // namespace

std::vector<std::string> pitsPresetNames() {
  std::vector<std::string> out;
  for (const Preset& p : kPresets) out.emplace_back(p.name);
  return out;
}

const ParamTable<PitsParams>& pitsTable() {
  static const ParamTable<PitsParams> table = [] {
    ParamTable<PitsParams> t("normal_map.pits");
    std::vector<std::string> presets = {"none"};
    std::string presetHelp;
    for (const Preset& p : kPresets) {
      presets.emplace_back(p.name);
      presetHelp += fmt::format("\n  {}: {}", p.name, p.what);
    }
    using P = PitsParams;
    t.choice("preset", &P::preset, presets,
             "a map of the paper; the keys given override it:" + presetHelp)
        .parsed<PixelSize>("size", &P::size, "N (square) or WxH, 1 to 32768 a side", parseSize,
                           sizeText, "pixels")
        .unit("pixels")
        .integer("count", &P::count, 0, kMaxCount, "number of pits")
        .real("coverage", &P::coverage, 0, 1,
              "instead of count: add pits until this fraction of the tile is carved, in (0, 1]")
        .range("radius", &P::radius, "R or a range A:B, > 0", checkRadius,
               "pit radius across (0.01 = 1% of the tile)")
        .unit("tile units")
        .choice("radius_dist", &P::radiusDist, {"uniform", "log-uniform"},
                "how a radius range is drawn")
        .range("depth", &P::depth, "D or a range A:B in (0, 1]", checkDepth,
               "depth ratio, 1 = hemisphere")
        .range("stretch", &P::stretch, "S or a range A:B, >= 1", checkStretch,
               "length / width of the footprint (large: a scratch)")
        .choice("orientation", &P::orientation, {"random", "brushed"},
                "random (angle uniform) or brushed (angle plus jitter)")
        .range("angle", &P::angle, "A or a range A:B (degrees)", checkAngle,
               "brushed: direction of the long axis, degrees from +u (the tangent); write "
               "--angle=-10:10 for a negative start")
        .unit("degrees")
        .range("jitter", &P::jitter, "J >= 0 or a range A:B (degrees)", checkJitter,
               "brushed: added to the angle, degrees: J (uniform in [-J, J]) or A:B")
        .unit("degrees")
        .choice("placement", &P::placement, {"random", "blue-noise"},
                "random (uniform centres) or blue-noise (Lloyd-relaxed on the torus: evenly "
                "spread)")
        .integer("relax_iterations", &P::relaxIterations, 1, 1000, "blue-noise: Lloyd iterations")
        .parsed<int>("samples", &P::samples, "N or NxN, N in [1, 16]", parseSamples, samplesText,
                     "N×N stratified sub-samples a texel")
        .flag("centred_samples", &P::centredSamples,
              "sub-samples at the centres of their strata (no jitter)")
        .choice("convention", &P::convention, {"opengl", "directx"},
                "normal-map green: opengl (up, +v) or directx (down)")
        .choice("normal_length", &P::normalLength, {"unit", "mean"},
                "unit: each texel's mean normal renormalised (what engines expect, BC5 "
                "included); mean: the mean of the sub-samples' unit normals, length kept "
                "(MATH.md section 10)")
        .integer("bits", &P::bits, 8, 16, ".png and .tif: bits a channel, 8 or 16")
        .choice("exr_type", &P::exrType, {"half", "float"},
                ".exr: half or float (lossless zip either way; ids always float)")
        .integer("seed", &P::seed, 0, INT64_MAX,
                 "seed of the pits and of the sub-sample jitter (same seed, same maps)");
    return t;
  }();
  return table;
}

PitsParams applyPreset(const PitsParams& params, const std::set<std::string>& given) {
  PitsParams p = params;
  if (p.preset == "none") return p;
  const Preset* preset = nullptr;
  for (const Preset& candidate : kPresets)
    if (p.preset == candidate.name) preset = &candidate;
  if (!preset) throw ParamConflict("preset", "unknown preset");
  const auto has = [&](const char* key) { return given.count(key) > 0; };
  if (!has("size")) p.size = preset->size;
  if (!has("count") && !has("coverage")) p.count = preset->count;
  if (!has("radius")) p.radius = preset->radius;
  if (!has("radius_dist")) p.radiusDist = preset->radiusDist;
  if (!has("depth")) p.depth = preset->depth;
  if (!has("stretch")) p.stretch = preset->stretch;
  if (!has("orientation")) p.orientation = preset->orientation;
  if (!has("angle")) p.angle = preset->angle;
  if (!has("jitter")) p.jitter = preset->jitter;
  return p;
}

ResolvedPits resolvePits(const PitsParams& params, const std::set<std::string>& given) {
  ResolvedPits out;
  PitsParams& p = out.params;
  const auto has = [&](const char* key) { return given.count(key) > 0; };
  p = applyPreset(params, given);
  out.width = p.size.width;
  out.height = p.size.height;
  out.samples = p.samples;
  out.directx = p.convention == "directx";
  if (p.bits != 8 && p.bits != 16) throw ParamConflict("bits", "must be 8 or 16");

  // The pits: each range as the table checked it (libscratch checks its preconditions
  // again); here the rules between keys.
  const auto asRange = [](const ParamRange& r) { return scratch::Range{r.lo, r.hi, false}; };
  auto& d = out.distribution;
  d.radius = asRange(p.radius);
  d.radius.logUniform = p.radiusDist == "log-uniform";
  d.depth = asRange(p.depth);
  d.stretch = asRange(p.stretch);
  if (!(d.radius.hi * d.stretch.hi < scratch::kMaxFootprint))
    throw ParamConflict(
        "radius",
        fmt::format(
            "a pit must fit in half a tile (radius * stretch = {} * {} = {}; must be < 0.5)",
            num(d.radius.hi), num(d.stretch.hi), computed(d.radius.hi * d.stretch.hi)));

  // Orientation: angle or jitter alone mean brushed; with an explicit random, an error.
  const bool angled = has("angle") || has("jitter");
  if (angled && has("orientation") && p.orientation == "random")
    throw ParamConflict(has("angle") ? "angle" : "jitter",
                        "angle and jitter need orientation brushed (--orientation brushed; "
                        "random draws the angle)");
  if (angled && !has("orientation")) p.orientation = "brushed";
  const bool brushed = p.orientation == "brushed";
  d.orientation = brushed ? scratch::Orientation::Brushed : scratch::Orientation::Random;
  const scratch::Range angleDeg = asRange(p.angle);
  const scratch::Range jitterDeg =
      p.jitter.single ? scratch::Range{-p.jitter.lo, p.jitter.lo, false} : asRange(p.jitter);
  d.angle = {angleDeg.lo * kPi / 180, angleDeg.hi * kPi / 180, false};
  d.jitter = {jitterDeg.lo * kPi / 180, jitterDeg.hi * kPi / 180, false};
  try {
    scratch::validateDistribution(d);
  } catch (const std::invalid_argument& e) {
    throw ParamConflict("", e.what());
  }
  out.radiusText = rangeText(d.radius, d.radius.isFixed());
  out.depthText = rangeText(d.depth, d.depth.isFixed());
  out.stretchText = rangeText(d.stretch, d.stretch.isFixed());
  // Random orientation draws the angle: no angle or jitter to record.
  out.angleText = brushed ? rangeText(angleDeg, angleDeg.isFixed()) : "";
  out.jitterText = brushed ? rangeText(jitterDeg, jitterDeg.isFixed()) : "";

  // The count.
  auto& g = out.generate;
  if (has("coverage")) {
    if (has("count")) throw ParamConflict("coverage", "give count or coverage, not both");
    if (!(p.coverage > 0 && p.coverage <= 1))
      throw ParamConflict("coverage", "a fraction of the tile, in (0, 1]");
    g.coverage = p.coverage;
  }
  g.count = uint64_t(p.count);
  g.seed = p.seed;
  g.placement =
      p.placement == "blue-noise" ? scratch::Placement::BlueNoise : scratch::Placement::Random;
  g.coverageGrid = std::min(std::max(out.width, out.height), 4096);
  g.maxCount = uint64_t(kMaxCount);

  auto& r = out.raster;
  r.width = out.width;
  r.height = out.height;
  r.samples = out.samples;
  r.centred = p.centredSamples;
  r.seed = p.seed;
  r.normalLength =
      p.normalLength == "mean" ? scratch::NormalLength::Mean : scratch::NormalLength::Unit;
  r.wantHeight = r.wantIds = r.wantCoverage = r.wantMoments = false;
  return out;
}

}  // namespace scene
