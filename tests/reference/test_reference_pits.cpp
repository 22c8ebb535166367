// render::pitSurface (reference_pits.h) against libscratch's brute-force PitField::at:
// the binned queries give the same winner, height and normal, bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "reference/reference_pits.h"
#include "scratch/generate.h"

namespace {

TEST(ReferencePits, BinnedQueriesMatchPitFieldAt) {
  scratch::PitDistribution d;
  d.radius = {0.005, 0.08, true};
  d.depth = {0.2, 1.0, false};
  d.stretch = {1, 5, false};
  scratch::GenerateOptions g;
  g.count = 600;
  g.seed = 5;
  auto field = std::make_shared<const scratch::PitField>(scratch::generatePits(d, g));
  const render::SurfaceField s = render::pitSurface(field);
  double smallest = 1;
  for (const auto& p : field->pits()) smallest = std::min(smallest, p.radius);
  EXPECT_EQ(s.smallestFeature, smallest);
  uint64_t state = 17;
  auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) * 0x1.0p-53;
  };
  int carved = 0;
  for (int k = 0; k < 20000; ++k) {
    // Beyond the tile too: the field is periodic.
    const double u = 3 * next() - 1, v = 3 * next() - 1;
    const scratch::FieldSample want = field->at({u - std::floor(u), v - std::floor(v)});
    const double h = s.height(u, v);
    const render::Vec3d n = s.normal(u, v);
    ASSERT_EQ(h, want.height) << u << "," << v;
    ASSERT_EQ(n.x, want.normal.x);
    ASSERT_EQ(n.y, want.normal.y);
    ASSERT_EQ(n.z, want.normal.z);
    carved += want.id >= 0;
  }
  EXPECT_GT(carved, 2000);  // the comparison covers pits, not only the flat
}

}  // namespace
