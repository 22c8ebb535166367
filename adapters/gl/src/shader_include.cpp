// The GLSL of one technique (shader_include.h): the preview's pieces, and the include an
// engine takes, cut from the same pieces by resolving the preprocessor conditionals for
// the technique and keeping the declarations that mdfbakeSpecular() reaches.
#include "gl/shader_include.h"

#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "gl/shader_sources.h"
#include "mdf/aniso.h"

namespace render {

std::string_view variantFunctionName(mdf::Variant v) {
  switch (v) {
    case mdf::Variant::Aniso:
      return "anisoVariantMdf";
    case mdf::Variant::Nmap:
      return "nmapVariantMdf";
    case mdf::Variant::Frame:
      return "frameVariantMdf";
    case mdf::Variant::Mdf:
      return "mdfVariantMdf";
    case mdf::Variant::MdfJacobian:
      return "mdfJacobianVariantMdf";
    case mdf::Variant::Mobius:
      return "mobiusVariantMdf";
    case mdf::Variant::GltfAniso:
      return "gltfAnisoVariantMdf";
  }
  return "?";
}

std::vector<std::string> techniqueDefines(Technique t, mdf::Variant lutVariant,
                                          const mdf::LutLayout* lut) {
  std::vector<std::string> d;
  const auto variant = techniqueVariant(t, lutVariant);
  d.push_back(fmt::format("#define MDF_VARIANT {}", variant ? int(*variant) : 0));
  if (t == Technique::Gouraud) return d;
  d.push_back(fmt::format("#define MDF_VARIANT_FUNCTION {}", variantFunctionName(*variant)));
  if (t == Technique::LutMdf || t == Technique::LutWarp) {
    if (!lut)
      throw std::invalid_argument("techniqueDefines: a LUT technique needs the LUT's layout");
    const bool warp = t == Technique::LutWarp;
    d.push_back("#define MDF_HAS_LUT");
    if (warp) d.push_back("#define MDF_LUT_WARP");
    d.push_back(fmt::format("#define MDF_LUT_M {}", lut->deltaRes));
    d.push_back(fmt::format("#define MDF_LUT_N {}", lut->hRes));
    d.push_back(fmt::format("#define MDF_LUT_CHANNELS {}", warp ? 3 : 1));
    d.push_back(fmt::format("#define MDF_LUT_TYPE {}", warp ? "vec3" : "float"));
  }
  return d;
}

std::vector<ShaderPiece> techniqueShadingPieces(Technique t, const std::string& defines) {
  if (t == Technique::Gouraud)
    throw std::invalid_argument("gouraud shades per vertex: it has no per-pixel shading pieces");
  std::vector<ShaderPiece> p = {{"<defines>", defines},
                                {"mdf.glsl", std::string(shaderSource("mdf.glsl"))}};
  if (t == Technique::LutMdf || t == Technique::LutWarp)
    p.push_back({"lut.glsl", std::string(shaderSource("lut.glsl"))});
  p.push_back({"brdf.glsl", std::string(shaderSource("brdf.glsl"))});
  return p;
}

namespace {

bool isIdentStart(char c) {
  return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
}
bool isIdentChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

// The identifiers of `code`, in order (numbers and operators skipped).
std::vector<std::string> identifiers(std::string_view code) {
  std::vector<std::string> out;
  for (size_t k = 0; k < code.size();) {
    if (isIdentStart(code[k])) {
      size_t e = k;
      while (e < code.size() && isIdentChar(code[e])) ++e;
      out.emplace_back(code.substr(k, e - k));
      k = e;
    } else if (std::isdigit(static_cast<unsigned char>(code[k]))) {
      while (k < code.size() && (isIdentChar(code[k]) || code[k] == '.')) ++k;
    } else {
      ++k;
    }
  }
  return out;
}

// The #if expressions of shaders/: integers, macros, defined(X), ! && || == != < > <= >=
// and parentheses. An undefined macro is 0, as in C.
class Condition {
 public:
  Condition(std::string_view text, const std::map<std::string, std::string>& macros)
      : s_(text), macros_(macros) {}
  long eval() {
    const long v = orExpr();
    skip();
    if (k_ != s_.size())
      throw std::logic_error(fmt::format("shader include: cannot read #if {}", s_));
    return v;
  }

 private:
  void skip() {
    while (k_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[k_]))) ++k_;
  }
  bool eat(std::string_view op) {
    skip();
    if (s_.substr(k_, op.size()) != op) return false;
    k_ += op.size();
    return true;
  }
  long orExpr() {
    long v = andExpr();
    while (eat("||")) v = andExpr() || v;
    return v;
  }
  long andExpr() {
    long v = compare();
    while (eat("&&")) v = compare() && v;
    return v;
  }
  long compare() {
    const long a = unary();
    if (eat("==")) return a == unary();
    if (eat("!=")) return a != unary();
    if (eat("<=")) return a <= unary();
    if (eat(">=")) return a >= unary();
    if (eat("<")) return a < unary();
    if (eat(">")) return a > unary();
    return a;
  }
  long unary() {
    if (eat("!")) return !unary();
    if (eat("(")) {
      const long v = orExpr();
      if (!eat(")")) throw std::logic_error(fmt::format("shader include: unbalanced #if {}", s_));
      return v;
    }
    skip();
    const size_t start = k_;
    while (k_ < s_.size() && isIdentChar(s_[k_])) ++k_;
    const std::string word(s_.substr(start, k_ - start));
    if (word.empty()) throw std::logic_error(fmt::format("shader include: cannot read #if {}", s_));
    if (word == "defined") {
      const bool paren = eat("(");
      skip();
      const size_t a = k_;
      while (k_ < s_.size() && isIdentChar(s_[k_])) ++k_;
      const bool known = macros_.count(std::string(s_.substr(a, k_ - a))) > 0;
      if (paren && !eat(")"))
        throw std::logic_error(fmt::format("shader include: unbalanced #if {}", s_));
      return known;
    }
    if (std::isdigit(static_cast<unsigned char>(word[0]))) return std::stol(word);
    const auto it = macros_.find(word);
    if (it == macros_.end() || it->second.empty()) return 0;
    return Condition(it->second, macros_).eval();
  }

  std::string_view s_;
  const std::map<std::string, std::string>& macros_;
  size_t k_ = 0;
};

std::string trimmed(std::string_view s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

// The text with the #if/#ifdef/#ifndef/#elif/#else/#endif lines resolved and the lines of
// the branches not taken dropped; #define lines are kept (and recorded in `macros`).
std::string resolveConditionals(const std::string& text,
                                std::map<std::string, std::string>& macros) {
  struct Level {
    bool parent, active, taken;
  };
  std::vector<Level> stack;
  auto active = [&] { return stack.empty() || stack.back().active; };
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    const std::string t = trimmed(line);
    if (t.empty() || t[0] != '#') {
      if (active()) out += line + "\n";
      continue;
    }
    const std::string body = trimmed(std::string_view(t).substr(1));
    size_t w = 0;
    while (w < body.size() && isIdentChar(body[w])) ++w;
    const std::string directive = body.substr(0, w),
                      rest = trimmed(std::string_view(body).substr(w));
    if (directive == "if" || directive == "ifdef" || directive == "ifndef") {
      const bool parent = active();
      bool cond = false;
      if (parent) {
        if (directive == "if")
          cond = Condition(rest, macros).eval() != 0;
        else
          cond = (macros.count(rest) > 0) == (directive == "ifdef");
      }
      stack.push_back({parent, parent && cond, cond});
    } else if (directive == "elif" || directive == "else") {
      if (stack.empty()) throw std::logic_error("shader include: #" + directive + " without #if");
      Level& l = stack.back();
      const bool cond =
          !l.taken && l.parent && (directive == "else" || Condition(rest, macros).eval() != 0);
      l.active = l.parent && cond;
      l.taken = l.taken || cond;
    } else if (directive == "endif") {
      if (stack.empty()) throw std::logic_error("shader include: #endif without #if");
      stack.pop_back();
    } else if (active()) {
      if (directive == "define") {
        const std::vector<std::string> ids = identifiers(rest);
        if (!ids.empty()) macros[ids[0]] = trimmed(std::string_view(rest).substr(ids[0].size()));
      }
      out += line + "\n";
    }
  }
  if (!stack.empty()) throw std::logic_error("shader include: #if without #endif");
  return out;
}

// One top-level declaration: its text (with the comments before it), its code (the text
// without comments), the name it declares and the names it uses.
struct Decl {
  std::string text, code, name;
  std::vector<std::string> uses;
};

// The name a declaration's code declares: a macro, a struct, a function (the identifier
// before its parameter list) or a variable (the last identifier before = or ;).
std::string declaredName(const std::string& code) {
  const std::string c = trimmed(code);
  if (c.rfind("#define", 0) == 0) {
    const std::vector<std::string> ids = identifiers(std::string_view(c).substr(7));
    return ids.empty() ? "" : ids[0];
  }
  if (!c.empty() && c[0] == '#') return "";
  const std::vector<std::string> ids = identifiers(c);
  if (ids.size() >= 2 && ids[0] == "struct") return ids[1];
  const size_t end = c.find_first_of("(=;{");
  const std::vector<std::string> before = identifiers(std::string_view(c).substr(0, end));
  return before.empty() ? "" : before.back();
}

// Past the end of the line at k when the rest of it is blank or a // comment (which then
// belongs to the declaration before it); else k.
size_t endOfLine(const std::string& s, size_t k) {
  size_t e = k;
  while (e < s.size() && (s[e] == ' ' || s[e] == '\t')) ++e;
  if (e + 1 < s.size() && s[e] == '/' && s[e + 1] == '/') e = s.find('\n', e);
  if (e == std::string::npos) return s.size();
  return e < s.size() && s[e] == '\n' ? e + 1 : k;
}

// The text without the comment block that opens it, when a blank line follows that block
// (a file's header, which speaks of the file, not of the declaration after it).
std::string withoutHeader(const std::string& text) {
  size_t k = 0, lastBlank = std::string::npos;
  while (k < text.size()) {
    const size_t e = text.find('\n', k);
    const std::string line =
        trimmed(std::string_view(text).substr(k, (e == std::string::npos ? text.size() : e) - k));
    if (line.empty())
      lastBlank = e == std::string::npos ? text.size() : e + 1;
    else if (line.rfind("//", 0) != 0)
      break;
    if (e == std::string::npos) break;
    k = e + 1;
  }
  return lastBlank == std::string::npos ? text : text.substr(lastBlank);
}

std::vector<Decl> splitDeclarations(const std::string& s) {
  std::vector<Decl> out;
  size_t start = 0;
  int depth = 0, paren = 0;
  std::string code;
  bool lineStart = true;
  auto finish = [&](size_t end) {
    Decl d;
    d.text = s.substr(start, end - start);
    d.code = code;
    d.name = declaredName(code);
    for (std::string& id : identifiers(code))
      if (id != d.name) d.uses.push_back(std::move(id));
    out.push_back(std::move(d));
    start = end;
    code.clear();
  };
  for (size_t k = 0; k < s.size();) {
    const char c = s[k];
    if (c == '/' && k + 1 < s.size() && s[k + 1] == '/') {
      while (k < s.size() && s[k] != '\n') ++k;
      continue;
    }
    if (c == '/' && k + 1 < s.size() && s[k + 1] == '*') {
      const size_t e = s.find("*/", k + 2);
      k = e == std::string::npos ? s.size() : e + 2;
      continue;
    }
    if (c == '#' && lineStart && depth == 0) {  // a preprocessor line of its own
      size_t e = s.find('\n', k);
      e = e == std::string::npos ? s.size() : e + 1;
      code += s.substr(k, e - k);
      finish(e);
      k = e;
      lineStart = true;
      continue;
    }
    if (c == '\n')
      lineStart = true;
    else if (!std::isspace(static_cast<unsigned char>(c)))
      lineStart = false;
    code += c;
    ++k;
    if (c == '(') ++paren;
    if (c == ')') --paren;
    if (c == '{') ++depth;
    if (c == '}' && --depth == 0) {
      size_t e = k;
      while (e < s.size() && (s[e] == ' ' || s[e] == '\t')) ++e;
      if (e < s.size() && s[e] == ';') code += ';', k = e + 1;
      k = endOfLine(s, k);
      finish(k);
      lineStart = true;
    } else if (c == ';' && depth == 0 && paren == 0) {
      k = endOfLine(s, k);
      finish(k);
      lineStart = true;
    }
  }
  return out;
}

// A float as a GLSL literal that reads back to the same float.
std::string glslFloat(float v) {
  std::string s = fmt::format("{:.9g}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

std::string shaderInclude(const ShaderIncludeSpec& spec) {
  const Technique t = spec.technique;
  if (t == Technique::Gouraud)
    throw std::invalid_argument("gouraud shades per vertex: it has no shader include");
  const bool lut = t == Technique::LutMdf || t == Technique::LutWarp;
  const bool warp = t == Technique::LutWarp;
  if (spec.filtered && !techniqueHasFilteredForm(t))
    throw std::invalid_argument(
        fmt::format("technique {} has no filtered form (MATH.md section 16)", techniqueName(t)));
  std::string defs;
  for (const std::string& line : techniqueDefines(t, spec.lutVariant, &spec.lutLayout))
    defs += line + "\n";
  if (spec.filtered) defs += "#define MDF_FILTERED\n#define MDF_SHADER_INCLUDE\n";
  const std::string root = spec.filtered ? "mdfbakeSpecularFiltered" : "mdfbakeSpecular";
  // Piece by piece (the macros carry over), each piece's header comment dropped.
  std::map<std::string, std::string> macros;
  std::vector<Decl> decls;
  for (const ShaderPiece& p : techniqueShadingPieces(t, defs)) {
    std::vector<Decl> own = splitDeclarations(resolveConditionals(p.text, macros));
    if (!own.empty()) own.front().text = withoutHeader(own.front().text);
    decls.insert(decls.end(), own.begin(), own.end());
  }

  // The declarations the root reaches.
  std::map<std::string, std::vector<size_t>> byName;
  for (size_t k = 0; k < decls.size(); ++k)
    if (!decls[k].name.empty()) byName[decls[k].name].push_back(k);
  std::set<size_t> keep;
  std::vector<std::string> todo = {root};
  std::set<std::string> seen(todo.begin(), todo.end());
  while (!todo.empty()) {
    const std::string name = todo.back();
    todo.pop_back();
    const auto it = byName.find(name);
    if (it == byName.end()) continue;
    for (size_t k : it->second) {
      keep.insert(k);
      for (const std::string& u : decls[k].uses)
        if (seen.insert(u).second) todo.push_back(u);
    }
  }

  // The preview's uniforms, as the scene's constants.
  const mdf::Lobe<float> lobe{spec.ex, spec.ey};
  const std::map<std::string, std::string> constants = {
      {"uLobe", fmt::format("const vec2 uLobe = vec2({}, {});  // (e_x, e_y)\n", glslFloat(spec.ex),
                            glslFloat(spec.ey))},
      {"uLogNorm",
       fmt::format("const float uLogNorm = {};  // log sqrt((e_x + 1)(e_y + 1)) / (2 pi)\n",
                   glslFloat(mdf::logNormalization(lobe)))},
      {"uF0", fmt::format("const vec3 uF0 = vec3({}, {}, {});  // linear RGB F0\n",
                          glslFloat(spec.f0.x), glslFloat(spec.f0.y), glslFloat(spec.f0.z))},
      {"uBaseLobe", fmt::format("const vec2 uBaseLobe = vec2({}, {});  // (e_x, e_y)\n",
                                glslFloat(spec.ex), glslFloat(spec.ey))},
      {"uBaseLogNorm",
       fmt::format("const float uBaseLogNorm = {};  // log sqrt((e_x + 1)(e_y + 1)) / (2 pi)\n",
                   glslFloat(mdf::logNormalization(lobe)))},
      {"uMoments",
       fmt::format("layout(binding = {}) uniform sampler2D uMoments;\n", spec.momentsBinding)},
      {"uMomentsXy", fmt::format("layout(binding = {}) uniform sampler2D uMomentsXy;\n",
                                 spec.momentsBinding + 1)},
      {"uLut", fmt::format("layout(binding = {}) uniform sampler2D uLut;\n", spec.lutBinding)}};

  const std::string name(techniqueName(t));
  std::string out = fmt::format(
      "// mdfbake shader include: technique {} (GLSL 4.50 core or later; put it after the\n"
      "// #version line). It declares no inputs or outputs.\n"
      "//\n"
      "//   vec3 f = mdfbakeSpecular(n, l, v);\n"
      "//\n"
      "// n: the unit shading normal (the normal map's), l and v: unit vectors towards the light\n"
      "// and the eye, all three in the material's tangent frame: x along e_x, the tangent "
      "(dP/du)\n"
      "// turned by kMdfbakeBrushing = (cos, sin) counter-clockwise towards the bitangent; z the\n"
      "// surface normal. f: the specular BRDF f_s in linear RGB, 0 below n's horizon; a light\n"
      "// adds f * radiance * max(dot(n, l), 0).\n"
      "// Material: e_x = {}, e_y = {}, F0 = ({}, {}, {}).\n",
      name, glslFloat(spec.ex), glslFloat(spec.ey), glslFloat(spec.f0.x), glslFloat(spec.f0.y),
      glslFloat(spec.f0.z));
  if (spec.filtered)
    out += fmt::format(
        "//\n"
        "// The filtered form (MATH.md section 16), in place of mdfbakeSpecular:\n"
        "//\n"
        "//   vec3 n;\n"
        "//   vec3 f = mdfbakeSpecularFiltered(st, l, v, n);\n"
        "//\n"
        "// st: the normal map's texture coordinates (uv times the map's tiling), read at\n"
        "// (st.x, -st.y): image row 0 at texel row 0, REPEAT. n receives the footprint's\n"
        "// normal; a light adds f * radiance * max(dot(n, l), 0). It samples the slope\n"
        "// moments of the map (slopes s = (n.x, n.y) / n.z in tangent space, y towards +v)\n"
        "// with every mip level, as [outputs] moments_mips (`mdfbake export --moments-mips`)\n"
        "// writes them (MATH.md 10.5's filter), LINEAR_MIPMAP_LINEAR:\n"
        "//   uMoments, texture unit {}: RGBA float (RGBA16F or RGBA32F) = E[sx], E[sy],\n"
        "//     E[sx^2], E[sy^2] (the EXR's channels R, G, B, A)\n"
        "//   uMomentsXy, texture unit {}: R float (R16F or R32F) = E[sx sy] (the EXR's\n"
        "//     channel sxy)\n",
        spec.momentsBinding, spec.momentsBinding + 1);
  if (lut)
    out += fmt::format(
        "// The table: the {} LUT of `mdfbake lut` (docs/lut-format.md, layout v1: {} x {} tiles "
        "of\n"
        "// {} x {} texels, {} channel{}, variant {}), as a {} texture of {} x {} texels, row 0 "
        "of\n"
        "// the EXR at texel row 0, NEAREST filtering (the shader interpolates), bound to texture\n"
        "// unit {} (uLut).\n",
        warp ? "warp" : "mdf", spec.lutLayout.deltaRes, spec.lutLayout.deltaRes,
        spec.lutLayout.hRes, spec.lutLayout.hRes, warp ? 3 : 1, warp ? "s" : "",
        mdf::variantName(spec.lutVariant), warp ? "GL_RGB32F" : "GL_R32F", spec.lutLayout.side(),
        spec.lutLayout.side(), spec.lutBinding);
  out += fmt::format("\nconst vec2 kMdfbakeBrushing = vec2({}, {});\n",
                     glslFloat(std::cos(spec.brushing)), glslFloat(std::sin(spec.brushing)));
  for (size_t k : keep) {
    const Decl& d = decls[k];
    const auto c = constants.find(d.name);
    if (c != constants.end() && d.code.find("uniform") != std::string::npos) {
      out += "\n" + c->second;
      continue;
    }
    out += d.text;
  }
  return out;
}

}  // namespace render
