// The report's references (report.h): each a pair of OpenEXR files, radiance and the
// variance of its pixel mean, named by the hash of its key (referenceCacheKey) in the
// report's directory. A pair whose mdfbake:key and size match is read; else the scene is
// traced and the pair added to an output set, the radiance last (its presence marks a
// whole pair), in place when the set commits.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bake/report.h"
#include "reference/reference.h"
#include "report/scene_reference.h"

namespace bake {

struct ReferenceFiles {
  render::FloatImage radiance, variance;
  std::filesystem::path path, variancePath;
  double seconds = 0;   // of the trace; 0 when read
  bool cached = false;  // read from the files, not traced
};

// The pair at `path` and `variancePath` when both carry mdfbake:key `key` (hash) and are
// `size` pixels square; else nothing, and `why` (when not null) says why not. `given`: the
// user named the files, and one that is missing, not a regular file or unreadable
// (truncated) throws InputError instead.
std::optional<ReferenceFiles> readReference(const std::filesystem::path& path,
                                            const std::filesystem::path& variancePath,
                                            const std::string& key, int size,
                                            std::string* why = nullptr, bool given = false);

// The reference given by the request (ReportRequest::referenceExr, its variance beside it
// unless named) when its key is the report's (reportReference); else nothing, and a note
// on `progress` says why. Throws InputError for files that cannot be read.
std::optional<ReferenceFiles> readGivenReference(const ReportRequest& request, Progress& progress);

// The pair a reference of `spp` samples and `seed` is cached as in `dir`:
// reference[-shading]-<hash of its key>.exr and its .variance.exr.
std::pair<std::filesystem::path, std::filesystem::path> referenceCachePaths(
    const Scene& scene, const ReportParams& params, const std::filesystem::path& dir, int spp,
    uint64_t seed, bool shadingOnly);

// The convergence's references, (spp, seed) each: at spp/16 and spp/4 where at least 1,
// seeds after the full one's (report.cpp, convergence).
std::vector<std::pair<int, uint64_t>> convergenceReferences(const ReportParams& params);

// The reference files a report traces into its directory when none is cached: the full
// one unless the request gives one, the shading-only one of a scene with pits, the
// convergence's unless no_convergence; each pair variance first.
std::vector<std::filesystem::path> tracedReferencesOf(const ReportRequest& request);

class ReferenceCache {
 public:
  // The scene as traced (`traced`, from `scene`) at params.size and params.cells; the
  // files in `dir`, those traced added to `set`. Tracing shows as step "tracing" on
  // `progress`.
  ReferenceCache(const Scene& scene, const TracedScene& traced, const ReportParams& params,
                 const std::filesystem::path& dir, render::OutputSet& set, Progress& progress);

  // The reference at `spp` and `seed`, read or traced. shadingOnly: the pits' analytic
  // normals on the smooth shape, no shadow rays (ReportData::referenceShadingOnly).
  // Throws Interrupted when the trace is cancelled.
  ReferenceFiles obtain(int spp, uint64_t seed, bool shadingOnly = false);

  // The files traced and added to the set so far, each pair variance first.
  const std::vector<std::filesystem::path>& wrote() const { return wrote_; }

 private:
  ReferenceFiles trace(const std::string& key, int spp, uint64_t seed, bool shadingOnly,
                       ReferenceFiles f);

  const Scene& scene_;
  const TracedScene& traced_;
  const ReportParams& params_;
  std::filesystem::path dir_;
  render::OutputSet& set_;
  Progress& progress_;
  // The ray scenes, each built once, when a trace of its kind is first needed.
  std::unique_ptr<render::RayScene> rays_, flatRays_;
  std::vector<std::filesystem::path> wrote_;
};

}  // namespace bake
