// The pits stages' placement (pits_place.h).
#include "pits_place.h"

#include <atomic>

#include "cgal/periodic_lloyd.h"

namespace bake {

std::vector<scratch::Pit> placeStagePits(const scene::ResolvedPits& rp, Progress& progress,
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
    pits = scene::placePits(placing, report);
  } catch (const scratch::Cancelled&) {
    throw Interrupted();
  } catch (const scene::ParamConflict& e) {
    throw InputError(scene::pitsTable().flagMessage(rp.params, e));
  }
  if (stop || !progress.update(1)) throw Interrupted();
  return pits;
}

}  // namespace bake
