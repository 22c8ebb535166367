// The shader stage (bake/shader.h): render::shaderInclude for the scene's technique and
// material, written through render::AtomicFile.
#include "bake/shader.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "files/atomic_file.h"
#include "gl/shader_include.h"
#include "oiio/image_io.h"
#include "scene/lut_params.h"

namespace bake {

namespace {

// "lut-mdf" for the include of a LUT technique reads the table's layout: from the scene's
// file when it names one, else from [lut].
mdf::LutLayout lutLayoutOf(const scene::Scene& s, render::Technique t) {
  const bool warp = t == render::Technique::LutWarp;
  const fs::path& file = warp ? s.lutWarpFile : s.lutMdfFile;
  if (!file.empty()) {
    const render::FloatImage image = render::readImage(file);
    const auto m = image.attributes.find("mdfbake:deltaRes");
    const auto n = image.attributes.find("mdfbake:hRes");
    if (m == image.attributes.end() || n == image.attributes.end())
      throw InputError(file.string() + ": not a LUT of mdfbake lut (no mdfbake:deltaRes, hRes)");
    return {std::stoi(m->second), std::stoi(n->second)};
  }
  try {
    return scene::resolveLut(
               scene::lutParamsOf(s, warp ? mdf::LutContent::Warp : mdf::LutContent::Mdf))
        .layout;
  } catch (const scene::ParamError& e) {
    throw InputError(std::string("lut: ") + e.what());
  }
}

}  // namespace

// The techniques an include can hold: all but gouraud.
static std::string perPixelTechniques() {
  std::string known;
  for (render::Technique t : render::kAllTechniques)
    if (t != render::Technique::Gouraud)
      known += (known.empty() ? "" : ", ") + std::string(render::techniqueName(t));
  return known;
}

const scene::ParamTable<ShaderParams>& shaderTable() {
  static const auto table = [] {
    scene::ParamTable<ShaderParams> t("shader");
    t.text(
        "technique", &ShaderParams::technique, "a per-pixel technique: " + perPixelTechniques(),
        [](std::string_view name) {
          const auto k = render::parseTechnique(name);
          if (!name.empty() && (!k || *k == render::Technique::Gouraud))
            throw scene::ParamError("one of " + perPixelTechniques());
          return std::string(name);
        },
        "the technique of the include (empty: the scene's render.techniques, when it names one)");
    t.integer("lut_binding", &ShaderParams::lutBinding, 0, 31,
              "lut-mdf, lut-warp: the texture unit the include binds the LUT's sampler to");
    t.integer("moments_binding", &ShaderParams::momentsBinding, 0, 30,
              "the filtered form (render.filter = moments): the texture unit of the moments' "
              "RGBA texture, their sxy texture on the next");
    return t;
  }();
  return table;
}

std::vector<fs::path> outputsOf(const ShaderRequest& r) {
  if (r.output.empty()) return {};
  return {r.output};
}

std::string shaderTechnique(const ShaderRequest& r) {
  if (!r.params.technique.empty()) return r.params.technique;
  std::vector<std::string> perPixel;
  for (const std::string& t : r.scene.techniques)
    if (t != "gouraud") perPixel.push_back(t);
  if (perPixel.size() == 1) return perPixel[0];
  throw InputError(fmt::format(
      "shader.technique: the scene's render.techniques {}: set [shader] technique to one of {}",
      r.scene.techniques.empty()
          ? std::string("is empty (all techniques)")
          : fmt::format("names {} per-pixel techniques, not one", perPixel.size()),
      perPixelTechniques()));
}

bool shaderFiltered(const ShaderRequest& r) {
  const std::vector<std::string>& filters = r.scene.filters;
  const std::string technique = shaderTechnique(r);
  std::string filter = filters.size() == 1 ? filters[0] : "none";
  if (filters.size() > 1) {
    const auto& list = r.scene.techniques;
    const auto it = std::find(list.begin(), list.end(), technique);
    if (it != list.end() && size_t(it - list.begin()) < filters.size())
      filter = filters[size_t(it - list.begin())];
  }
  const auto t = render::parseTechnique(technique);
  return filter == "moments" && t && render::techniqueHasFilteredForm(*t);
}

void validate(const ShaderRequest& r) {
  if (r.output.extension() != ".glsl")
    throw InputError("shader " + r.output.string() + ": a GLSL include (.glsl)");
  checkOutputPath("shader", r.output);
  const std::string name = shaderTechnique(r);
  const auto t = render::parseTechnique(name);
  if (!t || *t == render::Technique::Gouraud)
    throw InputError("shader.technique " + name + ": gouraud shades per vertex and has no include");
  if (*t == render::Technique::LutWarp) {
    const auto v = mdf::parseVariant(r.scene.lut.variant);
    if (!v || (*v != mdf::Variant::Mdf && *v != mdf::Variant::MdfJacobian))
      throw InputError(
          "shader.technique lut-warp shades mdf or mdf-jacobian: set lut.variant to one of them");
  }
}

StageResult runShader(const ShaderRequest& r, Progress& progress) {
  validate(r);
  progress.step("assembling");
  const scene::Scene& s = r.scene;
  render::ShaderIncludeSpec spec;
  spec.technique = *render::parseTechnique(shaderTechnique(r));
  spec.ex = float(s.ex);
  spec.ey = float(s.ey);
  spec.f0 = glm::vec3(scene::sceneF0(s));
  spec.brushing = float(s.brushingDeg * std::numbers::pi / 180);
  spec.lutVariant = *mdf::parseVariant(s.lut.variant);
  if (spec.technique == render::Technique::LutMdf || spec.technique == render::Technique::LutWarp)
    spec.lutLayout = lutLayoutOf(s, spec.technique);
  spec.lutBinding = r.params.lutBinding;
  spec.filtered = shaderFiltered(r);
  spec.momentsBinding = r.params.momentsBinding;
  const std::string text = render::shaderInclude(spec);
  render::writeTextAtomically(r.output, text);
  progress.update(1);
  StageResult result;
  result.wrote = {r.output};
  result.summary = {{"command", "shader"},
                    {"output", r.output.string()},
                    {"technique", std::string(render::techniqueName(spec.technique))},
                    {"filter", spec.filtered ? "moments" : "none"},
                    {"bytes", text.size()}};
  return result;
}

}  // namespace bake
