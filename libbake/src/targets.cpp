// The export's engine targets (targets.h): file sets and channel packing.
#include "targets.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "scene/params.h"

namespace bake {

namespace {

struct TargetSpec {
  const char* name;
  std::vector<const char*> maps;  // "gltf" is the .gltf file, the others PNG textures
};

const std::vector<TargetSpec>& specs() {
  static const std::vector<TargetSpec> s = {
      {"gltf", {"gltf", "normal", "orm", "anisotropy"}},
      {"unreal", {"normal", "orm", "anisotropy", "tangent"}},
      {"unity-urp", {"normal", "metallic_smoothness"}},
      {"unity-hdrp", {"normal", "mask", "anisotropy", "tangent"}},
      {"godot", {"normal", "orm", "flowmap"}},
  };
  return s;
}

// An axis direction (d and -d are one) on the half circle about 0, so that neighbouring
// texels of a brushed map do not filter to a direction of zero length.
void axis(double angle, float& x, float& y) {
  angle -= std::numbers::pi * std::round(angle / std::numbers::pi);
  x = float(std::cos(angle));
  y = float(std::sin(angle));
}

float encode(double v) {
  return float(0.5 * (v + 1));
}

// Engines with an anisotropy input (MATH.md section 10.7): Unreal's and HDRP's
// α_t = α (1 + a), α_b = α (1 - a); Godot's Burley aspect, α_t = α / k, α_b = α k with
// k = sqrt(1 - 0.9 a).
void kullaConty(double lo, double hi, double& alpha, double& a) {
  alpha = 0.5 * (lo + hi);
  a = alpha > 0 ? (hi - lo) / (hi + lo) : 0;
}
void burley(double lo, double hi, double& alpha, double& a) {
  alpha = std::sqrt(lo * hi);
  a = hi > 0 ? std::min(1.0, (1 - lo / hi) / 0.9) : 0;
}

}  // namespace

const std::vector<std::string>& targetNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const TargetSpec& s : specs()) n.push_back(s.name);
    return n;
  }();
  return names;
}

std::string parseTargets(std::string_view text) {
  std::vector<std::string> out;
  std::string item;
  const auto flush = [&] {
    while (!item.empty() && item.back() == ' ') item.pop_back();
    const size_t first = item.find_first_not_of(' ');
    item = first == std::string::npos ? "" : item.substr(first);
    if (item.empty()) return;
    if (std::find(targetNames().begin(), targetNames().end(), item) == targetNames().end())
      throw scene::ParamError(
          fmt::format("unknown target \"{}\" (known: {})", item, fmt::join(targetNames(), ", ")));
    if (std::find(out.begin(), out.end(), item) == out.end()) out.push_back(item);
    item.clear();
  };
  for (char c : text) {
    if (c == ',' || c == '\n')
      flush();
    else
      item += c;
  }
  flush();
  return fmt::format("{}", fmt::join(out, ","));
}

std::vector<std::string> targetList(const std::string& canonical) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at < canonical.size()) {
    const size_t comma = std::min(canonical.find(',', at), canonical.size());
    out.push_back(canonical.substr(at, comma - at));
    at = comma + 1;
  }
  return out;
}

std::string targetPatternProblem(const std::string& pattern) {
  if (pattern.find("{map}") == std::string::npos)
    return "must hold {map} (each target writes several files)";
  std::string rest = pattern;
  for (const char* p : {"{target}", "{scene}", "{map}"})
    for (size_t at; (at = rest.find(p)) != std::string::npos;) rest.erase(at, std::strlen(p));
  if (rest.find('{') != std::string::npos || rest.find('}') != std::string::npos)
    return "takes {target}, {scene} and {map} only";
  if (fs::path(pattern).is_absolute()) return "must be relative to the output directory";
  return "";
}

std::vector<TargetFile> targetFiles(const std::string& targets, const std::string& pattern,
                                    const fs::path& dir, const std::string& scene) {
  std::vector<TargetFile> out;
  for (const std::string& t : targetList(targets))
    for (const TargetSpec& s : specs()) {
      if (t != s.name) continue;
      for (const char* map : s.maps) {
        std::string name = pattern;
        const std::pair<const char*, std::string> subs[] = {
            {"{target}", t}, {"{scene}", scene}, {"{map}", map}};
        for (const auto& [key, value] : subs)
          for (size_t at; (at = name.find(key)) != std::string::npos;)
            name.replace(at, std::strlen(key), value);
        name += std::string_view(map) == "gltf" ? ".gltf" : ".png";
        out.push_back({t, map, dir / name});
      }
    }
  return out;
}

std::string targetContent(const TargetFile& f) {
  // The OpenGL normal of gltf, unity-urp, unity-hdrp and godot; unreal's and unity-hdrp's
  // anisotropy (both Kulla and Conty's, MATH.md 10.7).
  if (f.map == "normal") return f.target == "unreal" ? "normal:directx" : "normal:opengl";
  if (f.map == "anisotropy" && (f.target == "unreal" || f.target == "unity-hdrp"))
    return "anisotropy:kulla-conty";
  std::string label = f.target;  // appended: GCC 12 -Wrestrict false positive on +
  label += ':';
  label += f.map;
  return label;
}

TargetLobe targetLobe(const std::string& target) {
  return target == "gltf"        ? TargetLobe::Gltf
         : target == "godot"     ? TargetLobe::Burley
         : target == "unity-urp" ? TargetLobe::Isotropic
                                 : TargetLobe::KullaConty;
}

void targetLobeOf(TargetLobe model, double lo, double hi, double& alpha, double& a) {
  switch (model) {
    case TargetLobe::Gltf:
      alpha = lo;
      a = lo < 1 ? std::sqrt(std::max(0.0, (hi - lo) / (1 - lo))) : 0;  // the strength
      break;
    case TargetLobe::Burley:
      burley(lo, hi, alpha, a);
      break;
    case TargetLobe::Isotropic:
      alpha = std::sqrt(0.5 * (lo * lo + hi * hi));  // equal total slope variance
      a = 0;
      break;
    case TargetLobe::KullaConty:
      kullaConty(lo, hi, alpha, a);
      break;
  }
}

EngineTexels engineTexels(int width, int height, const std::vector<float>& unitNormals,
                          const std::vector<float>& gltf) {
  EngineTexels t;
  t.width = width;
  t.height = height;
  t.normal = unitNormals;
  const size_t texels = size_t(width) * size_t(height);
  t.alphaLo.resize(texels);
  t.alphaHi.resize(texels);
  t.direction.resize(texels);
  t.occlusion.assign(texels, 1.0f);
  for (size_t k = 0; k < texels; ++k) {
    // MATH.md section 10.2: roughness = sqrt(α_lo), α_hi = mix(α_lo, 1, strength²).
    const float* g = &gltf[4 * k];
    const double lo = double(g[0]) * g[0], s = g[1];
    t.alphaLo[k] = float(lo);
    t.alphaHi[k] = float(lo + (1 - lo) * s * s);
    t.direction[k] = float(std::atan2(double(g[3]), double(g[2])));
  }
  return t;
}

render::FloatImage targetImage(const TargetFile& f, const EngineTexels& t, double rotation,
                               std::map<std::string, std::string> attributes) {
  render::FloatImage img;
  packTargetImage(f, t, rotation, std::move(attributes), img);
  return img;
}

void packTargetImage(const TargetFile& f, const EngineTexels& t, double rotation,
                     std::map<std::string, std::string> attributes, render::FloatImage& img) {
  const size_t texels = size_t(t.width) * size_t(t.height);
  const bool directx = f.target == "unreal";
  const std::string& map = f.map;
  img.width = t.width;
  img.height = t.height;
  img.channels = (map == "metallic_smoothness" || map == "mask" || map == "flowmap") ? 4 : 3;
  img.pixels.resize(texels * size_t(img.channels));
  std::string encoding;
  // The roughness the target's roughness channel holds, and its anisotropy (MATH.md 10.7),
  // or their fit (section 17.6); what the file packs. Both decided once, the texels packed
  // a row at a time in parallel.
  const TargetLobe model = targetLobe(f.target);
  const std::vector<float>& fitted = t.fitted[size_t(model)];
  const auto lobe = [&](size_t k, double& alpha, double& a) {
    if (fitted.empty()) return targetLobeOf(model, t.alphaLo[k], t.alphaHi[k], alpha, a);
    alpha = double(fitted[2 * k]) * fitted[2 * k];
    a = fitted[2 * k + 1];
  };
  const bool fittedAxis = model == TargetLobe::Gltf && !t.gltfDirection.empty();
  enum class Pack { Normal, Orm, Mask, GltfAnisotropy, Anisotropy, Tangent, Flowmap };
  const Pack pack = map == "normal"                                 ? Pack::Normal
                    : map == "orm"                                  ? Pack::Orm
                    : map == "metallic_smoothness" || map == "mask" ? Pack::Mask
                    : map == "anisotropy" && f.target == "gltf"     ? Pack::GltfAnisotropy
                    : map == "anisotropy"                           ? Pack::Anisotropy
                    : map == "flowmap"                              ? Pack::Flowmap
                                                                    : Pack::Tangent;
  const float sy = directx ? -1.0f : 1.0f;
  tbb::parallel_for(0, t.height, [&](int row) {
    const size_t k0 = size_t(row) * size_t(t.width), k1 = k0 + size_t(t.width);
    for (size_t k = k0; k < k1; ++k) {
      float* p = &img.pixels[k * size_t(img.channels)];
      double alpha = 0, a = 0;
      if (pack != Pack::Normal) lobe(k, alpha, a);
      const float rough = float(std::sqrt(alpha)), occ = t.occlusion[k];
      // The rough axis, from one call for every map that holds it (so that two maps agree
      // to the bit).
      float x = 0, y = 0;
      if (pack == Pack::GltfAnisotropy || pack == Pack::Tangent || pack == Pack::Flowmap)
        axis(t.direction[k] - (pack == Pack::GltfAnisotropy ? rotation : 0), x, y);
      if (pack == Pack::GltfAnisotropy && fittedAxis) {
        x = t.gltfDirection[2 * k];
        y = t.gltfDirection[2 * k + 1];
      }
      switch (pack) {
        case Pack::Normal:
          p[0] = encode(t.normal[3 * k]);
          p[1] = encode(sy * t.normal[3 * k + 1]);
          p[2] = encode(t.normal[3 * k + 2]);
          break;
        case Pack::Orm:
          p[0] = occ;
          p[1] = rough;
          p[2] = 1;
          break;
        case Pack::Mask:
          p[0] = 1;
          p[1] = occ;
          p[2] = 0;
          p[3] = 1 - rough;
          break;
        case Pack::GltfAnisotropy:
          p[0] = encode(x);
          p[1] = encode(y);
          p[2] = float(a);
          break;
        case Pack::Anisotropy:
          p[0] = p[1] = p[2] = float(a);
          break;
        case Pack::Tangent:
          p[0] = encode(x);
          p[1] = encode(sy * y);
          p[2] = 0.5f;
          break;
        case Pack::Flowmap:
          p[0] = encode(x);
          p[1] = encode(y);
          p[2] = 0;
          p[3] = float(a);
          break;
      }
    }
  });
  const char* green = directx ? "DirectX (green down)" : "OpenGL (green up)";
  if (map == "normal")
    encoding = fmt::format("RGB = (n + 1) / 2, n the unit normal, tangent space, {}", green);
  else if (map == "orm")
    encoding = fmt::format("R = occlusion, G = roughness ({}), B = metallic = 1",
                           f.target == "gltf"
                               ? "sqrt of GGX alpha across the anisotropy direction, MATH.md 10.2"
                               : "sqrt of the engine's base GGX alpha, MATH.md 10.7");
  else if (map == "metallic_smoothness")
    encoding =
        "R = metallic = 1, G = occlusion, B = 0, A = smoothness = 1 - roughness (the isotropic "
        "equivalent: equal total slope variance, MATH.md 10.7)";
  else if (map == "mask")
    encoding =
        "R = metallic = 1, G = occlusion, B = detail mask = 0, A = smoothness = 1 - roughness "
        "(sqrt of the base GGX alpha, MATH.md 10.7)";
  else if (map == "anisotropy" && f.target == "gltf")
    encoding = fmt::format(
        "KHR_materials_anisotropy: RG = (d + 1) / 2, d the rougher axis turned by {} radians "
        "(minus anisotropyRotation), B = strength; OpenGL (+v up)",
        scene::detail::toText(-rotation));
  else if (map == "anisotropy")
    encoding = "RGB = anisotropy in [0, 1]: rougher along the tangent map's axis (MATH.md 10.7)";
  else if (map == "tangent")
    encoding = fmt::format(
        "RGB = (d + 1) / 2, d = (cos, sin, 0) the rougher axis in tangent space (no material "
        "rotation), {}",
        green);
  else
    encoding =
        "RG = (d + 1) / 2, d the rougher axis in tangent space (no material rotation), OpenGL "
        "(green up); B = 0; A = anisotropy in [0, 1] (MATH.md 10.7)";
  attributes["mdfbake:map"] = targetContent(f);
  attributes["mdfbake:encoding"] = encoding;
  if (img.channels == 4) attributes.insert_or_assign("oiio:UnassociatedAlpha", std::string("1"));
  img.attributes = std::move(attributes);
}

}  // namespace bake
