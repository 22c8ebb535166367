// The parameter tables of [preview], [reference] and [report], and the scene-override
// flags of preview and reference (bake/overrides.h).
#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "bake/export.h"
#include "bake/overrides.h"
#include "bake/preview.h"
#include "bake/reference.h"
#include "bake/report.h"
#include "bake/shader.h"
#include "gl/gl_context.h"
#include "gl/preview_renderer.h"
#include "mdf/metals.h"
#include "mdf/variants.h"

namespace bake {

using scene::ParamError;
using scene::ParamInfo;
using scene::ParamKind;
using scene::Scalar;

namespace {

// "a,b,c" as its items; an empty list is none, an empty item ("a,,b", "a,") an error.
std::vector<std::string> splitList(std::string_view list) {
  std::vector<std::string> out;
  if (list.empty()) return out;
  for (size_t start = 0;;) {
    const size_t comma = list.find(',', start);
    const std::string_view item = list.substr(start, comma - start);
    if (item.empty()) throw ParamError(fmt::format("'{}': an empty item in the comma list", list));
    out.emplace_back(item);
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

std::string knownTechniques() {
  std::string known;
  for (render::Technique k : render::kAllTechniques) {
    if (!known.empty()) known += ',';
    known += render::techniqueName(k);  // appended: "literal" + string warns (-Wrestrict)
  }
  return known;
}

// "" (the scene's list, or all), "all", or a comma list of known techniques.
std::string parseTechniqueList(std::string_view text) {
  const std::vector<std::string> names = splitList(text);
  if (names.size() == 1 && names[0] == "all") return "all";
  std::string canonical;
  for (const std::string& n : names) {
    if (!render::parseTechnique(n))
      throw ParamError(
          fmt::format("unknown technique '{}' (known: {}, or all)", n, knownTechniques()));
    canonical += (canonical.empty() ? "" : ",") + n;
  }
  return canonical;
}

// A comma list of none and moments.
std::string parseFilterList(std::string_view text) {
  std::string canonical;
  for (const std::string& n : splitList(text)) {
    if (!mdf::parseFilter(n))
      throw ParamError(fmt::format("unknown filter '{}' (known: none, moments)", n));
    canonical += (canonical.empty() ? "" : ",") + n;
  }
  return canonical;
}

// MxN with 1 <= M <= 512 and 2 <= N <= 1024 (lut.delta_res x lut.h_res).
std::pair<int, int> parseLutLayout(std::string_view text) {
  int m = 0, n = 0;
  char x = 0;
  std::istringstream in{std::string(text)};
  if (!(in >> m >> x >> n) || x != 'x' || !in.eof() || m < 1 || m > 512 || n < 2 || n > 1024)
    throw ParamError("give MxN with 1 <= M <= 512 and 2 <= N <= 1024");
  return {m, n};
}

std::string parseLutLayouts(std::string_view text) {
  std::string canonical;
  for (const std::string& r : splitList(text)) {
    const auto [m, n] = parseLutLayout(r);
    canonical += fmt::format("{}{}x{}", canonical.empty() ? "" : ",", m, n);
  }
  return canonical;
}

// Frame budgets: a comma list of numbers in (0, 1000], multiples of nmap's frame.
std::vector<double> parseBudgetList(std::string_view text) {
  std::vector<double> out;
  for (const std::string& item : splitList(text)) {
    size_t used = 0;
    double b = 0;
    try {
      b = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !(b > 0 && b <= 1000))
      throw ParamError("give a comma list of numbers in (0, 1000]");
    out.push_back(b);
  }
  return out;
}

std::string parseBudgets(std::string_view text) {
  std::string canonical;
  for (double b : parseBudgetList(text)) {
    if (!canonical.empty()) canonical += ',';
    canonical += scene::detail::toText(b);  // appended: "literal" + string warns (-Wrestrict)
  }
  return canonical;
}

const char* kTechniquesAllowed =
    "a comma list of gouraud,aniso,nmap,frame,mdf,mdf-jacobian,mobius,gltf-aniso,lut-mdf,"
    "lut-warp, or all";

}  // namespace

std::vector<mdf::LutLayout> reportLutLayouts(const ReportParams& p) {
  std::vector<mdf::LutLayout> out;
  for (const std::string& r : splitList(p.lutResolutions)) {
    const auto [m, n] = parseLutLayout(r);
    out.push_back({m, n});
  }
  return out;
}

std::vector<double> reportBudgets(const ReportParams& p) {
  return parseBudgetList(p.budgets);
}

std::vector<std::string> techniqueList(const std::string& list) {
  return splitList(list);
}

const scene::ParamTable<PreviewParams>& previewTable() {
  static const auto table = [] {
    scene::ParamTable<PreviewParams> t("preview");
    t.choice("gl", &PreviewParams::gl, {"auto", "osmesa", "egl"},
             "the GL backend (auto: EGL first, then OSMesa)");
    t.integer("size", &PreviewParams::size, 0, 8192,
              "image side in pixels (0: the scene's render.size)");
    t.text("techniques", &PreviewParams::techniques, kTechniquesAllowed, parseTechniqueList,
           "the techniques drawn (empty: the scene's render.techniques, else all)");
    t.text("filter", &PreviewParams::filter,
           "none, moments, or a comma list of them parallel to the techniques", parseFilterList,
           "the techniques' filter: moments widens each lobe by the slope covariance under "
           "the pixel (MATH.md section 16); empty: the scene's render.filter, else none");
    t.integer("frames", &PreviewParams::frames, 0, 100000,
              "frames timed per technique for the cost table (0: no timing)");
    t.integer("warmup", &PreviewParams::warmup, 0, 10000,
              "untimed frames per technique before timing");
    return t;
  }();
  return table;
}

const scene::ParamTable<ReferenceParams>& referenceTable() {
  static const auto table = [] {
    scene::ParamTable<ReferenceParams> t("reference");
    t.integer("size", &ReferenceParams::size, 0, 16384,
              "image width and height in pixels (0: the scene's render.size)");
    t.integer("spp", &ReferenceParams::spp, 1, 1 << 20,
              "samples per pixel, stratified over the pixel");
    t.integer("cells", &ReferenceParams::cells, 0, 32768,
              "grid cells across a tile (0: ceil(8 / smallest radius), 8 vertices across a "
              "radius)");
    t.integer("seed", &ReferenceParams::seed, 0, int64_t(1) << 53, "seed of the samples");
    t.flag("no_shadows", &ReferenceParams::noShadows,
           "trace no shadow or visibility rays (a diagnostic)");
    return t;
  }();
  return table;
}

const scene::ParamTable<ReportParams>& reportTable() {
  static const auto table = [] {
    scene::ParamTable<ReportParams> t("report");
    t.integer("size", &ReportParams::size, 8, 4096, "image side in pixels");
    t.integer("spp", &ReportParams::spp, 1, 1 << 20, "the reference's samples per pixel");
    t.integer("cells", &ReportParams::cells, 0, 32768,
              "the reference's grid cells across a tile (0: ceil(8 / smallest radius))");
    t.integer("seed", &ReportParams::seed, 0, int64_t(1) << 53, "seed of the reference's samples");
    t.text("techniques", &ReportParams::techniques, kTechniquesAllowed, parseTechniqueList,
           "the techniques compared (empty: all; gouraud and nmap are always timed)");
    t.text("lut_resolutions", &ReportParams::lutResolutions,
           "MxN,... with 1 <= M <= 512 and 2 <= N <= 1024", parseLutLayouts,
           "LUT resolutions (delta_res x h_res) of lut-mdf and lut-warp (empty: the scene's)");
    t.integer("supersample", &ReportParams::supersample, 1, 8,
              "N: the supersampled rows take NxN samples a pixel (1: none)");
    t.integer("frames", &ReportParams::frames, 1, 100000, "frames timed per row");
    t.choice("gl", &ReportParams::gl, {"auto", "osmesa", "egl"}, "the GL backend");
    t.choice("timer", &ReportParams::timer, {"auto", "cpu", "gl"},
             "how frames are timed: gl (GL_TIME_ELAPSED queries), cpu (the CPU clock around "
             "glFinish), auto (gl unless GL_RENDERER is a software rasteriser such as llvmpipe)");
    t.text("budgets", &ReportParams::budgets, "a comma list of numbers in (0, 1000]", parseBudgets,
           "frame budgets of the verdict, multiples of nmap's frame at 1 spp: the most accurate "
           "row within each");
    t.choice("filter", &ReportParams::filter, {"none", "moments", "both"},
             "the rows' filter: none, moments (the filtered forms of the techniques that have "
             "one, MATH.md section 16, in place of the unfiltered), or both");
    t.flag("no_convergence", &ReportParams::noConvergence,
           "skip the reference's convergence (renders at spp/16, spp/4)");
    t.flag("no_stability", &ReportParams::noStability,
           "skip the stability sweeps (CPU float and double, and GLSL)");
    return t;
  }();
  return table;
}

// --- scene overrides ------------------------------------------------------------------

namespace {

using scene::Scene;
using scene::ScenePits;

SceneOverride real(std::string name, std::string key, double lo, double hi, std::string help,
                   std::function<void(Scene&, double)> set) {
  return {{std::move(name),
           ParamKind::Real,
           "a number in [" + scene::detail::toText(lo) + ", " + scene::detail::toText(hi) + "]",
           std::move(help),
           {}},
          std::move(key),
          lo,
          hi,
          {},
          [set](Scene& s, const Scalar& v) { set(s, std::get<double>(v)); }};
}

SceneOverride integer(std::string name, std::string key, int64_t lo, int64_t hi, std::string help,
                      std::function<void(Scene&, int64_t)> set) {
  return {{std::move(name),
           ParamKind::Integer,
           "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
           std::move(help),
           {}},
          std::move(key),
          double(lo),
          double(hi),
          {},
          [set](Scene& s, const Scalar& v) { set(s, std::get<int64_t>(v)); }};
}

SceneOverride choice(std::string name, std::string key, std::vector<std::string> choices,
                     std::string help, std::function<void(Scene&, const std::string&)> set) {
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  return {{std::move(name), ParamKind::Choice, "one of " + list, std::move(help), {}},
          std::move(key),
          0,
          0,
          std::move(choices),
          [set](Scene& s, const Scalar& v) { set(s, std::get<std::string>(v)); }};
}

SceneOverride text(std::string name, std::string key, std::string allowed, std::string help,
                   std::function<void(Scene&, const std::string&)> set) {
  return {{std::move(name), ParamKind::Text, std::move(allowed), std::move(help), {}},
          std::move(key),
          0,
          0,
          {},
          [set](Scene& s, const Scalar& v) { set(s, std::get<std::string>(v)); }};
}

std::vector<std::string> metalNames() {
  std::vector<std::string> metals;
  for (const auto& p : mdf::kMetalPresets) metals.emplace_back(p.name);
  return metals;
}

std::vector<std::string> variantNames() {
  std::vector<std::string> variants;
  for (mdf::Variant v : mdf::kAllVariants) variants.emplace_back(mdf::variantName(v));
  return variants;
}

// "r,g,b" or one value, each in [0, 1].
mdf::Vec3<double> parseF0(const std::string& text) {
  std::vector<double> c;
  for (const std::string& part : splitList(text)) {
    char* end = nullptr;
    const double v = std::strtod(part.c_str(), &end);
    if (*end != '\0' || !std::isfinite(v) || v < 0 || v > 1)
      throw ParamError("each component must be a number in [0, 1]");
    c.push_back(v);
  }
  if (c.size() == 1) return {c[0], c[0], c[0]};
  if (c.size() == 3) return {c[0], c[1], c[2]};
  throw ParamError("give one value or three ('r,g,b')");
}

SceneOverride exOverride() {
  return real("ex", "material.ex", 0, 1e8, "exponent along the brushing direction",
              [](Scene& s, double v) {
                s.ex = v;
                s.variations.clear();  // the flags name one material
              });
}
SceneOverride eyOverride() {
  return real("ey", "material.ey", 0, 1e8, "exponent across it", [](Scene& s, double v) {
    s.ey = v;
    s.variations.clear();
  });
}
SceneOverride metalOverride() {
  return choice("metal", "material.metal", metalNames(), "metal preset for F0 (Schlick's Fresnel)",
                [](Scene& s, const std::string& v) {
                  s.metal = v;
                  s.f0.reset();
                });
}
SceneOverride f0Override() {
  return text("f0", "material.f0", "linear RGB 'r,g,b' or one value in [0, 1]",
              "F0, overriding the metal preset",
              [](Scene& s, const std::string& v) { s.f0 = parseF0(v); });
}
SceneOverride envIntensityOverride() {
  return real("environment_intensity", "environment.intensity", 0, 1e6,
              "scale of the environment's radiance",
              [](Scene& s, double v) { s.environmentIntensity = v; });
}
void setEnvironment(Scene& s, const std::string& v, bool mustExist) {
  s.environmentFile.clear();
  s.environmentProcedural.clear();
  if (v == "studio") {
    s.environmentProcedural = "studio";
  } else if (v != "none") {
    if (mustExist && !fs::is_regular_file(v)) throw ParamError("no such file");
    s.environmentFile = v;
  }
}

ScenePits& pitsOf(Scene& s) {
  if (!s.pits) {
    if (!s.normalMapFile.empty()) throw ParamError("the scene has a normal_map.file, not pits");
    s.pits = scene::ScenePits{};
  }
  return *s.pits;
}
// A flag that sets a key of [normal_map.pits]: the pits table's own declaration of the key
// (its name, what it allows, its help), the scene's pits resolved again with it (a pit
// that does not fit with the new value, ...). count 0 is a flat plane: no pits.
SceneOverride pitsOverride(const std::string& name, const std::string& more = "") {
  const auto* p = scene::pitsTable().find(name);
  if (!p) throw std::logic_error("no pits parameter " + name);
  scene::ParamInfo info = p->info;
  info.help += more;
  return {info,
          "normal_map.pits." + name,
          p->lo,
          p->hi,
          p->choices,
          [p, name](Scene& s, const Scalar& v) {
            if (name == "count" && v == Scalar(int64_t(0))) {
              s.pits.reset();
              return;
            }
            ScenePits& pits = pitsOf(s);
            scene::pitsTable().set(pits.params, *p, v);
            pits.given.insert(name);
            try {
              pits.resolve();
            } catch (const scene::ParamConflict& e) {
              throw ParamError(e.what());
            }
          }};
}

}  // namespace

const OverrideTable& previewOverrides() {
  static const OverrideTable t = {
      exOverride(),
      eyOverride(),
      real("brushing", "material.brushing", -360, 360,
           "angle of the brushing direction from +u, degrees",
           [](Scene& s, double v) { s.brushingDeg = v; }),
      real("exposure", "render.exposure", 0, 1e6, "factor applied before tone mapping the PNGs",
           [](Scene& s, double v) { s.exposure = v; }),
      envIntensityOverride(),
      metalOverride(),
      f0Override(),
      choice("shape", "geometry.shape", {"plane", "sphere", "torus"},
             "the shape drawn (in place of geometry.mesh)",
             [](Scene& s, const std::string& v) {
               s.shape = v;
               s.meshFile.clear();
               s.meshNode.clear();
             }),
      text("normal_map", "normal_map.file", "a file, or none",
           "RGB = (n + 1)/2 tangent space (from mdfbake pits), or none",
           [](Scene& s, const std::string& v) {
             s.normalMapFile = v == "none" ? fs::path() : fs::path(v);
             s.pits.reset();
           }),
      choice("convention", "normal_map.convention", {"opengl", "directx"},
             "opengl (green = +v) or directx",
             [](Scene& s, const std::string& v) { s.normalMapDirectX = v == "directx"; }),
      text("tiling", "normal_map.tiling", "U or U,V, numbers in (0, 1e4]",
           "repeats of the normal map",
           [](Scene& s, const std::string& v) {
             const std::vector<std::string> parts = splitList(v);
             std::vector<double> uv;
             for (const std::string& p : parts) {
               char* end = nullptr;
               const double x = std::strtod(p.c_str(), &end);
               if (*end != '\0' || !(x > 0 && x <= 1e4))
                 throw ParamError("give U or U,V in (0, 1e4]");
               uv.push_back(x);
             }
             if (uv.empty() || uv.size() > 2) throw ParamError("give U or U,V in (0, 1e4]");
             s.tilingU = uv[0];
             s.tilingV = uv.back();
             s.texelDensity = s.tileSize = 0;  // the repeat given replaces a physical size
           }),
      text("environment", "environment.file", "a file, studio or none",
           "a lat-long EXR/HDR, studio (procedural) or none",
           [](Scene& s, const std::string& v) { setEnvironment(s, v, false); }),
      choice("lut_variant", "lut.variant", variantNames(),
             "the variant the lut techniques tabulate",
             [](Scene& s, const std::string& v) { s.lut.variant = v; }),
      integer("delta_res", "lut.delta_res", 1, 512,
              "the tables' resolution in the tilt (as mdfbake lut --delta-res)",
              [](Scene& s, int64_t v) { s.lut.deltaRes = v; }),
      integer("h_res", "lut.h_res", 2, 1024,
              "the tables' resolution in the half vector (as mdfbake lut --h-res)",
              [](Scene& s, int64_t v) { s.lut.hRes = v; }),
      text("lut_mdf_file", "lut.mdf_file", "an EXR file",
           "the lut-mdf table (from mdfbake lut) instead of baking it",
           [](Scene& s, const std::string& v) { s.lutMdfFile = v; }),
      text("lut_warp_file", "lut.warp_file", "an EXR file",
           "the lut-warp table (mdfbake lut --content warp) instead of baking it",
           [](Scene& s, const std::string& v) { s.lutWarpFile = v; }),
  };
  return t;
}

const OverrideTable& referenceOverrides() {
  static const OverrideTable table = [] {
    OverrideTable t = {exOverride(),
                       eyOverride(),
                       metalOverride(),
                       f0Override(),
                       pitsOverride("count", " (0: a flat plane)"),
                       pitsOverride("radius"),
                       pitsOverride("depth")};
    t.push_back(text("environment", "environment.file", "a file, studio or none",
                     "a lat-long EXR/HDR sampled through the BRDF, studio (procedural) or none",
                     [](Scene& s, const std::string& v) { setEnvironment(s, v, true); }));
    t.push_back(envIntensityOverride());
    return t;
  }();
  return table;
}

Scalar overrideValue(const SceneOverride& o, std::string_view text) {
  return scene::detail::check(o.info, scene::detail::fromText(o.info, text), o.lo, o.hi, o.choices);
}

void applyOverrides(const OverrideTable& table, const OverrideValues& given, Scene& s) {
  // Both set F0: one wins silently otherwise.
  if (given.count("metal") && given.count("f0"))
    throw ParamError("--metal " + scene::detail::toText(given.at("metal")) + " and --f0 " +
                     scene::detail::toText(given.at("f0")) +
                     ": both set F0; give one (--f0 for F0 itself, --metal for a preset's)");
  for (const SceneOverride& o : table) {
    const auto it = given.find(o.info.name);
    if (it == given.end()) continue;
    try {
      o.apply(s, it->second);
    } catch (const ParamError& e) {
      throw ParamError(o.info.flag() + " " + scene::detail::toText(it->second) + ": " + e.what());
    }
  }
}

namespace {

template <class R>
void addCheck(scene::StageTableChecks& checks, const scene::ParamTable<R>& table) {
  checks[table.table()] = [&table](const scene::RawTable& raw, const std::string& source,
                                   std::vector<scene::Diagnostic>& errors) {
    R r{};
    table.apply(r, raw, source, &errors);
  };
}

}  // namespace

const scene::StageTableChecks& stageTableChecks() {
  static const scene::StageTableChecks checks = [] {
    scene::StageTableChecks c;
    addCheck(c, previewTable());
    addCheck(c, referenceTable());
    addCheck(c, reportTable());
    addCheck(c, exportTable());
    addCheck(c, shaderTable());
    return c;
  }();
  return checks;
}

}  // namespace bake
