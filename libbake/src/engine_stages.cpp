// The stages a scene's [outputs] asks for, each a call of its typed stage function
// (bake/pits.h, lut.h, preview.h, reference.h, report.h) with the request the scene
// gives. A stage's key holds its table's parameters and the share of the scene that
// reaches it directly: what reaches it through another stage's output is that stage's key.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>

#include "bake/engine.h"
#include "bake/export.h"
#include "bake/lut.h"
#include "bake/overrides.h"
#include "bake/pits.h"
#include "bake/preview.h"
#include "bake/reference.h"
#include "bake/report.h"
#include "bake/shader.h"
#include "bake/surface.h"
#include "meshio/mesh_file.h"

namespace bake {

namespace {

// The scene's text without [outputs] and without the tables named in `drop`: the part of
// the scene a stage's key holds. Re-serialised, so that comments, spacing and key order
// do not matter.
std::string sceneText(const BakeJob& job, const std::vector<std::string_view>& drop) {
  toml::table t;
  if (job.sceneFile.empty()) {
    t = toml::parse(scene::builtinSceneText("default"));
  } else {
    std::ifstream in(job.sceneFile, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    t = toml::parse(ss.str(), job.sceneFile.string());
  }
  t.erase("outputs");
  for (std::string_view d : drop) {
    const auto dot = d.find('.');
    if (dot == std::string_view::npos) {
      t.erase(d);
    } else if (toml::table* sub = t[d.substr(0, dot)].as_table()) {
      sub->erase(d.substr(dot + 1));
    }
  }
  std::ostringstream ss;
  ss << t;
  return ss.str();
}

std::string join(const std::set<std::string>& s) {
  std::string out;
  for (const auto& e : s) out += (out.empty() ? "" : ",") + e;
  return out;
}

bool uses(const std::vector<std::string>& techniques, const char* t) {
  return std::find(techniques.begin(), techniques.end(), t) != techniques.end();
}

// One [outputs] key, its value as the scene gives it and the path it resolves to.
struct NamedOutput {
  const char* key;
  std::string value;
  fs::path path;
};

// A stage's validate() names a bad output as its command does ("-o PATH: why"); in a
// bake the same problem is named by the scene's line and [outputs] key.
template <class Request>
void validateForScene(const BakeJob& job, const Request& r, const std::vector<NamedOutput>& named) {
  try {
    validate(r);
  } catch (const InputError& e) {
    const std::string m = e.what();
    std::vector<NamedOutput> longestFirst = named;  // "a.png" must not match "a.png.exr"
    std::stable_sort(longestFirst.begin(), longestFirst.end(), [](const auto& a, const auto& b) {
      return a.path.native().size() > b.path.native().size();
    });
    for (const NamedOutput& n : longestFirst) {
      const std::string p = n.path.string();
      const size_t at = p.empty() ? std::string::npos : m.find(p);
      if (at == std::string::npos) continue;
      throw InputError(fmt::format("{}:{}: outputs.{} = \"{}\"{}", job.source,
                                   job.scene.at(std::string("outputs.") + n.key).line, n.key,
                                   n.value, m.substr(at + p.size())));
    }
    throw InputError(job.source + ": " + m);
  }
}

}  // namespace

// What one stage hands the stages after it: the one surface and how many stages draw
// it, the mesh's input files, and the paths a later stage reads.
struct StageLinks {
  std::shared_ptr<SurfaceSource> surface;  // bake/surface.h
  int drawers = 0;                         // stages that draw it: held whole when more than one
  // geometry.mesh and the buffers its glTF names by URI, listed (and the URIs checked)
  // when the first stage that reads the mesh asks.
  std::optional<std::vector<fs::path>> meshInputs;
  fs::path normalMap;     // the pits stage's, which the preview reads
  GltfMapPaths gltfMaps;  // the export's, which gltf-aniso reads
  fs::path lutMdf, lutWarp;
  fs::path referenceExr, referenceVariance;  // the reference stage's, which the report may use
  ReferenceParams referenceParams;
};

fs::path Bake::rel(const fs::path& p) const {
  return p.lexically_relative(job_.dir);
}

std::vector<fs::path> Bake::relAll(const std::vector<fs::path>& ps) const {
  std::vector<fs::path> out;
  for (const auto& p : ps) out.push_back(rel(p));
  return out;
}

int Bake::line(const std::string& key) const {
  return job_.scene.at("outputs." + key).line;
}

// geometry.mesh and its buffers, inputs of every stage that reads the mesh, so that a
// changed .bin reruns them.
void Bake::addMeshInputs(StageLinks& links, std::vector<fs::path>& inputs) const {
  const scene::Scene& s = job_.scene;
  if (s.meshFile.empty()) return;
  if (!links.meshInputs) {
    links.meshInputs.emplace(1, s.meshFile);
    try {
      for (const fs::path& b : render::meshFileBuffers(s.meshFile)) links.meshInputs->push_back(b);
    } catch (const render::MeshFileError& e) {
      throw InputError(fmt::format("{}: {}", s.at("geometry.mesh").stated(), e.what()));
    }
  }
  for (const fs::path& p : *links.meshInputs) inputs.push_back(rel(p));
}

// pits: the normal map (and height, ids, moments) from [normal_map.pits].
void Bake::addPitsStage(StageLinks& links) {
  const BakeJob& job = job_;
  const scene::SceneOutputs& o = job.outputs;
  const scene::Scene& s = job.scene;
  if (!o.normalMap.empty() || !o.heightMap.empty() || !o.ids.empty() || !o.moments.empty()) {
    const char* key = !o.normalMap.empty()   ? "normal_map"
                      : !o.heightMap.empty() ? "height_map"
                      : !o.ids.empty()       ? "ids"
                                             : "moments";
    if (!s.pits)
      throw InputError(fmt::format(
          "{}:{}: outputs.{}: the scene has no [normal_map.pits] table to generate it from",
          job.source, line(key), key));
    if (o.normalMap.empty())
      throw InputError(fmt::format("{}:{}: outputs.{} needs outputs.normal_map as well", job.source,
                                   line(key), key));
    PitsRequest r;
    r.pits = s.pits->resolved;
    r.surface = links.surface;
    r.normalMap = links.normalMap = checkedOutput("normal_map", o.normalMap, "pits");
    if (!o.heightMap.empty()) r.height = checkedOutput("height_map", o.heightMap, "pits");
    if (!o.ids.empty()) r.ids = checkedOutput("ids", o.ids, "pits");
    if (!o.moments.empty()) r.moments = checkedOutput("moments", o.moments, "pits");
    validateForScene(job, r,
                     {{"normal_map", o.normalMap, r.normalMap},
                      {"height_map", o.heightMap, r.height},
                      {"ids", o.ids, r.ids},
                      {"moments", o.moments, r.moments}});
    if (links.surface) links.surface->need(channelsOf(r));
    ++links.drawers;
    plan_.add({"pits",
               scene::pitsTable().key(s.pits->params) + "given=" + join(s.pits->given) + "\n",
               {},
               relAll(outputsOf(r)),
               [r](Progress& p) { return runPits(r, p); }});
  }
}

// export: engine-ready files from the surface of [normal_map.pits] (bake/export.h).
void Bake::addExportStage(StageLinks& links) {
  const BakeJob& job = job_;
  const scene::SceneOutputs& o = job.outputs;
  const scene::Scene& s = job.scene;
  struct Key {
    const char* key;
    const std::string* value;
    fs::path ExportRequest::*member;
  };
  const Key keys[] = {{"roughness_map", &o.roughnessMap, &ExportRequest::roughnessMap},
                      {"anisotropy_map", &o.anisotropyMap, &ExportRequest::anisotropyMap},
                      {"exponents", &o.exponents, &ExportRequest::exponents},
                      {"normal_ktx2", &o.normalKtx2, &ExportRequest::normalKtx2},
                      {"normal_mips", &o.normalMips, &ExportRequest::normalMips},
                      {"moments_mips", &o.momentsMips, &ExportRequest::momentsMips},
                      {"gltf", &o.gltf, &ExportRequest::gltf}};
  const char* first = nullptr;
  for (const Key& k : keys)
    if (!k.value->empty() && !first) first = k.key;
  // [export] target: the engines' file sets, into the output directory.
  const ExportParams exportParams = stageParams(exportTable(), s);
  if (!first && !exportParams.target.empty()) first = "dir";
  if (first) {
    if (!s.pits && s.normalMapFile.empty())
      throw InputError(
          fmt::format("{}:{}: outputs.{}: the scene has no surface to export: give "
                      "[normal_map.pits] or a [normal_map] file",
                      job.source, line(first), first));
    ExportRequest r;
    r.scene = s;
    r.params = exportParams;
    r.targetDir = job.dir;
    for (const Key& k : keys) {
      if (k.value->empty()) continue;
      const std::string problem = exportPathProblem(k.key, *k.value);
      if (!problem.empty())
        throw InputError(fmt::format("{}:{}: outputs.{} = \"{}\": {}", job.source, line(k.key),
                                     k.key, *k.value, problem));
      r.*k.member = checkedOutput(k.key, *k.value, "export");
    }
    for (const fs::path& p : implicitOutputsOf(r)) checkedImplicitOutput(p, "export");
    for (const TargetOutput& t : targetFilesOf(r)) checkedImplicitOutput(t.path, "export");
    validate(r);
    r.surface = links.surface;
    if (links.surface) links.surface->need(exportChannels(r));
    ++links.drawers;
    links.gltfMaps = gltfMapsOf(r);
    std::vector<fs::path> inputs;
    if (!s.pits) inputs.push_back(rel(s.normalMapFile));  // the surface's texels
    if (!r.gltf.empty() || r.params.target.find("gltf") != std::string::npos)
      addMeshInputs(links, inputs);  // the glTF carries geometry.mesh
    plan_.add({"export", exportKey(r), inputs, relAll(outputsOf(r)),
               [r](Progress& p) { return runExport(r, p); }});
  }
}

// lut and lut-warp: the tables of the material (mdf) and of the warp.
void Bake::addLutStages(StageLinks& links) {
  const BakeJob& job = job_;
  const scene::SceneOutputs& o = job.outputs;
  const scene::Scene& s = job.scene;
  const auto addLut = [&](const char* id, const char* key, const std::string& path,
                          mdf::LutContent content) {
    LutRequest r{scene::lutParamsOf(s, content), checkedOutput(key, path, id)};
    validateForScene(job, r, {{key, path, r.output}});
    plan_.add({id, scene::lutTable().key(r.params), {}, relAll(outputsOf(r)), [r](Progress& p) {
                 return runLut(r, p);
               }});
    return r.output;
  };
  if (!o.lut.empty()) links.lutMdf = addLut("lut", "lut", o.lut, mdf::LutContent::Mdf);
  if (!o.lutWarp.empty())
    links.lutWarp = addLut("lut-warp", "lut_warp", o.lutWarp, mdf::LutContent::Warp);
}

// preview: the contact sheet, the per-technique images beside it, the cost table.
void Bake::addPreviewStage(StageLinks& links) {
  const BakeJob& job = job_;
  const scene::SceneOutputs& o = job.outputs;
  const scene::Scene& s = job.scene;
  if (!o.preview.empty() || !o.costTable.empty()) {
    if (o.preview.empty())
      throw InputError(
          fmt::format("{}:{}: outputs.cost_table comes with the preview: give outputs.preview too",
                      job.source, line("cost_table")));
    PreviewRequest r;
    r.scene = s;
    r.params = stageParams(previewTable(), s);
    r.sheet = checkedOutput("preview", o.preview, "preview");
    if (!o.costTable.empty()) {
      r.costTable = checkedOutput("cost_table", o.costTable, "preview");
      outputs_.back().deterministic = false;  // frame times
    }
    const std::vector<std::string> techniques = previewTechniques(r);
    std::vector<fs::path> inputs;
    const bool pitsFromStage = !links.normalMap.empty();
    if (pitsFromStage) {
      r.normalMap = links.normalMap;
      inputs.push_back(rel(links.normalMap));
    } else if (!s.normalMapFile.empty()) {
      inputs.push_back(rel(s.normalMapFile));
    } else if (s.pits) {
      r.surface = links.surface;
      ++links.drawers;
    }
    const bool lutMdfUsed = uses(techniques, "lut-mdf"), lutWarpUsed = uses(techniques, "lut-warp");
    if (lutMdfUsed && !links.lutMdf.empty()) {
      r.lutMdf = links.lutMdf;
      inputs.push_back(rel(links.lutMdf));
    } else if (lutMdfUsed && !s.lutMdfFile.empty()) {
      inputs.push_back(rel(s.lutMdfFile));
    }
    if (lutWarpUsed && !links.lutWarp.empty()) {
      r.lutWarp = links.lutWarp;
      inputs.push_back(rel(links.lutWarp));
    } else if (lutWarpUsed && !s.lutWarpFile.empty()) {
      inputs.push_back(rel(s.lutWarpFile));
    }
    // gltf-aniso shades what an engine loading the glTF shows: the export's maps.
    if (uses(techniques, "gltf-aniso") && !links.gltfMaps.roughness.empty() &&
        !links.gltfMaps.anisotropy.empty()) {
      r.roughnessMap = links.gltfMaps.roughness;
      r.anisotropyMap = links.gltfMaps.anisotropy;
      inputs.push_back(rel(r.roughnessMap));
      inputs.push_back(rel(r.anisotropyMap));
    }
    if (!s.environmentFile.empty()) inputs.push_back(rel(s.environmentFile));
    addMeshInputs(links, inputs);
    // [lut] reaches the preview only when it bakes a table in place from it.
    const bool lutInPlace = (lutMdfUsed && r.lutMdf.empty() && s.lutMdfFile.empty()) ||
                            (lutWarpUsed && r.lutWarp.empty() && s.lutWarpFile.empty());
    std::vector<std::string_view> drop = {"reference", "report", "preview"};
    if (pitsFromStage) drop.push_back("normal_map.pits");
    if (!lutInPlace) drop.push_back("lut");
    for (const fs::path& p : outputsOf(r))
      if (p != r.sheet && p != r.costTable) checkedImplicitOutput(p, "preview");
    const std::string params = "preview\n" + previewTable().key(r.params) +
                               "cost_table=" + (r.costTable.empty() ? "no" : "yes") + "\n" +
                               sceneText(job, drop);
    validateForScene(job, r,
                     {{"preview", o.preview, r.sheet}, {"cost_table", o.costTable, r.costTable}});
    // The filtered techniques read the surface's sub-texel moments (MATH.md 16), drawn with
    // its normals; beside the pits stage's file too.
    const std::vector<mdf::Filter> filters = previewFilters(r);
    if (links.surface && s.pits &&
        std::count(filters.begin(), filters.end(), mdf::Filter::Moments) > 0) {
      SurfaceChannels moments;
      moments.moments = true;
      links.surface->need(moments);
      if (pitsFromStage) {
        r.surface = links.surface;
        ++links.drawers;
      }
    }
    plan_.add({"preview", params, inputs, relAll(outputsOf(r)),
               [r](Progress& p) { return runPreview(r, p); }});
  }
}

// reference: the ray-traced ground truth of the scene's real micro-geometry.
void Bake::addReferenceStage(StageLinks& links) {
  const BakeJob& job = job_;
  const scene::SceneOutputs& o = job.outputs;
  const scene::Scene& s = job.scene;
  if (!o.reference.empty()) {
    ReferenceRequest r{s,
                       stageParams(referenceTable(), s),
                       checkedOutput("reference", o.reference, "reference"),
                       {},
                       links.surface};
    r.variance = variancePath(r);
    checkedImplicitOutput(r.variance, "reference");
    validateForScene(
        job, r, {{"reference", o.reference, r.output}, {"reference", o.reference, r.variance}});
    std::vector<fs::path> inputs;
    if (!s.environmentFile.empty()) inputs.push_back(rel(s.environmentFile));
    plan_.add({"reference",
               "reference\n" + referenceTable().key(r.params) +
                   sceneText(job, {"preview", "report", "lut"}),
               inputs, relAll(outputsOf(r)), [r](Progress& p) { return runReference(r, p); }});
    links.referenceExr = r.output;
    links.referenceVariance = r.variance;
    links.referenceParams = r.params;
  }
}

// shader: the GLSL include of one technique, with the material as constants.
void Bake::addShaderStage() {
  const BakeJob& job = job_;
  const scene::SceneOutputs& o = job.outputs;
  const scene::Scene& s = job.scene;
  if (!o.shader.empty()) {
    ShaderRequest r{s, stageParams(shaderTable(), s), checkedOutput("shader", o.shader, "shader")};
    validate(r);
    const std::string technique = shaderTechnique(r);
    std::vector<fs::path> inputs;  // a LUT file read for its layout
    if (technique == "lut-mdf" && !s.lutMdfFile.empty()) inputs.push_back(rel(s.lutMdfFile));
    if (technique == "lut-warp" && !s.lutWarpFile.empty()) inputs.push_back(rel(s.lutWarpFile));
    plan_.add({"shader",
               "shader\ntechnique=" + technique + "\n" + shaderTable().key(r.params) +
                   sceneText(job, {"preview", "reference", "report", "normal_map", "environment"}),
               inputs, relAll(outputsOf(r)), [r](Progress& p) { return runShader(r, p); }});
  }
}

// report: every technique against the reference, into its own directory; the
void Bake::addReportStage(StageLinks& links) {
  const BakeJob& job = job_;
  const scene::SceneOutputs& o = job.outputs;
  const scene::Scene& s = job.scene;
  // reference stage's output is used when its key is the report's (bake/report.h).
  if (!o.report.empty()) {
    ReportRequest r;
    r.scene = s;
    r.params = stageParams(reportTable(), s);
    r.dir = checkedOutput("report", o.report, "report");
    outputs_.back().directory = true;
    r.surface = links.surface;
    if (s.pits) ++links.drawers;
    if (s.pits && links.surface && r.params.filter != "none") {
      SurfaceChannels moments;  // the filtered rows' (MATH.md 16)
      moments.moments = true;
      links.surface->need(moments);
    }
    std::vector<fs::path> inputs;
    // One reference per scene and parameters: the reference stage's, when it traced what
    // the report needs (bake::reportReference); else the report traces its own.
    if (!links.referenceExr.empty() && referenceTable().key(reportReference(r.params)) ==
                                           referenceTable().key(links.referenceParams)) {
      r.referenceExr = links.referenceExr;
      r.referenceVariance = links.referenceVariance;
      inputs.push_back(rel(links.referenceExr));
      inputs.push_back(rel(links.referenceVariance));
    }
    if (!s.environmentFile.empty()) inputs.push_back(rel(s.environmentFile));
    addMeshInputs(links, inputs);
    validateForScene(job, r, {{"report", o.report, r.dir}});
    const std::vector<fs::path> outs = outputsOf(r);
    const std::vector<fs::path> timed = timedOutputsOf(r);
    for (const fs::path& p : outs) {
      checkedImplicitOutput(p, "report");
      outputs_.back().deterministic = std::find(timed.begin(), timed.end(), p) == timed.end();
    }
    plan_.add({"report",
               "report\n" + reportTable().key(r.params) + sceneText(job, {"preview", "reference"}),
               inputs, relAll(outs), [r](Progress& p) { return runReport(r, p); }});
  }
}

void Bake::addStages() {
  const scene::Scene& s = job_.scene;
  StageLinks links;
  // The one surface of [normal_map.pits] or the [normal_map] file, drawn by the first
  // stage that needs it (bake/surface.h); a scene whose pits do not resolve leaves it to
  // the stages to say so.
  if (s.pits) try {
      links.surface =
          std::make_shared<SurfaceSource>(scene::resolveScenePits(*s.pits), SurfaceChannels{});
    } catch (const std::exception&) {
    }
  else if (!s.normalMapFile.empty())
    links.surface = std::make_shared<SurfaceSource>(s.normalMapFile, s.normalMapDirectX);
  // In the order their outputs feed each other: pits before the preview, the export
  // before gltf-aniso, the reference before the report.
  addPitsStage(links);
  addExportStage(links);
  addLutStages(links);
  addPreviewStage(links);
  addReferenceStage(links);
  addShaderStage();
  addReportStage(links);
  if (links.surface) links.surface->keepWhole(links.drawers > 1);
}

}  // namespace bake
