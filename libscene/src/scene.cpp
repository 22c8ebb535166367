#include "scene/scene.h"

#include "embedded_scenes.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "mdf/metals.h"
#include "mdf/variants.h"

namespace scene {

namespace {

// Reads one TOML table, remembering the keys it was asked for: finish() reports the
// others as unknown, with their line.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string path, const std::string& source)
      : table_(table), path_(std::move(path)), source_(source) {}

  [[noreturn]] void fail(const toml::node* node, const std::string& message) const {
    const auto line = node ? node->source().begin.line : table_.source().begin.line;
    throw SceneError(fmt::format("{}:{}: {}", source_, line, message));
  }
  std::string where(std::string_view key) const {
    return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
  }

  const toml::node* node(std::string_view key) {
    used_.insert(std::string(key));
    return table_.get(key);
  }

  void number(std::string_view key, double& out, double lo, double hi) {
    const toml::node* n = node(key);
    if (!n) return;
    const auto v = n->value<double>();
    if (!v || !(n->is_integer() || n->is_floating_point()))
      fail(n, fmt::format("{}: expected a number", where(key)));
    if (!std::isfinite(*v) || *v < lo || *v > hi)
      fail(n, fmt::format("{} = {}: must be in [{}, {}]", where(key), *v, lo, hi));
    out = *v;
  }
  template <class Int>
  void integer(std::string_view key, Int& out, int64_t lo, int64_t hi) {
    const toml::node* n = node(key);
    if (!n) return;
    const auto v = n->value<int64_t>();
    if (!n->is_integer() || !v) fail(n, fmt::format("{}: expected an integer", where(key)));
    if (*v < lo || *v > hi)
      fail(n, fmt::format("{} = {}: must be in [{}, {}]", where(key), *v, lo, hi));
    out = Int(*v);
  }
  void boolean(std::string_view key, bool& out) {
    const toml::node* n = node(key);
    if (!n) return;
    if (!n->is_boolean()) fail(n, fmt::format("{}: expected true or false", where(key)));
    out = *n->value<bool>();
  }
  void string(std::string_view key, std::string& out,
              const std::vector<std::string>& allowed = {}) {
    const toml::node* n = node(key);
    if (!n) return;
    if (!n->is_string()) fail(n, fmt::format("{}: expected a string", where(key)));
    const std::string v = *n->value<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(n, fmt::format("{} = \"{}\": must be one of {}", where(key), v, list));
    }
    out = v;
  }
  // A file the scene reads; its key and line go into `inputs` for the bake's check that no
  // output is one of them.
  void path(std::string_view key, std::filesystem::path& out, const std::filesystem::path& base,
            std::vector<SceneInput>& inputs) {
    std::string s;
    string(key, s);
    if (s.empty()) return;
    std::filesystem::path p(s);
    out = p.is_absolute() ? p : base / p;
    inputs.push_back({where(key), int(table_.get(key)->source().begin.line), out});
  }
  void vec3(std::string_view key, mdf::Vec3<double>& out, double lo, double hi) {
    const toml::node* n = node(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3)
      fail(n, fmt::format("{}: expected an array of 3 numbers", where(key)));
    for (size_t k = 0; k < 3; ++k) {
      const auto v = (*a)[k].value<double>();
      if (!v || !std::isfinite(*v) || *v < lo || *v > hi)
        fail(n, fmt::format("{}: each component must be a number in [{}, {}]", where(key), lo, hi));
      out[int(k)] = *v;
    }
  }
  std::vector<std::string> strings(std::string_view key, bool& given) {
    std::vector<std::string> out;
    const toml::node* n = node(key);
    given = n != nullptr;
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) fail(n, fmt::format("{}: expected an array of strings", where(key)));
    for (const toml::node& e : *a) {
      if (!e.is_string()) fail(n, fmt::format("{}: expected an array of strings", where(key)));
      out.push_back(*e.value<std::string>());
    }
    return out;
  }
  const toml::table* subtable(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(n, fmt::format("{}: expected a table [{}]", where(key), where(key)));
    return n->as_table();
  }
  const toml::array* tableArray(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    if (!n->is_array_of_tables())
      fail(n, fmt::format("{}: expected [[{}]] tables", where(key), where(key)));
    return n->as_array();
  }
  void finish() const {
    for (const auto& [key, value] : table_) {
      const std::string k(key.str());
      if (used_.count(k)) continue;
      std::string known;
      for (const auto& u : used_) known += (known.empty() ? "" : ", ") + u;
      throw SceneError(fmt::format("{}:{}: unknown key '{}'{} (known keys: {})", source_,
                                   key.source().begin.line, where(k),
                                   path_.empty() ? "" : " in [" + path_ + "]", known));
    }
  }
  const std::string& source() const { return source_; }

 private:
  const toml::table& table_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

std::vector<std::string> metalNames() {
  std::vector<std::string> out;
  for (const auto& m : mdf::kMetalPresets) out.emplace_back(m.name);
  return out;
}

// A stage's table as plain values (scene/params.h): arrays become comma-joined text,
// as a list or range is written on the command line.
RawTable rawTable(const toml::table& t, const std::string& path, const std::string& source) {
  RawTable raw{path, int(t.source().begin.line), {}};
  const auto scalar = [&](const toml::node& n, const std::string& key) -> Scalar {
    if (n.is_boolean()) return *n.value<bool>();
    if (n.is_integer()) return *n.value<int64_t>();
    if (n.is_floating_point()) return *n.value<double>();
    if (n.is_string()) return *n.value<std::string>();
    throw SceneError(
        fmt::format("{}:{}: {}.{}: expected a number, a string, true or false, or an array of them",
                    source, n.source().begin.line, path, key));
  };
  // A value as the file writes it: strings quoted, numbers as toText gives them.
  const auto written = [](const Scalar& v) {
    const std::string* s = std::get_if<std::string>(&v);
    return s ? "\"" + *s + "\"" : detail::toText(v);
  };
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    Scalar v;
    std::string text;
    if (const toml::array* a = node.as_array()) {
      std::string joined;
      for (const toml::node& e : *a) {
        const Scalar one = scalar(e, key);
        if (std::holds_alternative<bool>(one))
          throw SceneError(fmt::format("{}:{}: {}.{}: an array of numbers or strings", source,
                                       node.source().begin.line, path, key));
        if (!joined.empty()) joined += ',';  // appended: GCC 12 -Wrestrict false positive on +
        joined += detail::toText(one);
        text += (text.empty() ? "[" : ", ") + written(one);
      }
      v = joined;
      text += text.empty() ? "[]" : "]";
    } else {
      v = scalar(node, key);
      text = written(v);
    }
    raw.entries.push_back({key, v, int(node.source().begin.line), text});
  }
  return raw;
}

// radius_min and radius_max, the keys of an older scene format, were replaced by one key,
// radius = [A, B]: refused naming each of them that is there and the key to write instead.
void refuseOldRadiusKeys(const RawTable& raw, const std::string& source) {
  std::vector<const RawEntry*> old;
  for (const RawEntry& e : raw.entries)
    if (e.key == "radius_min" || e.key == "radius_max") old.push_back(&e);
  if (old.empty()) return;
  std::sort(old.begin(), old.end(),
            [](const RawEntry* a, const RawEntry* b) { return a->line < b->line; });
  std::string keys, lines;
  for (const RawEntry* e : old) {
    keys += fmt::format("{}{}.{} = {}", keys.empty() ? "" : " and ", raw.path, e->key,
                        detail::toText(e->value));
    lines += fmt::format("{}{}", lines.empty() ? "" : ",", e->line);
  }
  const auto value = [&](const char* key, const char* otherwise) {
    for (const RawEntry* e : old)
      if (e->key == key) return detail::toText(e->value);
    return std::string(otherwise);
  };
  throw SceneError(
      fmt::format("{}:{}: {}: replaced by one key, radius = [A, B] (here: radius = "
                  "[{}, {}])",
                  source, lines, keys, value("radius_min", "A"), value("radius_max", "B")));
}

// [lut]: lutTable() but for the keys that come from elsewhere in a scene (ex, ey,
// content), and the files of the tables to read instead of baking them.
void readLut(const toml::table& t, Scene& s, const std::string& source,
             const std::filesystem::path& baseDir) {
  const RawTable raw = rawTable(t, "lut", source);
  RawTable params{raw.path, raw.line, {}};
  std::string known;
  for (const auto& p : lutTable().params())
    if (lutKeyElsewhere(p.info.name).empty()) known += p.info.name + ", ";
  known += "mdf_file, warp_file";
  for (const RawEntry& e : raw.entries) {
    if (e.key == "mdf_file" || e.key == "warp_file") {
      const std::string* text = std::get_if<std::string>(&e.value);
      if (!text || text->empty())
        throw SceneError(fmt::format("{}:{}: lut.{}: expected a file name", source, e.line, e.key));
      const std::filesystem::path path(*text);
      std::filesystem::path& file = e.key == "mdf_file" ? s.lutMdfFile : s.lutWarpFile;
      file = path.is_absolute() ? path : baseDir / path;
      s.inputs.push_back({"lut." + e.key, e.line, file});
    } else if (const std::string elsewhere = lutKeyElsewhere(e.key); !elsewhere.empty()) {
      throw SceneError(fmt::format("{}:{}: lut.{}: in a scene it comes from {}", source, e.line,
                                   e.key, elsewhere));
    } else if (lutTable().find(e.key)) {
      params.entries.push_back(e);
    } else {
      throw SceneError(fmt::format("{}:{}: unknown key 'lut.{}' (known keys of [lut]: {})", source,
                                   e.line, e.key, known));
    }
  }
  try {
    lutTable().apply(s.lut, params, source);
    resolveLut(s.lut);
  } catch (const ParamConflict& e) {
    throw SceneError(lutTable().sceneMessage(s.lut, e, raw, source));
  } catch (const ParamError& e) {
    throw SceneError(e.what());
  }
}

}  // namespace

Scene parseScene(std::string_view text, const std::string& sourceName,
                 const std::filesystem::path& baseDir) {
  toml::table root;
  try {
    root = toml::parse(text, sourceName);
  } catch (const toml::parse_error& e) {
    throw SceneError(fmt::format("{}:{}: {}", sourceName, e.source().begin.line, e.description()));
  }
  Scene s;
  s.name = sourceName;
  TableReader top(root, "", sourceName);
  top.string("title", s.title);

  if (const toml::table* t = top.subtable("render")) {
    TableReader r(*t, "render", sourceName);
    r.integer("size", s.size, 8, 8192);
    r.number("exposure", s.exposure, 0, 1e6);
    r.vec3("background", s.background, 0, 1e6);
    bool given = false;
    s.techniques = r.strings("techniques", given);
    r.finish();
  }
  if (const toml::table* t = top.subtable("geometry")) {
    TableReader r(*t, "geometry", sourceName);
    r.string("shape", s.shape, {"plane", "sphere", "torus"});
    r.number("radius", s.radius, 1e-3, 1e3);
    r.number("minor_radius", s.minorRadius, 1e-3, 1e3);
    r.number("size", s.planeSize, 1e-3, 1e3);
    r.integer("segments", s.segments, 3, 2048);
    r.vec3("rotation", s.rotationDeg, -360, 360);
    r.path("mesh", s.meshFile, baseDir, s.inputs);
    r.string("node", s.meshNode);
    r.finish();
    if (const toml::node* m = t->get("mesh")) {
      if (s.meshFile.empty())
        r.fail(m, "geometry.mesh: expected a file name (.obj, .gltf or .glb)");
      if (t->get("shape")) r.fail(t->get("shape"), "geometry: give shape or mesh, not both");
      s.meshSource = fmt::format("{}:{}: geometry.mesh = \"{}\"", sourceName,
                                 m->source().begin.line, m->value_or(std::string()));
    } else if (const toml::node* n = t->get("node")) {
      r.fail(n, "geometry.node: names a node of geometry.mesh, which is not given");
    }
  }
  if (const toml::table* t = top.subtable("camera")) {
    s.cameraSet = true;
    TableReader r(*t, "camera", sourceName);
    r.vec3("position", s.cameraPosition, -1e4, 1e4);
    r.vec3("target", s.cameraTarget, -1e4, 1e4);
    r.vec3("up", s.cameraUp, -1, 1);
    r.number("fov", s.fovDeg, 1, 170);
    r.finish();
    // The look-at frame needs a view direction and an up that is not along it.
    const auto vec = [](const mdf::Vec3<double>& v) {
      return fmt::format("[{}, {}, {}]", v.x, v.y, v.z);
    };
    const mdf::Vec3<double> view = s.cameraTarget - s.cameraPosition;
    if (glm::length(view) == 0)
      r.fail(t, fmt::format("camera.position = camera.target = {}: the camera needs a view "
                            "direction; move one of them",
                            vec(s.cameraPosition)));
    if (glm::length(s.cameraUp) == 0)
      r.fail(t, fmt::format("camera.up = {}: must not be zero", vec(s.cameraUp)));
    if (glm::length(glm::cross(glm::normalize(view), glm::normalize(s.cameraUp))) < 1e-6)
      r.fail(t, fmt::format("camera.up = {} is parallel to the view direction camera.target - "
                            "camera.position = {}: give an up that is not along it",
                            vec(s.cameraUp), vec(view)));
  }
  if (const toml::array* lights = top.tableArray("light")) {
    for (const toml::node& n : *lights) {
      TableReader r(*n.as_table(), "light", sourceName);
      SceneLight l;
      std::string type = "directional";
      r.string("type", type, {"directional", "point"});
      l.point = type == "point";
      r.vec3("direction", l.direction, -1e4, 1e4);
      r.vec3("position", l.position, -1e4, 1e4);
      r.vec3("color", l.color, 0, 1e6);
      r.number("intensity", l.intensity, 0, 1e9);
      r.finish();
      if (!l.point && glm::length(l.direction) == 0)
        r.fail(&n, "light.direction: must not be zero");
      s.lights.push_back(l);
    }
    if (s.lights.size() > 8) top.fail(lights, fmt::format("{} lights: at most 8", s.lights.size()));
  }
  if (const toml::table* t = top.subtable("environment")) {
    TableReader r(*t, "environment", sourceName);
    r.path("file", s.environmentFile, baseDir, s.inputs);
    r.string("procedural", s.environmentProcedural, {"studio"});
    r.number("intensity", s.environmentIntensity, 0, 1e6);
    r.integer("samples", s.environmentSamples, 1, 256);
    r.finish();
    if (!s.environmentFile.empty() && !s.environmentProcedural.empty())
      r.fail(t, "environment: give file or procedural, not both");
    if (s.environmentFile.empty() && s.environmentProcedural.empty())
      r.fail(t, "environment: give file (a lat-long EXR/HDR) or procedural = \"studio\"");
  }
  if (const toml::table* t = top.subtable("material")) {
    TableReader r(*t, "material", sourceName);
    r.number("ex", s.ex, 0, 1e8);
    r.number("ey", s.ey, 0, 1e8);
    r.string("metal", s.metal, metalNames());
    if (t->get("f0")) {
      mdf::Vec3<double> f0;
      r.vec3("f0", f0, 0, 1);
      s.f0 = f0;
    }
    r.number("brushing", s.brushingDeg, -360, 360);
    r.finish();
  }
  if (const toml::array* vars = top.tableArray("variation")) {
    for (const toml::node& n : *vars) {
      TableReader r(*n.as_table(), "variation", sourceName);
      SceneVariation v{"", s.ex, s.ey};
      r.string("label", v.label);
      r.number("ex", v.ex, 0, 1e8);
      r.number("ey", v.ey, 0, 1e8);
      r.finish();
      if (v.label.empty()) v.label = fmt::format("e_x = {}, e_y = {}", v.ex, v.ey);
      s.variations.push_back(v);
    }
  }
  if (const toml::table* t = top.subtable("normal_map")) {
    TableReader r(*t, "normal_map", sourceName);
    r.path("file", s.normalMapFile, baseDir, s.inputs);
    std::string convention = "opengl";
    r.string("convention", convention, {"opengl", "directx"});
    s.normalMapDirectX = convention == "directx";
    // Physical size: one of tiling, texel_density, tile_size (MATH.md section 14).
    {
      const char* keys[] = {"tiling", "texel_density", "tile_size"};
      const toml::node* first = nullptr;
      const char* firstKey = nullptr;
      for (const char* k : keys)
        if (const toml::node* n = t->get(k)) {
          if (first)
            r.fail(n, fmt::format("normal_map.{} and normal_map.{} (line {}): give one of tiling, "
                                  "texel_density, tile_size",
                                  k, firstKey, first->source().begin.line));
          first = n;
          firstKey = k;
        }
      for (const char* k : {"texel_density", "tile_size"}) {
        const toml::node* n = r.node(k);
        if (!n) continue;
        const bool density = std::string_view(k) == "texel_density";
        const auto v = n->value<double>();
        if (!v || !(n->is_integer() || n->is_floating_point()))
          r.fail(n, fmt::format("normal_map.{}: expected a number", k));
        if (!std::isfinite(*v) || !(*v > 0))
          r.fail(n, fmt::format("normal_map.{} = {}: must be a finite number > 0 ({})", k, *v,
                                density ? "texels of the map per scene unit"
                                        : "scene units per tile of the map"));
        (density ? s.texelDensity : s.tileSize) = *v;
        s.physicalSource =
            fmt::format("{}:{}: normal_map.{} = {}", sourceName, n->source().begin.line, k, *v);
      }
    }
    double tiling = -1;
    if (const toml::node* n = t->get("tiling"); n && n->is_array()) {
      mdf::Vec3<double> tmp{1, 1, 0};
      const toml::array& a = *n->as_array();
      if (a.size() != 2 || !a[0].value<double>() || !a[1].value<double>())
        r.fail(n, "normal_map.tiling: expected a number or an array of 2 numbers");
      tmp.x = *a[0].value<double>();
      tmp.y = *a[1].value<double>();
      r.node("tiling");
      if (!(tmp.x > 0 && tmp.y > 0 && tmp.x <= 1e4 && tmp.y <= 1e4))
        r.fail(n, "normal_map.tiling: must be in (0, 1e4]");
      s.tilingU = tmp.x;
      s.tilingV = tmp.y;
    } else {
      r.number("tiling", tiling, 1e-4, 1e4);
      if (tiling > 0) s.tilingU = s.tilingV = tiling;
    }
    if (const toml::table* p = r.subtable("pits")) {
      const RawTable raw = rawTable(*p, "normal_map.pits", sourceName);
      refuseOldRadiusKeys(raw, sourceName);
      ScenePits pits;
      try {
        pits.given = pitsTable().apply(pits.params, raw, sourceName);
      } catch (const ParamError& e) {
        throw SceneError(e.what());
      }
      if (const toml::node* c = t->get("convention")) {
        if (!pits.given.count("convention")) {
          pits.params.convention = convention;
          pits.given.insert("convention");
        } else if (pits.params.convention != convention) {
          r.fail(c, fmt::format("normal_map.convention = \"{}\" and normal_map.pits.convention = "
                                "\"{}\": give one convention",
                                convention, pits.params.convention));
        }
      }
      s.normalMapDirectX = pits.params.convention == "directx";
      try {
        resolvePits(pits.params, pits.given);
      } catch (const ParamConflict& e) {
        throw SceneError(
            pitsTable().sceneMessage(applyPreset(pits.params, pits.given), e, raw, sourceName));
      }
      s.pits = pits;
    }
    r.finish();
    if (!s.normalMapFile.empty() && s.pits)
      r.fail(t, "normal_map: give file or [normal_map.pits], not both");
    if (s.normalMapFile.empty() && !s.pits)
      r.fail(t, "normal_map: give file or a [normal_map.pits] table");
  }
  s.lut.ex = s.ex;
  s.lut.ey = s.ey;
  if (const toml::table* t = top.subtable("lut")) readLut(*t, s, sourceName, baseDir);
  if (const toml::table* t = top.subtable("outputs")) {
    TableReader r(*t, "outputs", sourceName);
    SceneOutputs o;
    const std::pair<const char*, std::string*> keys[] = {{"dir", &o.dir},
                                                         {"normal_map", &o.normalMap},
                                                         {"height_map", &o.heightMap},
                                                         {"ids", &o.ids},
                                                         {"moments", &o.moments},
                                                         {"lut", &o.lut},
                                                         {"lut_warp", &o.lutWarp},
                                                         {"preview", &o.preview},
                                                         {"cost_table", &o.costTable},
                                                         {"reference", &o.reference},
                                                         {"report", &o.report},
                                                         {"roughness_map", &o.roughnessMap},
                                                         {"anisotropy_map", &o.anisotropyMap},
                                                         {"exponents", &o.exponents},
                                                         {"normal_ktx2", &o.normalKtx2},
                                                         {"normal_mips", &o.normalMips},
                                                         {"gltf", &o.gltf},
                                                         {"shader", &o.shader}};
    for (const auto& [key, target] : keys) {
      if (const toml::node* n = r.node(key)) {
        r.string(key, *target);
        if (target->empty()) r.fail(n, fmt::format("outputs.{}: an empty path", key));
        o.lines[key] = int(n->source().begin.line);
      }
    }
    r.finish();
    s.outputs = o;
  }
  for (const char* stage : {"preview", "reference", "report", "export", "shader"})
    if (const toml::table* t = top.subtable(stage))
      s.stageTables[stage] = rawTable(*t, stage, sourceName);
  top.finish();
  for (const std::string& t : s.techniques) {
    static const std::vector<std::string> known = {
        "gouraud",      "aniso",  "nmap",       "frame",   "mdf",
        "mdf-jacobian", "mobius", "gltf-aniso", "lut-mdf", "lut-warp"};
    if (std::find(known.begin(), known.end(), t) == known.end()) {
      std::string names;
      for (const std::string& k : known) names += (names.empty() ? "" : ", ") + k;
      const toml::node* at = root.at_path("render.techniques").node();
      top.fail(at ? at : root.get("render"),
               fmt::format("render.techniques: unknown technique \"{}\" (known: {})", t, names));
    }
  }
  return s;
}

Scene loadScene(const std::filesystem::path& path) {
  std::string text;
  try {
    text = render::readRegularFile(path, kMaxSceneBytes);
  } catch (const render::InputError& e) {
    throw SceneError(fmt::format("cannot read the scene file {}", e.what()));
  }
  return parseScene(text, path.string(), path.parent_path());
}

// --- built-in scenes -------------------------------------------------------------------

namespace {}  // namespace

const std::vector<std::string>& builtinSceneNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const EmbeddedScene& e : embeddedScenes()) out.emplace_back(e.name);
    return out;
  }();
  return names;
}

std::string_view builtinSceneText(std::string_view name) {
  const EmbeddedScene* found = nullptr;
  for (const EmbeddedScene& e : embeddedScenes())
    if (e.name == name) found = &e;
  if (!found) {
    std::string list;
    for (const auto& n : builtinSceneNames()) list += (list.empty() ? "" : ", ") + n;
    throw SceneError(fmt::format("--scene {}: no such built-in scene (one of {})", name, list));
  }
  return found->text;
}

Scene builtinScene(std::string_view name) {
  Scene s = parseScene(builtinSceneText(name), fmt::format("<built-in {}>", name), ".");
  s.name = std::string(name);
  return s;
}

// --- parameters of the stages ------------------------------------------------------

ResolvedPits resolveScenePits(const ScenePits& p) {
  try {
    return resolvePits(p.params, p.given);
  } catch (const ParamConflict& e) {
    throw SceneError(pitsTable().flagMessage(applyPreset(p.params, p.given), e));
  }
}

LutParams lutParamsOf(const Scene& scene, mdf::LutContent content) {
  LutParams p = scene.lut;
  p.ex = scene.ex;
  p.ey = scene.ey;
  p.content = std::string(mdf::lutContentName(content));
  if (content == mdf::LutContent::Warp) {
    const LutParams defaults;
    p.variant = defaults.variant;
    p.ex = defaults.ex;
    p.ey = defaults.ey;
  }
  return p;
}

mdf::Vec3<double> sceneF0(const Scene& scene) {
  if (scene.f0) return *scene.f0;
  const auto m = mdf::findMetal(scene.metal);
  if (!m) throw SceneError("material.metal " + scene.metal + ": unknown metal");
  return {m->f0[0], m->f0[1], m->f0[2]};
}

}  // namespace scene
