#include "report/reference_cache.h"

#include <fmt/format.h>

#include <unistd.h>

#include <tuple>
#include <utility>

#include "files/input_file.h"
#include "oiio/image_io.h"
#include "stage_util.h"

namespace bake {

std::optional<ReferenceFiles> readReference(const fs::path& path, const fs::path& variancePath,
                                            const std::string& key, int size, std::string* why,
                                            bool given) {
  auto fail = [&](std::string w) -> std::optional<ReferenceFiles> {
    if (why) *why = std::move(w);
    return std::nullopt;
  };
  if (!given && (!fs::exists(path) || !fs::exists(variancePath))) return fail("no such file");
  try {
    if (given)  // files the user named: missing, special or unreadable is bad input
      for (const fs::path& f : {path, variancePath}) ::close(render::openRegularFile(f));
    render::FloatImage a = render::readImage(path), v = render::readImage(variancePath);
    const auto it = a.attributes.find("mdfbake:key");
    const auto iv = v.attributes.find("mdfbake:key");
    if (it == a.attributes.end() || iv == v.attributes.end()) return fail("it has no mdfbake:key");
    if (it->second != key || iv->second != key)
      return fail(
          fmt::format("its parameters differ (spp {}, seed {}, cells {}, {}x{})",
                      a.attributes.count("mdfbake:spp") ? a.attributes.at("mdfbake:spp") : "?",
                      a.attributes.count("mdfbake:seed") ? a.attributes.at("mdfbake:seed") : "?",
                      a.attributes.count("mdfbake:cells") ? a.attributes.at("mdfbake:cells") : "?",
                      a.width, a.height));
    if (a.width != size || a.height != size || v.width != size || v.height != size)
      return fail(fmt::format("its size is {}x{}", a.width, a.height));
    ReferenceFiles f;
    f.radiance = std::move(a);
    f.variance = std::move(v);
    f.path = path;
    f.variancePath = variancePath;
    f.cached = true;
    return f;
  } catch (const render::InputError& e) {
    if (given) throw InputError(std::string("--reference ") + e.what());
    return fail(e.what());
  } catch (const std::exception& e) {
    return fail(e.what());
  }
}

std::optional<ReferenceFiles> readGivenReference(const ReportRequest& rq, Progress& progress) {
  fs::path variance = rq.referenceVariance;
  if (variance.empty()) {
    variance = rq.referenceExr;
    variance.replace_extension();
    variance = variance.string() + ".variance.exr";
  }
  const std::string key = referenceKey(rq.scene, reportReference(rq.params));
  std::string why;
  std::optional<ReferenceFiles> given =
      readReference(rq.referenceExr, variance, key, rq.params.size, &why, true);
  if (!given)
    progress.note(fmt::format("reference {} not used: {}; tracing the report's own",
                              rq.referenceExr.string(), why));
  return given;
}

ReferenceCache::ReferenceCache(const Scene& scene, const TracedScene& traced,
                               const ReportParams& params, const fs::path& dir,
                               render::OutputSet& set, Progress& progress)
    : scene_(scene), traced_(traced), params_(params), dir_(dir), set_(set), progress_(progress) {}

namespace {

std::string cacheKey(const Scene& scene, const ReportParams& params, int spp, uint64_t seed,
                     bool shadingOnly) {
  return referenceCacheKey(scene, params.size, spp, seed, params.cells) +
         (shadingOnly ? "shading-only;" : "");
}

}  // namespace

std::pair<fs::path, fs::path> referenceCachePaths(const Scene& scene, const ReportParams& params,
                                                  const fs::path& dir, int spp, uint64_t seed,
                                                  bool shadingOnly) {
  const std::string stem = (shadingOnly ? "reference-shading-" : "reference-") +
                           hashHex(cacheKey(scene, params, spp, seed, shadingOnly));
  return {dir / (stem + ".exr"), dir / (stem + ".variance.exr")};
}

std::vector<std::pair<int, uint64_t>> convergenceReferences(const ReportParams& p) {
  std::vector<std::pair<int, uint64_t>> out;
  uint64_t k = 1;
  for (int div : {16, 4})
    if (const int spp = p.spp / div; spp >= 1) out.emplace_back(spp, p.seed + k++);
  return out;
}

std::vector<fs::path> tracedReferencesOf(const ReportRequest& rq) {
  const ReportParams& p = rq.params;
  std::vector<std::tuple<int, uint64_t, bool>> wanted;
  if (rq.referenceExr.empty()) wanted.emplace_back(p.spp, p.seed, false);
  if (rq.scene.pits) wanted.emplace_back(p.spp, p.seed, true);
  if (!p.noConvergence)
    for (const auto& [spp, seed] : convergenceReferences(p)) wanted.emplace_back(spp, seed, false);
  std::vector<fs::path> out;
  for (const auto& [spp, seed, shadingOnly] : wanted) {
    const auto [path, variance] = referenceCachePaths(rq.scene, p, rq.dir, spp, seed, shadingOnly);
    out.push_back(variance);
    out.push_back(path);
  }
  return out;
}

ReferenceFiles ReferenceCache::obtain(int spp, uint64_t seed, bool shadingOnly) {
  const std::string key = cacheKey(scene_, params_, spp, seed, shadingOnly);
  const auto [path, variance] = referenceCachePaths(scene_, params_, dir_, spp, seed, shadingOnly);
  if (auto cached = readReference(path, variance, hashHex(key), params_.size)) return *cached;
  ReferenceFiles f;
  f.path = path;
  f.variancePath = variance;
  return trace(key, spp, seed, shadingOnly, std::move(f));
}

ReferenceFiles ReferenceCache::trace(const std::string& key, int spp, uint64_t seed,
                                     bool shadingOnly, ReferenceFiles f) {
  render::ReferenceSettings st;
  st.width = st.height = params_.size;
  st.spp = spp;
  st.seed = seed;
  progress_.step(fmt::format("tracing {} spp{}", spp, shadingOnly ? ", shading only" : ""));
  st.progress = [this](double x) { return progress_.update(x); };
  ReferenceRun run;
  run.cells = referenceCells(traced_.scene);
  render::ReferenceScene flat;
  if (shadingOnly) {
    flat = render::shadingOnlyScene(traced_.scene);
    st.shadows = false;
    run.cells = 1;
  }
  std::unique_ptr<render::RayScene>& built = shadingOnly ? flatRays_ : rays_;
  if (!built) built = render::buildReferenceRays(shadingOnly ? flat : traced_.scene);
  run.embreeBytes = built->memoryBytes();
  run.image = render::renderReference(shadingOnly ? flat : traced_.scene, *built, st);
  if (run.image.cancelled) throw Interrupted();
  if (run.image.stats.nonFiniteSamples > 0)
    progress_.note(fmt::format("warning: {} reference samples were not finite (a bug)",
                               run.image.stats.nonFiniteSamples));
  auto attrs = referenceAttributes(scene_, traced_, run, spp, seed, !shadingOnly, key);
  if (shadingOnly)
    attrs["mdfbake:content"] =
        "shading only: the pits' analytic normals on the smooth surface, no shadow rays";
  run.image.radiance.attributes = attrs;
  run.image.variance.attributes = attrs;
  run.image.variance.attributes["mdfbake:content"] = "variance of the pixel mean";
  render::writeImage(set_, f.variancePath, run.image.variance);
  render::writeImage(set_, f.path, run.image.radiance);  // last: its presence marks a whole pair
  wrote_.push_back(f.variancePath);
  wrote_.push_back(f.path);
  f.radiance = std::move(run.image.radiance);
  f.variance = std::move(run.image.variance);
  f.seconds = run.image.stats.seconds;
  return f;
}

}  // namespace bake
