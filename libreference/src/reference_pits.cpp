// Binned point queries of a scratch::PitField (reference_pits.h). The winner rule is
// PitField::at's: the deepest pit, ties to the lower index (bins list pits in index order).
#include "reference/reference_pits.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace render {

namespace {

struct BinnedPits {
  std::shared_ptr<const scratch::PitField> field;
  int side = 1;
  std::vector<uint32_t> start;  // CSR: bin b holds pits[start[b] .. start[b + 1])
  std::vector<uint32_t> pits;

  explicit BinnedPits(std::shared_ptr<const scratch::PitField> f, double perBin)
      : field(std::move(f)) {
    const auto& shapes = field->shapes();
    side = int(std::clamp(std::ceil(std::sqrt(double(shapes.size()) / std::max(perBin, 0.01))), 1.0,
                          1024.0));
    const size_t bins = size_t(side) * side;
    // The bins a pit's footprint box meets, periodically; each pit at most once per bin.
    auto forEachBin = [&](const scratch::PitShape& p, auto&& fn) {
      const int x0 = int(std::floor((p.centre.x - p.halfExtent.x) * side));
      const int x1 = int(std::floor((p.centre.x + p.halfExtent.x) * side));
      const int y0 = int(std::floor((p.centre.y - p.halfExtent.y) * side));
      const int y1 = int(std::floor((p.centre.y + p.halfExtent.y) * side));
      for (int y = y0; y <= std::min(y1, y0 + side - 1); ++y)
        for (int x = x0; x <= std::min(x1, x0 + side - 1); ++x)
          fn(size_t(wrap(y)) * side + size_t(wrap(x)));
    };
    std::vector<uint32_t> count(bins + 1, 0);
    for (const auto& p : shapes) forEachBin(p, [&](size_t b) { ++count[b + 1]; });
    for (size_t b = 0; b < bins; ++b) count[b + 1] += count[b];
    start = count;
    pits.resize(count[bins]);
    std::vector<uint32_t> fill(count.begin(), count.end() - 1);
    for (size_t i = 0; i < shapes.size(); ++i)
      forEachBin(shapes[i], [&](size_t b) { pits[fill[b]++] = uint32_t(i); });
  }

  int wrap(int b) const { return ((b % side) + side) % side; }

  scratch::FieldSample at(double u, double v) const {
    u -= std::floor(u);
    v -= std::floor(v);
    const size_t bin = size_t(std::min(side - 1, int(v * side))) * side +
                       size_t(std::min(side - 1, int(u * side)));
    const auto& shapes = field->shapes();
    scratch::FieldSample best;
    const scratch::Vec2 x{u, v};
    for (uint32_t k = start[bin]; k < start[bin + 1]; ++k) {
      const scratch::PitShape& p = shapes[pits[k]];
      const scratch::Vec2 w = scratch::wrapDelta(x, p.centre);
      if (std::abs(w.x) >= p.halfExtent.x || std::abs(w.y) >= p.halfExtent.y) continue;
      const scratch::Vec2 q = p.q(w);
      if (q.x * q.x + q.y * q.y >= 1) continue;
      scratch::FieldSample s = scratch::samplePit(p, w);
      if (best.id < 0 || s.height < best.height) {
        s.id = int64_t(pits[k]);
        best = s;
      }
    }
    return best;
  }
};

}  // namespace

SurfaceField pitSurface(std::shared_ptr<const scratch::PitField> field, double pitsPerBin) {
  auto binned = std::make_shared<const BinnedPits>(std::move(field), pitsPerBin);
  SurfaceField s;
  s.height = [binned](double u, double v) { return binned->at(u, v).height; };
  s.normal = [binned](double u, double v) {
    const scratch::Vec3 n = binned->at(u, v).normal;
    return Vec3d(n.x, n.y, n.z);
  };
  double smallest = 0;
  for (const scratch::Pit& p : binned->field->pits())
    smallest = smallest == 0 ? p.radius : std::min(smallest, p.radius);
  s.smallestFeature = smallest;
  return s;
}

}  // namespace render
