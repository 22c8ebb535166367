// The reference stage (bake/reference.h).
#include "bake/reference.h"

#include "bake/overrides.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "stage_util.h"

#ifdef MDF_HAVE_EMBREE
#include "files/atomic_file.h"
#include "oiio/image_io.h"
#include "reference/reference.h"
#include "report/scene_reference.h"
#endif

namespace bake {

namespace {

Scene tracedScene(const ReferenceRequest& rq) {
  Scene s = rq.scene;
  if (rq.params.size) s.size = rq.params.size;
  return s;
}

}  // namespace

fs::path variancePath(const ReferenceRequest& rq) {
  if (!rq.variance.empty()) return rq.variance;
  fs::path p = rq.output;
  p.replace_extension();
  return p.string() + ".variance.exr";
}

std::vector<fs::path> outputsOf(const ReferenceRequest& rq) {
  return {rq.output, variancePath(rq)};
}

void validate(const ReferenceRequest& rq) {
  if (rq.output.empty()) throw InputError("-o/--output: give the EXR file to write");
  if (rq.output.extension() != ".exr")
    throw InputError("-o " + rq.output.string() + ": the reference is written as OpenEXR (.exr)");
  const fs::path variance = variancePath(rq);
  if (variance.extension() != ".exr")
    throw InputError("--variance " + variance.string() +
                     ": the variance is written as OpenEXR (.exr)");
  if (variance.lexically_normal() == rq.output.lexically_normal())
    throw InputError("--variance " + variance.string() + ": the same file as -o");
  checkOutputPath("-o", rq.output);
  checkOutputPath("--variance", variance);
  checkTraceable(rq.scene);
}

std::string referenceKey(const Scene& scene, const ReferenceParams& p) {
#ifdef MDF_HAVE_EMBREE
  return hashHex(
      referenceCacheKey(scene, p.size ? p.size : scene.size, p.spp, p.seed, p.cells, !p.noShadows));
#else
  (void)scene;
  (void)p;
  return "";
#endif
}

#ifndef MDF_HAVE_EMBREE
Scene loadReferenceScene(const std::string& file, const std::string& name) {
  return file.empty() ? scene::builtinScene(name.empty() ? "default" : name)
                      : scene::loadScene(file, &stageTableChecks());
}
StageResult runReference(const ReferenceRequest&, Progress&) {
  throw std::runtime_error(
      "built without Embree: reconfigure with -DMDF_WITH_EMBREE=ON (Debian package "
      "libembree-dev)");
}
#else

StageResult runReference(const ReferenceRequest& rq, Progress& progress) {
  validate(rq);
  const Scene scene = tracedScene(rq);
  const ReferenceParams& p = rq.params;
  progress.step("geometry");  // named while the micro-geometry is built (no fraction)
  const SceneAssets assets = loadSceneAssets(scene, {false, true}, rq.surface.get());
  const TracedScene traced = referenceScene(scene, assets, {p.cells});
  const int cells = referenceCells(traced.scene);
  const double vertices = referenceVertices(traced.scene);
  // Vertices (12 bytes) plus Embree's grid BVH (measured: about 20 bytes a vertex more).
  checkMemory(fmt::format("cells {}", cells),
              vertices * 40.0 + double(scene.size) * scene.size * 3 * 4 * 4);

  render::ReferenceSettings st;
  st.width = st.height = scene.size;
  st.spp = p.spp;
  st.seed = p.seed;
  st.shadows = !p.noShadows;
  st.progress = [&](double f) { return progress.update(f); };
  progress.step("tracing");
  ReferenceRun run = runReferenceRender(traced, st);
  render::ReferenceImage& image = run.image;
  if (image.cancelled) throw Interrupted();

  const std::string key = referenceCacheKey(scene, scene.size, p.spp, p.seed, p.cells, st.shadows);
  const auto attributes = referenceAttributes(scene, traced, run, p.spp, p.seed, st.shadows, key);
  image.radiance.attributes = attributes;
  image.variance.attributes = attributes;
  image.variance.attributes["mdfbake:content"] = "variance of the pixel mean";
  const fs::path variance = variancePath(rq);
  // The pair goes into place together, after both are written.
  progress.step("writing");
  render::OutputSet set;
  render::writeImage(set, variance, image.variance);
  advance(progress, 0.5);
  render::writeImage(set, rq.output, image.radiance);
  advance(progress, 1);
  commitOutputs(set);

  StageResult result;
  result.wrote = {rq.output, variance};
  if (!scene.environmentFile.empty()) result.read.push_back(scene.environmentFile);
  if (image.stats.nonFiniteSamples > 0)
    progress.note(fmt::format("warning: {} samples were not finite and counted as 0 (a bug)",
                              image.stats.nonFiniteSamples));
  const double raysPerSecond = double(image.stats.rays()) / std::max(image.stats.seconds, 1e-9);
  nlohmann::json& s = result.summary;
  s["scene"] = scene.name;
  s["output"] = rq.output.string();
  s["variance"] = variance.string();
  s["width"] = scene.size;
  s["height"] = scene.size;
  s["spp"] = p.spp;
  s["seed"] = p.seed;
  s["cells"] = cells;
  s["key"] = hashHex(key);
  s["embreeBytes"] = run.embreeBytes;
  s["buildSeconds"] = run.buildSeconds;
  s["renderSeconds"] = image.stats.seconds;
  s["rays"] = image.stats.rays();
  s["raysPerSecond"] = raysPerSecond;
  s["nonFiniteSamples"] = image.stats.nonFiniteSamples;
  return result;
}

#endif  // MDF_HAVE_EMBREE

}  // namespace bake
