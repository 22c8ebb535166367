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
#include <optional>
#include <set>
#include <sstream>

#include "mdf/metals.h"
#include "mdf/variants.h"

namespace scene {

namespace {

// The key a message begins with ("camera.up = [0, 0, 0]: ..." names camera.up).
std::string keyOf(std::string_view message) {
  return std::string(message.substr(0, message.find_first_of(" :=")));
}

// Reads one TOML table, remembering the keys it was asked for: finish() reports the
// others as unknown, with their line. A bad value is added to `errors` (the key keeps its
// default) and the reading goes on, so that a file's errors are reported together.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string path, const std::string& source,
              std::vector<Diagnostic>& errors, GivenKeys& given)
      : table_(table), path_(std::move(path)), source_(source), errors_(errors), given_(given) {}

  void fail(const toml::node* node, const std::string& message) const {
    const auto line = node ? node->source().begin.line : table_.source().begin.line;
    errors_.push_back({{source_, int(line), keyOf(message)}, message});
  }
  std::string where(std::string_view key) const {
    return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
  }

  // The key's node (null when absent); a key present is recorded in `given` with its place.
  const toml::node* node(std::string_view key) {
    used_.insert(std::string(key));
    const toml::node* n = table_.get(key);
    if (n) given_[where(key)] = {source_, int(n->source().begin.line), where(key), written(*n)};
    return n;
  }

  void number(std::string_view key, double& out, double lo, double hi) {
    const toml::node* n = node(key);
    if (!n) return;
    const auto v = n->value<double>();
    if (!v || !(n->is_integer() || n->is_floating_point()))
      return fail(n, fmt::format("{} = {}: expected a number", where(key), written(*n)));
    if (!std::isfinite(*v) || *v < lo || *v > hi)
      return fail(n, fmt::format("{} = {}: must be in [{}, {}]", where(key), written(*n), lo, hi));
    out = *v;
  }
  template <class Int>
  void integer(std::string_view key, Int& out, int64_t lo, int64_t hi) {
    const toml::node* n = node(key);
    if (!n) return;
    const auto v = n->value<int64_t>();
    if (!n->is_integer() || !v)
      return fail(n, fmt::format("{} = {}: expected an integer", where(key), written(*n)));
    if (*v < lo || *v > hi)
      return fail(n, fmt::format("{} = {}: must be in [{}, {}]", where(key), *v, lo, hi));
    out = Int(*v);
  }
  void boolean(std::string_view key, bool& out) {
    const toml::node* n = node(key);
    if (!n) return;
    if (!n->is_boolean())
      return fail(n, fmt::format("{} = {}: expected true or false", where(key), written(*n)));
    out = *n->value<bool>();
  }
  // A string, one of `allowed` when given; false when absent or bad.
  bool string(std::string_view key, std::string& out,
              const std::vector<std::string>& allowed = {}) {
    const toml::node* n = node(key);
    if (!n) return false;
    if (!n->is_string()) {
      fail(n, fmt::format("{} = {}: expected a string", where(key), written(*n)));
      return false;
    }
    const std::string v = *n->value<std::string>();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(n, fmt::format("{} = \"{}\": must be one of {}", where(key), v, list));
      return false;
    }
    out = v;
    return true;
  }
  // A file the scene reads; its key and line go into `inputs` for the bake's check that no
  // output is one of them.
  void path(std::string_view key, std::filesystem::path& out, const std::filesystem::path& base,
            std::vector<SceneInput>& inputs) {
    std::string s;
    if (!string(key, s) || s.empty()) return;
    std::filesystem::path p(s);
    out = p.is_absolute() ? p : base / p;
    inputs.push_back({where(key), int(table_.get(key)->source().begin.line), out});
  }
  void vec3(std::string_view key, mdf::Vec3<double>& out, double lo, double hi) {
    const toml::node* n = node(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3)
      return fail(n,
                  fmt::format("{} = {}: expected an array of 3 numbers", where(key), written(*n)));
    mdf::Vec3<double> v3;
    for (size_t k = 0; k < 3; ++k) {
      const auto v = (*a)[k].value<double>();
      if (!v || !std::isfinite(*v) || *v < lo || *v > hi)
        return fail(n, fmt::format("{} = {}: each component must be a number in [{}, {}]",
                                   where(key), written(*n), lo, hi));
      v3[int(k)] = *v;
    }
    out = v3;
  }
  std::vector<std::string> strings(std::string_view key, bool& given, bool orOne = false) {
    std::vector<std::string> out;
    const toml::node* n = node(key);
    given = n != nullptr;
    if (!n) return out;
    if (orOne && n->is_string()) return {*n->value<std::string>()};
    const toml::array* a = n->as_array();
    if (!a) {
      fail(n, fmt::format("{}: expected an array of strings", where(key)));
      return {};
    }
    for (const toml::node& e : *a) {
      if (!e.is_string()) {
        fail(n, fmt::format("{}: expected an array of strings", where(key)));
        return {};
      }
      out.push_back(*e.value<std::string>());
    }
    return out;
  }
  const toml::table* subtable(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    if (!n->is_table()) {
      fail(n, fmt::format("{}: expected a table [{}]", where(key), where(key)));
      return nullptr;
    }
    return n->as_table();
  }
  const toml::array* tableArray(std::string_view key) {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    if (!n->is_array_of_tables()) {
      fail(n, fmt::format("{}: expected [[{}]] tables", where(key), where(key)));
      return nullptr;
    }
    return n->as_array();
  }
  void finish() const {
    for (const auto& [key, value] : table_) {
      const std::string k(key.str());
      if (used_.count(k)) continue;
      std::string known;
      for (const auto& u : used_) known += (known.empty() ? "" : ", ") + u;
      errors_.push_back({{source_, int(key.source().begin.line), where(k)},
                         fmt::format("unknown key '{}'{} (known keys: {})", where(k),
                                     path_.empty() ? "" : " in [" + path_ + "]", known)});
    }
  }
  const std::string& source() const { return source_; }
  std::vector<Diagnostic>& errors() const { return errors_; }

  // A value as the file writes it: strings quoted, numbers as written (shortest round
  // trip), arrays in brackets.
  static std::string written(const toml::node& n) {
    if (const auto* s = n.as_string()) return "\"" + s->get() + "\"";
    if (const auto* i = n.as_integer()) return std::to_string(i->get());
    if (const auto* d = n.as_floating_point()) return detail::toText(d->get());
    if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
    if (const auto* a = n.as_array()) {
      std::string text;
      for (const toml::node& e : *a) text += (text.empty() ? "[" : ", ") + written(e);
      return text.empty() ? "[]" : text + "]";
    }
    return n.is_table() ? "{...}" : "?";
  }

 private:
  const toml::table& table_;
  std::string path_;
  const std::string& source_;
  std::vector<Diagnostic>& errors_;
  GivenKeys& given_;
  std::set<std::string> used_;
};

std::vector<std::string> metalNames() {
  std::vector<std::string> out;
  for (const auto& m : mdf::kMetalPresets) out.emplace_back(m.name);
  return out;
}

// A stage's table as plain values (scene/params.h), each with its line; a value no table
// takes (a nested table, an array of tables or of booleans) is an error in `errors`.
RawTable rawTable(const toml::table& t, const std::string& path, const std::string& source,
                  std::vector<Diagnostic>& errors) {
  RawTable raw{path, int(t.source().begin.line), {}};
  const auto scalar = [](const toml::node& n) -> std::optional<Scalar> {
    if (n.is_boolean()) return *n.value<bool>();
    if (n.is_integer()) return *n.value<int64_t>();
    if (n.is_floating_point()) return *n.value<double>();
    if (n.is_string()) return *n.value<std::string>();
    return std::nullopt;
  };
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    const SourceLoc loc{source, int(node.source().begin.line), path + "." + key};
    std::optional<Scalar> v;
    if (const toml::array* a = node.as_array()) {
      std::vector<ArrayItem> items;
      for (const toml::node& e : *a) {
        const std::optional<Scalar> one = scalar(e);
        if (!one || std::holds_alternative<bool>(*one)) {
          items.clear();
          break;
        }
        std::visit(
            [&](const auto& x) {
              if constexpr (std::is_constructible_v<ArrayItem, decltype(x)>) items.push_back(x);
            },
            *one);
      }
      if (items.size() == a->size()) v = Scalar(std::move(items));
      if (!v) {
        errors.push_back({loc, loc.key + ": an array of numbers or strings"});
        continue;
      }
    } else if (!(v = scalar(node))) {
      errors.push_back(
          {loc, loc.key + ": expected a number, a string, true or false, or an array of them"});
      continue;
    }
    raw.entries.push_back({key, *v, loc.line, TableReader::written(node)});
  }
  return raw;
}

// radius_min and radius_max, the keys of an older scene format, were replaced by one key,
// radius = [A, B]: refused naming each of them that is there and the key to write instead.
void refuseOldRadiusKeys(RawTable& raw, const std::string& source,
                         std::vector<Diagnostic>& errors) {
  std::vector<RawEntry> old;
  for (const RawEntry& e : raw.entries)
    if (e.key == "radius_min" || e.key == "radius_max") old.push_back(e);
  if (old.empty()) return;
  std::erase_if(raw.entries,
                [](const RawEntry& e) { return e.key == "radius_min" || e.key == "radius_max"; });
  const auto value = [&](const char* key, const char* otherwise) {
    for (const RawEntry& e : old)
      if (e.key == key) return detail::toText(e.value);
    return std::string(otherwise);
  };
  for (const RawEntry& e : old)
    errors.push_back({{source, e.line, raw.path + "." + e.key},
                      fmt::format("{}.{} = {}: replaced by one key, radius = [A, B] (here: radius "
                                  "= [{}, {}])",
                                  raw.path, e.key, e.written, value("radius_min", "A"),
                                  value("radius_max", "B"))});
}

// [lut]: lutTable() but for the keys that come from elsewhere in a scene (ex, ey,
// content), and the files of the tables to read instead of baking them.
void readLut(const toml::table& t, Scene& s, const std::string& source,
             const std::filesystem::path& baseDir, std::vector<Diagnostic>& errors) {
  const RawTable raw = rawTable(t, "lut", source, errors);
  RawTable params{raw.path, raw.line, {}};
  std::string known;
  for (const auto& p : lutTable().params())
    if (lutKeyElsewhere(p.info.name).empty()) known += p.info.name + ", ";
  known += "mdf_file, warp_file";
  for (const RawEntry& e : raw.entries) {
    const SourceLoc loc{source, e.line, "lut." + e.key};
    if (e.key == "mdf_file" || e.key == "warp_file") {
      const std::string* text = std::get_if<std::string>(&e.value);
      if (!text || text->empty()) {
        errors.push_back({loc, loc.key + ": expected a file name"});
        continue;
      }
      const std::filesystem::path path(*text);
      std::filesystem::path& file = e.key == "mdf_file" ? s.lutMdfFile : s.lutWarpFile;
      file = path.is_absolute() ? path : baseDir / path;
      s.inputs.push_back({loc.key, e.line, file});
    } else if (const std::string elsewhere = lutKeyElsewhere(e.key); !elsewhere.empty()) {
      errors.push_back({loc, fmt::format("{}: in a scene it comes from {}", loc.key, elsewhere)});
    } else if (lutTable().find(e.key)) {
      params.entries.push_back(e);
    } else {
      errors.push_back(
          {loc, fmt::format("unknown key '{}' (known keys of [lut]: {})", loc.key, known)});
    }
  }
  const size_t before = errors.size();
  const GivenKeys given = lutTable().apply(s.lut, params, source, &errors);
  if (errors.size() > before) return;
  try {
    resolveLut(s.lut);
  } catch (const ParamConflict& e) {
    errors.push_back(lutTable().sceneMessage(s.lut, e, given, {source, raw.line, "lut"}));
  }
}

// [render]: the image and the techniques it draws.
void readRender(const toml::table& t, Scene& s, const std::string& source,
                std::vector<Diagnostic>& errors) {
  TableReader r(t, "render", source, errors, s.where);
  r.integer("size", s.size, 8, 8192);
  r.number("exposure", s.exposure, 0, 1e6);
  r.vec3("background", s.background, 0, 1e6);
  bool given = false;
  s.techniques = r.strings("techniques", given);
  s.filters = r.strings("filter", given, true);
  r.finish();
  static const std::vector<std::string> known = {"gouraud", "aniso",        "nmap",   "frame",
                                                 "mdf",     "mdf-jacobian", "mobius", "gltf-aniso",
                                                 "lut-mdf", "lut-warp"};
  for (const std::string& name : s.techniques) {
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    std::string names;
    for (const std::string& k : known) names += (names.empty() ? "" : ", ") + k;
    r.fail(t.get("techniques"),
           fmt::format("render.techniques: unknown technique \"{}\" (known: {})", name, names));
  }
  for (const std::string& f : s.filters)
    if (f != "none" && f != "moments")
      r.fail(t.get("filter"),
             fmt::format("render.filter: unknown filter \"{}\" (known: none, moments)", f));
  if (s.filters.size() > 1 && s.filters.size() != s.techniques.size())
    r.fail(t.get("filter"),
           fmt::format("render.filter: {} filters for {} techniques: give one for all, or one "
                       "per render.techniques entry",
                       s.filters.size(), s.techniques.size()));
}

// [geometry]: a built-in shape, or a mesh file and its node.
void readGeometry(const toml::table& t, Scene& s, const std::string& source,
                  const std::filesystem::path& baseDir, std::vector<Diagnostic>& errors) {
  TableReader r(t, "geometry", source, errors, s.where);
  r.string("shape", s.shape, {"plane", "sphere", "torus"});
  r.number("radius", s.radius, 1e-3, 1e3);
  r.number("minor_radius", s.minorRadius, 1e-3, 1e3);
  r.number("size", s.planeSize, 1e-3, 1e3);
  r.integer("segments", s.segments, 3, 2048);
  r.vec3("rotation", s.rotationDeg, -360, 360);
  r.path("mesh", s.meshFile, baseDir, s.inputs);
  r.string("node", s.meshNode);
  r.finish();
  if (const toml::node* m = t.get("mesh")) {
    if (s.meshFile.empty()) r.fail(m, "geometry.mesh: expected a file name (.obj, .gltf or .glb)");
    if (t.get("shape")) r.fail(t.get("shape"), "geometry: give shape or mesh, not both");
  } else if (const toml::node* n = t.get("node")) {
    r.fail(n, "geometry.node: names a node of geometry.mesh, which is not given");
  }
}

// [camera]: a look-at frame with a view direction and an up not along it.
void readCamera(const toml::table& t, Scene& s, const std::string& source,
                std::vector<Diagnostic>& errors) {
  s.cameraSet = true;
  TableReader r(t, "camera", source, errors, s.where);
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
    r.fail(&t, fmt::format("camera.position = camera.target = {}: the camera needs a view "
                           "direction; move one of them",
                           vec(s.cameraPosition)));
  else if (glm::length(s.cameraUp) == 0)
    r.fail(&t, fmt::format("camera.up = {}: must not be zero", vec(s.cameraUp)));
  else if (glm::length(glm::cross(glm::normalize(view), glm::normalize(s.cameraUp))) < 1e-6)
    r.fail(&t, fmt::format("camera.up = {} is parallel to the view direction camera.target - "
                           "camera.position = {}: give an up that is not along it",
                           vec(s.cameraUp), vec(view)));
}

// [environment]: a lat-long file or the procedural studio.
void readEnvironment(const toml::table& t, Scene& s, const std::string& source,
                     const std::filesystem::path& baseDir, std::vector<Diagnostic>& errors) {
  TableReader r(t, "environment", source, errors, s.where);
  r.path("file", s.environmentFile, baseDir, s.inputs);
  r.string("procedural", s.environmentProcedural, {"studio"});
  r.number("intensity", s.environmentIntensity, 0, 1e6);
  r.integer("samples", s.environmentSamples, 1, 256);
  r.finish();
  if (!s.environmentFile.empty() && !s.environmentProcedural.empty())
    r.fail(&t, "environment: give file or procedural, not both");
  if (s.environmentFile.empty() && s.environmentProcedural.empty())
    r.fail(&t, "environment: give file (a lat-long EXR/HDR) or procedural = \"studio\"");
}

// [material]: the exponents, the metal and the brushing.
void readMaterial(const toml::table& t, Scene& s, const std::string& source,
                  std::vector<Diagnostic>& errors) {
  TableReader r(t, "material", source, errors, s.where);
  r.number("ex", s.ex, 0, 1e8);
  r.number("ey", s.ey, 0, 1e8);
  r.string("metal", s.metal, metalNames());
  if (t.get("f0")) {
    mdf::Vec3<double> f0;
    r.vec3("f0", f0, 0, 1);
    s.f0 = f0;
  }
  r.number("brushing", s.brushingDeg, -360, 360);
  r.finish();
}

// normal_map: the physical size, one of tiling, texel_density, tile_size (MATH.md
// section 14).
void readPhysicalSize(const toml::table& t, TableReader& r, Scene& s) {
  const char* keys[] = {"tiling", "texel_density", "tile_size"};
  const toml::node* first = nullptr;
  const char* firstKey = nullptr;
  for (const char* k : keys)
    if (const toml::node* n = t.get(k)) {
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
    if (!v || !(n->is_integer() || n->is_floating_point())) {
      r.fail(n, fmt::format("normal_map.{} = {}: expected a number", k, TableReader::written(*n)));
      continue;
    }
    if (!std::isfinite(*v) || !(*v > 0)) {
      r.fail(n, fmt::format("normal_map.{} = {}: must be a finite number > 0 ({})", k,
                            TableReader::written(*n),
                            density ? "texels of the map per scene unit"
                                    : "scene units per tile of the map"));
      continue;
    }
    (density ? s.texelDensity : s.tileSize) = *v;
  }
  double tiling = -1;
  if (const toml::node* n = t.get("tiling"); n && n->is_array()) {
    mdf::Vec3<double> tmp{1, 1, 0};
    const toml::array& a = *n->as_array();
    r.node("tiling");
    if (a.size() != 2 || !a[0].value<double>() || !a[1].value<double>()) {
      r.fail(n, fmt::format("normal_map.tiling = {}: expected a number or an array of 2 numbers",
                            TableReader::written(*n)));
    } else {
      tmp.x = *a[0].value<double>();
      tmp.y = *a[1].value<double>();
      if (!(tmp.x > 0 && tmp.y > 0 && tmp.x <= 1e4 && tmp.y <= 1e4))
        r.fail(n, fmt::format("normal_map.tiling = {}: must be in (0, 1e4]",
                              TableReader::written(*n)));
      s.tilingU = tmp.x;
      s.tilingV = tmp.y;
    }
  } else {
    r.number("tiling", tiling, 1e-4, 1e4);
    if (tiling > 0) s.tilingU = s.tilingV = tiling;
  }
}

// [normal_map.pits]: the generator's table (pitsTable()), its convention one with
// normal_map.convention, resolved once every key passed its own check.
void readPits(const toml::table& p, const toml::table& t, const std::string& convention,
              TableReader& r, Scene& s, const std::string& source,
              std::vector<Diagnostic>& errors) {
  RawTable raw = rawTable(p, "normal_map.pits", source, errors);
  refuseOldRadiusKeys(raw, source, errors);
  ScenePits pits;
  pits.table = {source, raw.line, raw.path};
  const size_t before = errors.size();
  pits.where = pitsTable().apply(pits.params, raw, source, &errors);
  for (const auto& [key, loc] : pits.where) pits.given.insert(key);
  if (const toml::node* c = t.get("convention")) {
    if (!pits.given.count("convention")) {
      pits.params.convention = convention;
      pits.given.insert("convention");
      pits.where["convention"] = {source, int(c->source().begin.line), "normal_map.convention"};
    } else if (pits.params.convention != convention) {
      r.fail(c, fmt::format("normal_map.convention = \"{}\" and normal_map.pits.convention = "
                            "\"{}\": give one convention",
                            convention, pits.params.convention));
    }
  }
  s.normalMapDirectX = pits.params.convention == "directx";
  // The rules between keys, once every key passed its own.
  if (errors.size() == before) {
    try {
      pits.resolve();
    } catch (const ParamConflict& e) {
      errors.push_back(pitsTable().sceneMessage(applyPreset(pits.params, pits.given), e, pits.where,
                                                pits.table));
    }
  }
  s.pits = pits;
}

// [normal_map]: a file or [normal_map.pits], its green convention and size.
void readNormalMap(const toml::table& t, Scene& s, const std::string& source,
                   const std::filesystem::path& baseDir, std::vector<Diagnostic>& errors) {
  TableReader r(t, "normal_map", source, errors, s.where);
  r.path("file", s.normalMapFile, baseDir, s.inputs);
  std::string convention = "opengl";
  r.string("convention", convention, {"opengl", "directx"});
  s.normalMapDirectX = convention == "directx";
  readPhysicalSize(t, r, s);
  if (const toml::table* p = r.subtable("pits")) readPits(*p, t, convention, r, s, source, errors);
  r.finish();
  if (!s.normalMapFile.empty() && s.pits)
    r.fail(&t, "normal_map: give file or [normal_map.pits], not both");
  else if (s.normalMapFile.empty() && !s.pits && !t.get("file"))
    r.fail(&t, "normal_map: give file or a [normal_map.pits] table");
}

// [outputs]: the paths `mdfbake bake` writes.
void readOutputs(const toml::table& t, Scene& s, const std::string& source,
                 std::vector<Diagnostic>& errors) {
  TableReader r(t, "outputs", source, errors, s.where);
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
                                                       {"moments_mips", &o.momentsMips},
                                                       {"gltf", &o.gltf},
                                                       {"shader", &o.shader}};
  for (const auto& [key, target] : keys) {
    if (const toml::node* n = r.node(key)) {
      if (r.string(key, *target) && target->empty())
        r.fail(n, fmt::format("outputs.{}: an empty path", key));
    }
  }
  r.finish();
  s.outputs = o;
}

}  // namespace

SceneError::SceneError(std::vector<Diagnostic> all)
    : render::InputError([&] {
        std::stable_sort(all.begin(), all.end(), [](const Diagnostic& a, const Diagnostic& b) {
          return a.loc.line < b.loc.line;
        });
        std::string text;
        for (size_t k = 0; k < all.size() && k < kMaxSceneErrors; ++k) {
          if (k) text += '\n';  // appended: GCC 12 -Wrestrict false positive on +
          text += all[k].str();
        }
        if (all.size() > kMaxSceneErrors)
          text += fmt::format("\n{}: {} more error{} ({} in all)", all[0].loc.file,
                              all.size() - kMaxSceneErrors,
                              all.size() - kMaxSceneErrors == 1 ? "" : "s", all.size());
        return text;
      }()),
      total(all.size()) {
  // The constructor's lambda sorted `all`: the diagnostics are in the order of what().
  all.resize(std::min(all.size(), kMaxSceneErrors));
  diagnostics = std::move(all);
}

Scene parseScene(std::string_view text, const std::string& sourceName,
                 const std::filesystem::path& baseDir, const StageTableChecks* checks) {
  toml::table root;
  try {
    root = toml::parse(text, sourceName);
  } catch (const toml::parse_error& e) {
    throw SceneError(std::vector<Diagnostic>{
        {{sourceName, int(e.source().begin.line), ""}, std::string(e.description())}});
  }
  std::vector<Diagnostic> errors;
  Scene s;
  s.name = sourceName;
  TableReader top(root, "", sourceName, errors, s.where);
  top.string("title", s.title);

  if (const toml::table* t = top.subtable("render")) readRender(*t, s, sourceName, errors);
  if (const toml::table* t = top.subtable("geometry"))
    readGeometry(*t, s, sourceName, baseDir, errors);
  if (const toml::table* t = top.subtable("camera")) readCamera(*t, s, sourceName, errors);
  if (const toml::array* lights = top.tableArray("light")) {
    for (const toml::node& n : *lights) {
      TableReader r(*n.as_table(), "light", sourceName, errors, s.where);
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
    if (s.lights.size() > 8)
      top.fail(lights, fmt::format("light: {} [[light]] tables: at most 8", s.lights.size()));
  }
  if (const toml::table* t = top.subtable("environment"))
    readEnvironment(*t, s, sourceName, baseDir, errors);
  if (const toml::table* t = top.subtable("material")) readMaterial(*t, s, sourceName, errors);
  if (const toml::array* vars = top.tableArray("variation")) {
    for (const toml::node& n : *vars) {
      TableReader r(*n.as_table(), "variation", sourceName, errors, s.where);
      SceneVariation v{"", s.ex, s.ey};
      r.string("label", v.label);
      r.number("ex", v.ex, 0, 1e8);
      r.number("ey", v.ey, 0, 1e8);
      r.finish();
      if (v.label.empty()) v.label = fmt::format("e_x = {}, e_y = {}", v.ex, v.ey);
      s.variations.push_back(v);
    }
  }
  if (const toml::table* t = top.subtable("normal_map"))
    readNormalMap(*t, s, sourceName, baseDir, errors);
  s.lut.ex = s.ex;
  s.lut.ey = s.ey;
  if (const toml::table* t = top.subtable("lut")) readLut(*t, s, sourceName, baseDir, errors);
  if (const toml::table* t = top.subtable("outputs")) readOutputs(*t, s, sourceName, errors);
  for (const char* stage : {"preview", "reference", "report", "export", "shader"})
    if (const toml::table* t = top.subtable(stage))
      s.stageTables[stage] = rawTable(*t, stage, sourceName, errors);
  if (checks)
    for (const auto& [name, raw] : s.stageTables)
      if (const auto it = checks->find(name); it != checks->end())
        it->second(raw, sourceName, errors);
  top.finish();
  if (!errors.empty()) throw SceneError(std::move(errors));
  return s;
}

Scene loadScene(const std::filesystem::path& path, const StageTableChecks* checks) {
  std::string text;
  try {
    text = render::readRegularFile(path, kMaxSceneBytes);
  } catch (const render::InputError& e) {
    throw SceneError(fmt::format("cannot read the scene file {}", e.what()));
  }
  return parseScene(text, path.string(), path.parent_path(), checks);
}

std::vector<Diagnostic> sceneWarnings(const Scene& s) {
  std::vector<Diagnostic> out;
  // Only what is rendered can be dark or miss its geometry.
  if (s.outputs && s.outputs->preview.empty() && s.outputs->costTable.empty() &&
      s.outputs->reference.empty() && s.outputs->report.empty())
    return out;
  const auto at = [&](const std::string& key, const std::string& otherwise = "") {
    auto it = s.where.find(key);
    if (it == s.where.end() && !otherwise.empty()) it = s.where.find(otherwise);
    return it != s.where.end() ? it->second : SourceLoc{s.name, 0, key};
  };
  // Light: a [[light]] of some radiance, or an environment of some intensity.
  const bool lit = std::any_of(s.lights.begin(), s.lights.end(),
                               [](const SceneLight& l) {
                                 return l.intensity > 0 && glm::length(l.color) > 0;
                               }) ||
                   (s.hasEnvironment() && s.environmentIntensity > 0);
  if (!lit) {
    const bool darkEnvironment = s.hasEnvironment();
    const SourceLoc loc = darkEnvironment    ? at("environment.intensity", "environment")
                          : s.lights.empty() ? SourceLoc{s.name, 0, "light"}
                                             : at("light.intensity", "light");
    out.push_back(
        {loc, loc.key + ": the scene lights nothing (" +
                  (s.lights.empty() ? std::string("no [[light]]")
                                    : std::string("every [[light]] of zero intensity or color")) +
                  ", " + (darkEnvironment ? "environment.intensity = 0" : "no [environment]") +
                  "): its renders are black; add a [[light]] or " +
                  (darkEnvironment ? "raise environment.intensity" : "an [environment]")});
  }
  // The camera: the shape's bounding sphere (about the origin, which the rotation keeps)
  // against the view cone through the image's corners. A mesh is not known here.
  if (s.cameraSet && s.meshFile.empty()) {
    const double bound = s.shape == "plane"   ? s.planeSize  // more than the half-diagonal
                         : s.shape == "torus" ? s.radius + s.minorRadius
                                              : s.radius;
    const glm::dvec3 toCentre = -s.cameraPosition;
    const double distance = glm::length(toCentre);
    const glm::dvec3 view = s.cameraTarget - s.cameraPosition;
    if (distance > bound && glm::length(view) > 0) {
      const double off =
          std::acos(std::clamp(glm::dot(glm::normalize(view), toCentre / distance), -1.0, 1.0));
      const double halfCone =
          std::atan(std::tan(s.fovDeg * std::numbers::pi / 360) * std::sqrt(2.0));
      if (off - std::asin(bound / distance) > halfCone) {
        const SourceLoc loc = at("camera.target", "camera");
        out.push_back({loc, fmt::format("{}: the camera sees nothing of the geometry (the {} "
                                        "of radius {} about the origin is {:.3g} degrees off the "
                                        "view axis, outside the {} degree field of view)",
                                        loc.key, s.shape, detail::toText(bound),
                                        off * 180 / std::numbers::pi, detail::toText(s.fovDeg))});
      }
    }
  }
  return out;
}

// --- built-in scenes -------------------------------------------------------------------

namespace {}  // namespace

SourceLoc Scene::at(const std::string& key) const {
  const auto it = where.find(key);
  return it != where.end() ? it->second : SourceLoc{name, 0, key};
}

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

void ScenePits::resolve() {
  resolved = resolvePits(params, given);
}

const ResolvedPits& resolveScenePits(const ScenePits& p) {
  return p.resolved;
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
