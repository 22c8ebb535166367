// Analytic pit fields for the reference tests and benchmarks: hemispherical (or shallower)
// round pits of MATH.md section 7, H = -d·r·sqrt(1 - |q|²), q = w/r, with the wrapped
// displacement w = x - c - round(x - c); normal = normalize(-d·q, sqrt(1 - |q|²)), the
// analytic gradient, never finite differences. Kept apart from libscratch on purpose: the
// tests of the renderer should not move when the generator does.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "reference/reference.h"

namespace reference_test {

struct RoundPit {
  double cx, cy, r, d;
};

// A field of round pits binned on a uniform grid (each bin lists the pits whose
// bounding box meets it): point queries cost O(pits per bin), the deepest pit wins.
class RoundPitField {
 public:
  explicit RoundPitField(std::vector<RoundPit> pits, int bins = 1)
      : pits_(std::move(pits)), bins_(bins) {
    cells_.resize(size_t(bins_) * bins_);
    for (size_t k = 0; k < pits_.size(); ++k) {
      const RoundPit& p = pits_[k];
      const int lo_x = int(std::floor((p.cx - p.r) * bins_)),
                hi_x = int(std::floor((p.cx + p.r) * bins_));
      const int lo_y = int(std::floor((p.cy - p.r) * bins_)),
                hi_y = int(std::floor((p.cy + p.r) * bins_));
      for (int by = lo_y; by <= std::min(hi_y, lo_y + bins_ - 1); ++by)
        for (int bx = lo_x; bx <= std::min(hi_x, lo_x + bins_ - 1); ++bx)
          cells_[size_t(wrap(by)) * bins_ + size_t(wrap(bx))].push_back(uint32_t(k));
    }
    for (const RoundPit& p : pits_) smallest_ = smallest_ == 0 ? p.r : std::min(smallest_, p.r);
  }

  struct Sample {
    double height = 0;
    render::Vec3d normal{0, 0, 1};
  };

  Sample at(double u, double v) const {
    u -= std::floor(u);
    v -= std::floor(v);
    const auto& list = cells_[size_t(std::min(bins_ - 1, int(v * bins_))) * bins_ +
                              size_t(std::min(bins_ - 1, int(u * bins_)))];
    Sample best;
    for (uint32_t k : list) {
      const RoundPit& p = pits_[k];
      double wx = u - p.cx, wy = v - p.cy;
      wx -= std::round(wx);
      wy -= std::round(wy);
      const double qx = wx / p.r, qy = wy / p.r, q2 = qx * qx + qy * qy;
      if (!(q2 < 1)) continue;
      const double z = std::sqrt(1 - q2);
      const double h = -p.d * p.r * z;
      if (h < best.height) {
        best.height = h;
        best.normal = glm::normalize(render::Vec3d(-p.d * qx, -p.d * qy, z));
      }
    }
    return best;
  }

  render::SurfaceField surfaceField() const {
    render::SurfaceField f;
    f.height = [this](double u, double v) { return at(u, v).height; };
    f.normal = [this](double u, double v) { return at(u, v).normal; };
    f.smallestFeature = smallest_;
    return f;
  }

  const std::vector<RoundPit>& pits() const { return pits_; }

 private:
  int wrap(int b) const { return ((b % bins_) + bins_) % bins_; }
  std::vector<RoundPit> pits_;
  int bins_;
  std::vector<std::vector<uint32_t>> cells_;
  double smallest_ = 0;
};

// `count` pits of radius in [rMin, rMax] and depth ratio in [0.3, 1], uniform on the tile
// (a fixed LCG: the same field everywhere).
inline std::vector<RoundPit> randomPits(int count, double rMin, double rMax, uint64_t seed = 7) {
  uint64_t s = seed;
  auto next = [&] {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return double(s >> 11) * 0x1.0p-53;
  };
  std::vector<RoundPit> pits;
  for (int k = 0; k < count; ++k) {
    RoundPit p;
    p.cx = next();
    p.cy = next();
    p.r = rMin * std::pow(rMax / rMin, next());
    p.d = 0.3 + 0.7 * next();
    pits.push_back(p);
  }
  return pits;
}

}  // namespace reference_test
