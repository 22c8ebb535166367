// The reference renderer on its curved shapes (render/reference.h, CurvedSurface; MATH.md
// section 13): the smooth sphere equals Ashikhmin–Shirley in the sphere's own tangent
// frame, ray by ray and pixel by pixel within the pixel's noise; the torus is traced on
// its own shape (its silhouette and hole those of the analytic torus) and shaded in its
// frame; its pits are carved into it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "pit_fixture.h"
#include "reference/reference.h"
#include "reference_checks.h"

namespace {

using render::Vec3d;

using reference_test::handAshikhminShirley;
using reference_test::twoSidedZ;

// The radiance of a directional light reflected at p with outward normal n, seen along
// -v: the tangent t is the direction of +u of mesh.h's sphere and torus, (p.z, 0, -p.x)
// made unit (∂P/∂φ), b = n × t.
Vec3d shadeAnalytic(const render::ReferenceScene& s, Vec3d p, Vec3d n, Vec3d v) {
  const Vec3d t = glm::normalize(Vec3d(p.z, 0, -p.x)), b = glm::cross(n, t);
  auto local = [&](Vec3d a) { return Vec3d(glm::dot(a, t), glm::dot(a, b), glm::dot(a, n)); };
  Vec3d sum(0);
  for (const render::DirectionalLight& light : s.directionalLights) {
    const Vec3d l = local(glm::normalize(light.direction));
    sum += handAshikhminShirley(s.lobe.ex, s.lobe.ey, s.f0, l, local(v)) * l.z * light.irradiance;
  }
  return sum;
}

// The exact sphere of radius R about the origin: the nearest hit of the ray, or none.
std::optional<Vec3d> hitSphere(Vec3d o, Vec3d d, double R) {
  d = glm::normalize(d);
  const double b = glm::dot(o, d), c = glm::dot(o, o) - R * R, disc = b * b - c;
  if (disc < 0) return std::nullopt;
  return o + (-b - std::sqrt(disc)) * d;
}

render::ReferenceScene sphereScene() {
  render::ReferenceScene s;
  render::CurvedSurface c;
  c.shape = render::CurvedSurface::Shape::Sphere;
  c.radius = 1;
  s.curved = c;
  s.lobe = {40, 8};
  s.camera.projection = render::Camera::Projection::Orthographic;
  s.camera.position = Vec3d(0.3, 0.4, 3);
  s.camera.target = Vec3d(0);
  s.camera.orthoHeight = 2.4;
  s.directionalLights = {{Vec3d(0.6, 0.5, 1), Vec3d(3, 2, 1)}};
  s.background = Vec3d(0.1, 0.2, 0.3);
  return s;
}

Vec3d asVec(const float* a) {
  return Vec3d(a[0], a[1], a[2]);
}

TEST(ReferenceSphere, NoPitsEqualsTheAnalyticSphereRayByRay) {
  const render::ReferenceScene s = sphereScene();
  const auto rays = render::buildReferenceRays(s);
  const Vec3d v = -glm::normalize(s.camera.target - s.camera.position);
  const int W = 48;
  double worst = 0;
  int hits = 0;
  for (int y = 0; y < W; ++y)
    for (int x = 0; x < W; ++x) {
      const render::Ray ray = render::cameraRay(s.camera, W, W, x + 0.5, y + 0.5);
      const Vec3d L = render::traceReferenceRay(s, *rays, ray, true, 0.5, 0.5);
      const auto p = hitSphere(asVec(ray.org), asVec(ray.dir), 1);
      // The grid's cells lie within 1.9e-5 of the sphere: rays that close to its
      // silhouette may see either side.
      const double miss =
          glm::length(glm::cross(asVec(ray.org), glm::normalize(asVec(ray.dir)))) - 1;
      if (std::abs(miss) < 1e-4) continue;
      if (!p) {
        EXPECT_EQ(L, *s.background) << x << "," << y;
        continue;
      }
      ++hits;
      // The rays are float; the rest is double: measured worst 7.4e-8 (the float output).
      const Vec3d expected = shadeAnalytic(s, *p, *p, v);
      for (int k = 0; k < 3; ++k) {
        const double err = std::abs(L[k] - expected[k]) / std::max(expected[k], 1e-3);
        worst = std::max(worst, err);
        EXPECT_LT(err, 1e-6) << x << "," << y << " channel " << k << ": " << L[k] << " vs "
                             << expected[k];
      }
    }
  EXPECT_GT(hits, W * W / 2);
  std::printf("sphere, %d hits: worst relative error %.3g\n", hits, worst);
}

// The image: each pixel's mean against the analytic pixel integral (a 16 × 16 midpoint
// rule), within the pixel's own standard error (Bonferroni, as the flat tests). Pixels on
// the silhouette (the rule's samples both hit and miss) are left out: there 64 stratified
// samples may all land on one side, and the sample variance is 0 though the pixel is
// not uniform; the ray-by-ray test covers the silhouette.
TEST(ReferenceSphere, NoPitsPixelsPassBonferroniZTestAgainstTheAnalyticSphere) {
  const render::ReferenceScene s = sphereScene();
  const auto rays = render::buildReferenceRays(s);
  render::ReferenceSettings st;
  st.width = st.height = 24;
  st.spp = 64;
  st.seed = 5;
  const render::ReferenceImage im = render::renderReference(s, *rays, st);
  const Vec3d v = -glm::normalize(s.camera.target - s.camera.position);
  const size_t tests = im.radiance.pixels.size();
  const double zMax = twoSidedZ(0.01 / double(tests));
  constexpr int kQ = 16;
  int rejected = 0, rejected10 = 0, silhouette = 0, lit = 0;
  double worstZ = 0;
  for (int y = 0; y < st.height; ++y)
    for (int x = 0; x < st.width; ++x) {
      Vec3d expected(0);
      int covered = 0;
      for (int j = 0; j < kQ; ++j)
        for (int i = 0; i < kQ; ++i) {
          const render::Ray ray = render::cameraRay(s.camera, st.width, st.height,
                                                    x + (i + 0.5) / kQ, y + (j + 0.5) / kQ);
          const auto p = hitSphere(asVec(ray.org), asVec(ray.dir), 1);
          expected += (p ? shadeAnalytic(s, *p, *p, v) : *s.background) / double(kQ * kQ);
          covered += bool(p);
        }
      if (covered != 0 && covered != kQ * kQ) {
        ++silhouette;
        continue;
      }
      for (int k = 0; k < 3; ++k) {
        const size_t at = (size_t(y) * st.width + x) * 3 + k;
        const double diff = im.radiance.pixels[at] - expected[k];
        // A pixel of constant radiance has no noise (the background, the unlit side): it
        // must equal the integral to float rounding.
        const double sigma =
            std::sqrt(double(im.variance.pixels[at])) + 1e-6 * std::abs(expected[k]) + 1e-9;
        worstZ = std::max(worstZ, std::abs(diff) / sigma);
        rejected += std::abs(diff) > zMax * sigma;
        if (expected[k] > 1e-3) {
          ++lit;
          rejected10 += std::abs(im.radiance.pixels[at] - 1.1 * expected[k]) > zMax * sigma;
        }
      }
    }
  EXPECT_EQ(rejected, 0) << "worst |z| " << worstZ << ", z* " << zMax;
  // The same test has power: a 10% error is rejected in most pixels that are not black
  // (measured: 756 of 1127; the rest are in the highlight, noisier at 64 spp).
  EXPECT_GT(rejected10, lit / 2);
  EXPECT_GT(lit, 300);
  EXPECT_LT(silhouette, st.width * st.height / 4);
  std::printf(
      "sphere image: %d silhouette pixels left out; worst |z| %.3f (z* %.3f); a 10%% error rejects "
      "%d of %d "
      "lit channels\n",
      silhouette, worstZ, zMax, rejected10, lit);
}

// The analytic torus (R, r about the y axis): the first root of
// f = (|p_xz| - R)² + y² - r² along the ray, by marching and bisection.
std::optional<Vec3d> hitTorus(Vec3d o, Vec3d d, double R, double r) {
  d = glm::normalize(d);
  auto f = [&](double t) {
    const Vec3d p = o + t * d;
    const double rho = std::hypot(p.x, p.z) - R;
    return rho * rho + p.y * p.y - r * r;
  };
  const double step = r / 400;
  for (double t = 0; t < 10; t += step)
    if (f(t + step) < 0) {
      double lo = t, hi = t + step;
      for (int k = 0; k < 60; ++k) (f(0.5 * (lo + hi)) < 0 ? hi : lo) = 0.5 * (lo + hi);
      return o + hi * d;
    }
  return std::nullopt;
}

TEST(ReferenceTorus, TracesItsOwnShapeAndShadesInItsFrame) {
  render::ReferenceScene s = sphereScene();
  render::CurvedSurface c;
  c.shape = render::CurvedSurface::Shape::Torus;
  c.radius = 1;
  c.minorRadius = 0.4;
  s.curved = c;
  s.camera.position = Vec3d(0.2, 2.2, 2.2);  // seen from above at 45°: the hole shows
  s.camera.orthoHeight = 3.2;
  const auto rays = render::buildReferenceRays(s);
  const Vec3d v = -glm::normalize(s.camera.target - s.camera.position);
  const int W = 40;
  int hits = 0, agree = 0, compared = 0;
  double worst = 0;
  for (int y = 0; y < W; ++y)
    for (int x = 0; x < W; ++x) {
      const render::Ray ray = render::cameraRay(s.camera, W, W, x + 0.5, y + 0.5);
      const Vec3d L = render::traceReferenceRay(s, *rays, ray, false, 0.5, 0.5);
      const auto p = hitTorus(asVec(ray.org), asVec(ray.dir), c.radius, c.minorRadius);
      const bool traced = L != *s.background;
      hits += bool(p);
      agree += traced == bool(p);
      if (!p || !traced) continue;
      const Vec3d ring = c.radius * glm::normalize(Vec3d(p->x, 0, p->z));
      const Vec3d expected = shadeAnalytic(s, *p, (*p - ring) / c.minorRadius, v);
      for (int k = 0; k < 3; ++k) {
        worst = std::max(worst, std::abs(L[k] - expected[k]) / std::max(expected[k], 1e-3));
        ++compared;
      }
    }
  // The analytic coverage, the hole included (the centre ray sees the background).
  EXPECT_GT(hits, W * W / 4);
  EXPECT_EQ(agree, W * W) << "of " << hits << " analytic hits";
  const render::Ray centre = render::cameraRay(s.camera, W, W, 0.5 * W, 0.5 * W);
  EXPECT_FALSE(hitTorus(asVec(centre.org), asVec(centre.dir), c.radius, c.minorRadius));
  EXPECT_EQ(render::traceReferenceRay(s, *rays, centre, false, 0.5, 0.5), *s.background);
  // Shading on the torus's own frame and normal (the marched hit is exact to 1e-12).
  EXPECT_LT(worst, 1e-6) << compared;
  std::printf("torus: %d hits, coverage agrees on %d of %d rays, worst relative error %.3g\n", hits,
              agree, W * W, worst);

  // Pits carved into it: the image changes where they are, and stays finite.
  render::ReferenceScene pitted = s;
  auto field = std::make_shared<reference_test::RoundPitField>(
      reference_test::randomPits(12, 0.06, 0.1, 3), 4);
  pitted.curved->field = field->surfaceField();
  const auto pittedRays = render::buildReferenceRays(pitted);
  render::ReferenceSettings st;
  st.width = st.height = 24;
  st.spp = 4;
  const render::ReferenceImage smooth = render::renderReference(s, *rays, st);
  const render::ReferenceImage carved = render::renderReference(pitted, *pittedRays, st);
  EXPECT_EQ(carved.stats.nonFiniteSamples, 0u);
  int changed = 0;
  for (size_t k = 0; k < carved.radiance.pixels.size(); ++k) {
    EXPECT_TRUE(std::isfinite(carved.radiance.pixels[k]));
    changed += std::abs(carved.radiance.pixels[k] - smooth.radiance.pixels[k]) > 1e-3;
  }
  EXPECT_GT(changed, 20);
}

}  // namespace
