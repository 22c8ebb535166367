// The placement of the surface's pits (bake/surface.h placePits).
#include "bake/surface.h"

#include <atomic>

#include "cgal/periodic_lloyd.h"

namespace bake {

std::vector<scratch::Pit> placePits(const scene::ResolvedPits& rp, Progress& progress,
                                    scratch::GenerateReport* report) {
  std::atomic<bool> stop{false};
  const auto update = [&](double f) {
    if (!progress.update(f)) stop = true;
    return !stop.load();
  };
  progress.step("placing");
  scene::ResolvedPits placing = rp;
  placing.generate.progress = update;
  const int iterations = int(rp.params.relaxIterations);
  placing.generate.relax = [&, iterations](std::vector<scratch::Vec2>& centres) {
    std::vector<render::TorusPoint> points(centres.size());
    for (size_t i = 0; i < centres.size(); ++i) points[i] = {centres[i].x, centres[i].y};
    render::relaxPeriodicLloyd(points, iterations, update);
    if (stop) throw scratch::Cancelled();
    for (size_t i = 0; i < centres.size(); ++i) centres[i] = {points[i][0], points[i][1]};
  };
  std::vector<scratch::Pit> pits;
  try {
    pits = scratch::generatePits(placing.distribution, placing.generate, report);
  } catch (const std::invalid_argument& e) {  // more than 10000000 pits for the coverage
    throw InputError(scene::pitsTable().flagMessage(
        rp.params, scene::ParamConflict(rp.generate.coverage ? "coverage" : "", e.what())));
  } catch (const scratch::Cancelled&) {
    throw Interrupted();
  }
  if (stop || !progress.update(1)) throw Interrupted();
  return pits;
}

}  // namespace bake
