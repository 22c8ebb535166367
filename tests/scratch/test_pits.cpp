// The pit field of MATH.md section 7 (libscratch/pits.h): periodicity, the closed form of
// a hemisphere, its rim, height against normal, carving, and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pit_helper.h"
#include "scratch/pits.h"

namespace {

using scratch::FieldSample;
using scratch::Pit;
using scratch::PitField;
using scratch::Vec2;

using testing_scratch::pit;

double length(const scratch::Vec3& v) {
  return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

// Pits large enough that most of them cross an edge of the tile (footprints up to 0.49).
PitField largePits(unsigned seed, int n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Pit> pits;
  for (int i = 0; i < n; ++i) {
    const double s = 1 + 4 * u(rng);
    const double r = (0.05 + 0.44 * u(rng)) / s;
    pits.push_back(pit(u(rng), u(rng), r, 0.1 + 0.9 * u(rng), 6.3 * u(rng), s));
  }
  return PitField(pits);
}

TEST(Pits, FieldIsPeriodicAtRandomPoints) {
  const PitField field = largePits(3, 40);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  int carved = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec2 x{u(rng), u(rng)};
    const FieldSample a = field.at(x);
    carved += a.id >= 0;
    for (const Vec2 shift :
         {Vec2{1, 0}, Vec2{0, 1}, Vec2{-1, 0}, Vec2{0, -1}, Vec2{1, 1}, Vec2{-2, 3}}) {
      const FieldSample b = field.at({x.x + shift.x, x.y + shift.y});
      // The same pit (ties between two pits within rounding are astronomically rare).
      ASSERT_EQ(a.id, b.id) << x.x << "," << x.y;
      // Equal up to the rounding of x + shift (about 1e-16 of a tile, relative to r).
      EXPECT_NEAR(a.height, b.height, 1e-12);
      EXPECT_NEAR(a.normal.x, b.normal.x, 1e-9);
      EXPECT_NEAR(a.normal.y, b.normal.y, 1e-9);
      EXPECT_NEAR(a.normal.z, b.normal.z, 1e-9);
    }
  }
  // The test means something only if the points hit pits, many across the edges.
  EXPECT_GT(carved, 10000);
}

TEST(Pits, WrapDeltaIsTheNearestCopy) {
  EXPECT_NEAR(scratch::wrapDelta({0.95, 0.5}, {0.05, 0.5}).x, -0.1, 1e-15);
  EXPECT_NEAR(scratch::wrapDelta({0.05, 0.02}, {0.95, 0.98}).y, 0.04, 1e-15);
  EXPECT_NEAR(scratch::wrapDelta({0.3, 0.3}, {0.1, 0.1}).x, 0.2, 1e-15);
}

TEST(Pits, CornerPitShowsInAllFourCorners) {
  const PitField field({pit(0, 0, 0.1)});
  const double e = 0.03;
  const FieldSample c00 = field.at({e, e}), c10 = field.at({1 - e, e}), c01 = field.at({e, 1 - e}),
                    c11 = field.at({1 - e, 1 - e});
  for (const FieldSample* s : {&c00, &c10, &c01, &c11}) {
    EXPECT_EQ(s->id, 0);
    EXPECT_NEAR(s->height, c00.height, 1e-14);
  }
  // The normal points towards the centre, in the corner's mirror.
  EXPECT_LT(c00.normal.x, 0);
  EXPECT_LT(c00.normal.y, 0);
  EXPECT_NEAR(c10.normal.x, -c00.normal.x, 1e-12);
  EXPECT_NEAR(c01.normal.y, -c00.normal.y, 1e-12);
  EXPECT_NEAR(c11.normal.x, -c00.normal.x, 1e-12);
  EXPECT_NEAR(c11.normal.y, -c00.normal.y, 1e-12);
  EXPECT_EQ(field.at({0.5, 0.5}).id, -1);
}

TEST(Pits, HemisphereMatchesItsClosedForm) {
  const double r = 0.13;
  const Vec2 c{0.4, 0.55};
  const PitField field({pit(c.x, c.y, r)});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 10000; ++k) {
    const Vec2 q{u(rng), u(rng)};
    const double q2 = q.x * q.x + q.y * q.y;
    if (q2 >= 1) continue;
    const FieldSample s = field.at({c.x + r * q.x, c.y + r * q.y});
    ASSERT_EQ(s.id, 0);
    // A sphere of radius r centred at height 0: the inward normal (-q, sqrt(1 - |q|²)).
    const double z = std::sqrt(1 - q2);
    // 1e-13 of r: sqrt(1 - |q|²) here and (1 - |q|)(1 + |q|) there round differently.
    EXPECT_NEAR(s.height, -r * z, 1e-13 * r);
    EXPECT_NEAR(s.normal.x, -q.x, 1e-12);
    EXPECT_NEAR(s.normal.y, -q.y, 1e-12);
    EXPECT_NEAR(s.normal.z, z, 1e-12);
  }
}

TEST(Pits, HemisphereRimGivesAFiniteUnitNearlyHorizontalNormal) {
  for (const double s : {1.0, 7.0}) {
    const double r = 0.45 / s;
    for (const double depth : {1.0, 0.2, 1e-6}) {
      const PitField field({pit(0.5, 0.5, r, depth, 0.7, s)});
      const scratch::PitShape& shape = field.shapes()[0];
      double last = 0;
      for (int k = 1; k <= 15; ++k) {
        // |q| = 1 - 10^-k along the long axis, mapped back to w.
        const double t = 1 - std::pow(10.0, -k);
        const FieldSample f =
            field.at({0.5 + shape.cosA * t * s * r, 0.5 + shape.sinA * t * s * r});
        ASSERT_EQ(f.id, 0) << k;
        ASSERT_TRUE(std::isfinite(f.normal.x) && std::isfinite(f.normal.y) &&
                    std::isfinite(f.normal.z));
        EXPECT_NEAR(length(f.normal), 1, 1e-14);
        EXPECT_GE(f.normal.z, 0);
        EXPECT_TRUE(std::isfinite(f.slope.x) && std::isfinite(f.slope.y));
        EXPECT_LE(std::hypot(f.slope.x, f.slope.y), scratch::kDefaultMaxSlope * (1 + 1e-12));
        // |G| = d·|(q.x / s, q.y)| and z = sqrt(1 - |q|²), so |Δ| = |G| / sqrt(|G|² + z²),
        // which tends to 1 at the rim for every depth ratio (q of the rounded point).
        const Vec2 q = shape.q(scratch::wrapDelta(
            {0.5 + shape.cosA * t * s * r, 0.5 + shape.sinA * t * s * r}, shape.centre));
        const double len = std::hypot(q.x, q.y);
        const double g = depth * std::hypot(q.x / s, q.y), z = std::sqrt((1 - len) * (1 + len));
        const double delta = std::hypot(f.normal.x, f.normal.y);
        EXPECT_NEAR(delta, g / std::sqrt(g * g + z * z), 1e-12) << s << " " << depth << " " << k;
        if (depth == 1 && s == 1) {
          EXPECT_NEAR(delta, t, 1e-12) << k;  // the sphere: |Δ| = |q|
        }
        EXPECT_GE(delta, last);  // rising towards the rim
        last = delta;
      }
      if (depth >= 0.2) {
        EXPECT_GT(last, 0.999999) << s << " " << depth;
      }
    }
  }
}

TEST(Pits, NormalIsTheNormalisedGradientOfHeight) {
  const PitField field = largePits(8, 12);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  int checked = 0;
  for (int k = 0; k < 20000 && checked < 3000; ++k) {
    const Vec2 x{u(rng), u(rng)};
    const FieldSample s = field.at(x);
    if (s.id < 0) continue;
    const scratch::PitShape& p = field.shapes()[size_t(s.id)];
    const Vec2 q = p.q(scratch::wrapDelta(x, p.centre));
    if (q.x * q.x + q.y * q.y > 0.8) continue;  // stay clear of the rim (steep) and of edges
    const double h = 1e-6 * p.radius;
    const FieldSample xp = field.at({x.x + h, x.y}), xm = field.at({x.x - h, x.y});
    const FieldSample yp = field.at({x.x, x.y + h}), ym = field.at({x.x, x.y - h});
    if (xp.id != s.id || xm.id != s.id || yp.id != s.id || ym.id != s.id)
      continue;  // a carving edge
    const double gx = (xp.height - xm.height) / (2 * h), gy = (yp.height - ym.height) / (2 * h);
    const double n = std::sqrt(gx * gx + gy * gy + 1);
    // Central differences: error O(h²) plus rounding (1e-16 / 1e-6 relative).
    EXPECT_NEAR(s.normal.x, -gx / n, 1e-7);
    EXPECT_NEAR(s.normal.y, -gy / n, 1e-7);
    EXPECT_NEAR(s.normal.z, 1 / n, 1e-7);
    // The slope is -∇H.
    EXPECT_NEAR(s.slope.x, -gx, 1e-6 * (1 + std::abs(gx)));
    EXPECT_NEAR(s.slope.y, -gy, 1e-6 * (1 + std::abs(gy)));
    ++checked;
  }
  EXPECT_GE(checked, 1000);
}

TEST(Pits, OverlapsCarveTheDeepestWins) {
  // A shallow wide pit and a deep narrow one overlapping.
  const PitField field({pit(0.5, 0.5, 0.2, 0.2), pit(0.6, 0.5, 0.05, 1)});
  const FieldSample deepCentre = field.at({0.6, 0.5});
  EXPECT_EQ(deepCentre.id, 1);
  EXPECT_NEAR(deepCentre.height, -0.05, 1e-15);
  // Where the shallow pit is deeper than the narrow one's edge, the shallow one wins.
  const FieldSample edge = field.at({0.6 + 0.05 * 0.999, 0.5});
  EXPECT_EQ(edge.id, 0);
  EXPECT_LT(edge.height, -0.05 * std::sqrt(1 - 0.999 * 0.999));
  // Whoever wins gives the normal: at the shallow pit's point the normal is its own.
  const FieldSample alone = PitField({pit(0.5, 0.5, 0.2, 0.2)}).at({0.6 + 0.05 * 0.999, 0.5});
  EXPECT_DOUBLE_EQ(edge.normal.x, alone.normal.x);
  EXPECT_DOUBLE_EQ(edge.height, alone.height);
}

TEST(Pits, InvalidPitsAreRefusedWithTheNumbers) {
  auto message = [](const Pit& p) {
    try {
      PitField f({p});
    } catch (const scratch::InvalidPit& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(pit(0.5, 0.5, 0)).find("radius 0"), std::string::npos);
  EXPECT_NE(message(pit(0.5, 0.5, 0.1, 0)).find("depth ratio 0"), std::string::npos);
  EXPECT_NE(message(pit(0.5, 0.5, 0.1, 1.5)).find("depth ratio 1.5"), std::string::npos);
  EXPECT_NE(message(pit(0.5, 0.5, 0.1, 1, 0, 0.5)).find("stretch 0.5"), std::string::npos);
  const std::string half = message(pit(0.5, 0.5, 0.3, 1, 0, 2));
  EXPECT_NE(half.find("half a tile"), std::string::npos) << half;
  EXPECT_NE(half.find("0.6"), std::string::npos) << half;
  EXPECT_NE(message(pit(0.5, 0.5, std::nan(""))).find("not finite"), std::string::npos);
  EXPECT_EQ(message(pit(0.5, 0.5, 0.2499, 1, 0, 2)), "");
}

}  // namespace
