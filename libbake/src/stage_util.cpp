#include "stage_util.h"

#include <fmt/format.h>
#include <unistd.h>

#include "files/atomic_file.h"

namespace bake {

std::string num(double v) {
  return fmt::format("{}", v);
}

void checkTraceable(const Scene& s) {
  if (!s.meshFile.empty())
    throw InputError(fmt::format(
        "{}: the reference traces planes, spheres and tori, not a mesh (set geometry.shape = "
        "\"plane\", \"sphere\" or \"torus\" in place of geometry.mesh)",
        s.at("geometry.mesh").stated()));
  if (!s.normalMapFile.empty())
    throw InputError(fmt::format(
        "{}: normal_map.file: the reference traces the analytic field of [normal_map.pits], not "
        "a normal map; give the pits instead",
        s.name));
}

std::string sceneLabel(const Scene& s) {
  const fs::path p(s.name);
  return p.has_extension() ? p.filename().string() : s.name;
}

void advance(Progress& progress, double fraction) {
  if (!progress.update(fraction)) throw Interrupted();
}

void commitOutputs(render::OutputSet& set) {
  try {
    set.commit();
  } catch (const render::CommitInterrupted&) {
    throw Interrupted();
  }
}

}  // namespace bake
