// The reference renderer (render/reference.h) against closed forms and against itself:
// a flat surface equals the analytic BRDF times the light within its noise (per-pixel
// z-test on the variance image, Bonferroni-corrected), 4× the samples halves the error,
// grazing light leaves pit interiors in shadow, and the image does not depend on the
// thread count.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>
#include <numbers>

#include "pit_fixture.h"
#include "reference/reference.h"
#include "reference_checks.h"

namespace {

using render::Vec3d;

using reference_test::handAshikhminShirley;
using reference_test::twoSidedZ;

render::Camera orthoAlong(Vec3d v, double height) {
  render::Camera c;
  c.projection = render::Camera::Projection::Orthographic;
  c.position = 2.0 * glm::normalize(v);
  c.target = Vec3d(0);
  c.up = Vec3d(0, 1, 0);
  c.orthoHeight = height;
  return c;
}

// A smooth lat-long map: warm towards +x, blue overhead, a gradient in azimuth.
render::Environment smoothEnvironment() {
  render::Environment env;
  env.image.width = 64;
  env.image.height = 32;
  env.image.channels = 3;
  env.image.pixels.resize(64 * 32 * 3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) {
      const double theta = (y + 0.5) / 32 * std::numbers::pi,
                   phi = (x + 0.5) / 64 * 2 * std::numbers::pi;
      float* p = &env.image.pixels[(size_t(y) * 64 + x) * 3];
      p[0] = float(1.0 + 0.6 * std::sin(phi) * std::sin(theta));
      p[1] = float(0.8 + 0.3 * std::cos(theta));
      p[2] = float(0.5 + 0.4 * std::cos(phi));
    }
  env.intensity = 2;
  return env;
}

// ∫ f(l, v) (n·l) L(l) dω over the upper hemisphere by the midpoint rule in (θ, φ):
// independent of the sampler that the renderer uses.
Vec3d environmentQuadrature(const render::ReferenceScene& s, Vec3d v, int nTheta, int nPhi) {
  Vec3d sum(0);
  const double dt = 0.5 * std::numbers::pi / nTheta, dp = 2 * std::numbers::pi / nPhi;
  for (int i = 0; i < nTheta; ++i) {
    const double theta = (i + 0.5) * dt, st = std::sin(theta), ct = std::cos(theta);
    for (int j = 0; j < nPhi; ++j) {
      const double phi = (j + 0.5) * dp;
      const Vec3d l(st * std::cos(phi), st * std::sin(phi), ct);
      const Vec3d f = handAshikhminShirley(s.lobe.ex, s.lobe.ey, s.f0, l, v);
      sum += f * ct * render::environmentRadiance(*s.environment, l) * (st * dt * dp);
    }
  }
  return sum;
}

struct Built {
  render::ReferenceScene scene;
  std::unique_ptr<render::RayScene> rays;
};

Built flatScene() {
  Built b;
  b.scene.surface.tileSize = 1;
  b.rays = render::buildPlaneScene(b.scene.surface);
  return b;
}

TEST(ReferenceFlat, DirectionalLightEqualsAnalyticBrdf) {
  Built b = flatScene();
  const Vec3d v = glm::normalize(Vec3d(0.3, -0.2, 1.0));
  const Vec3d l = glm::normalize(Vec3d(-0.25, 0.3, 1.0));
  b.scene.lobe = {200, 10};
  b.scene.camera = orthoAlong(v, 0.5);
  b.scene.directionalLights = {{l, Vec3d(3, 2, 1)}};
  render::ReferenceSettings st;
  st.width = st.height = 16;
  st.spp = 4;
  const render::ReferenceImage im = render::renderReference(b.scene, *b.rays, st);
  const Vec3d expected = handAshikhminShirley(200, 10, b.scene.f0, l, v) * l.z * Vec3d(3, 2, 1);
  ASSERT_GT(expected.x, 0.1);  // the light sits inside the lobe: a real signal
  for (size_t k = 0; k < im.radiance.pixels.size(); ++k) {
    const double e = expected[int(k % 3)];
    EXPECT_NEAR(im.radiance.pixels[k], e, 2e-6 * e) << "pixel value " << k;
    // A directional light on a flat plane seen orthographically: every sample agrees.
    EXPECT_EQ(im.variance.pixels[k], 0.0f) << k;
  }
  EXPECT_EQ(im.stats.cameraRays, 16u * 16u * 4u);
  EXPECT_EQ(im.stats.shadowRays, 16u * 16u * 4u);
}

// The environment is sampled: the flat plane is noisy, and each pixel mean must agree
// with the quadrature within its own standard error.
class ReferenceFlatEnvironment : public ::testing::Test {
 protected:
  void SetUp() override {
    b_ = flatScene();
    v_ = glm::normalize(Vec3d(0.4, 0.1, 1.0));
    b_.scene.lobe = {40, 8};
    b_.scene.camera = orthoAlong(v_, 0.5);
    b_.scene.environment = smoothEnvironment();
    render::ReferenceSettings st;
    st.width = st.height = 16;
    st.spp = 256;
    st.seed = 11;
    image_ = render::renderReference(b_.scene, *b_.rays, st);
    expected_ = environmentQuadrature(b_.scene, v_, 1024, 2048);
  }

  // Pixels (channels) whose z exceeds the Bonferroni threshold against `expected`.
  int rejections(Vec3d expected, double* pooledZ) const {
    const size_t tests = image_.radiance.pixels.size();
    const double zMax = twoSidedZ(0.01 / double(tests));
    int rejected = 0;
    double sumDiff = 0, sumVar = 0;
    for (size_t k = 0; k < tests; ++k) {
      const double diff = image_.radiance.pixels[k] - expected[int(k % 3)];
      const double var = image_.variance.pixels[k];
      EXPECT_GT(var, 0) << k;
      rejected += std::abs(diff) > zMax * std::sqrt(var);
      sumDiff += diff;
      sumVar += var;
    }
    *pooledZ = sumDiff / std::sqrt(sumVar);
    return rejected;
  }

  Built b_;
  Vec3d v_;
  render::ReferenceImage image_;
  Vec3d expected_;
};

TEST_F(ReferenceFlatEnvironment, PixelsPassBonferroniZTest) {
  double pooled = 0;
  EXPECT_EQ(rejections(expected_, &pooled), 0);
  // All pixels together, one test at α = 0.01.
  EXPECT_LT(std::abs(pooled), twoSidedZ(0.01)) << "pooled z " << pooled;
  std::printf("flat environment: expected (%.5f %.5f %.5f), pooled z %.3f, Bonferroni z* %.3f\n",
              expected_.x, expected_.y, expected_.z, pooled,
              twoSidedZ(0.01 / double(image_.radiance.pixels.size())));
}

TEST_F(ReferenceFlatEnvironment, ZTestHasPower) {
  // The same tests reject a 2% error (pooled) and a 10% error (pixel by pixel).
  double pooled = 0;
  rejections(expected_ * 1.02, &pooled);
  EXPECT_GT(std::abs(pooled), twoSidedZ(0.01));
  EXPECT_GT(rejections(expected_ * 1.10, &pooled), 100);
}

// Convergence on a pitted surface with an environment: RMSE against a 64× render falls
// as 1/sqrt(spp), i.e. 4× the samples give half the error.
TEST(ReferenceConvergence, FourTimesSamplesHalveTheError) {
  reference_test::RoundPitField field({{0.5, 0.5, 0.3, 1.0}, {0.1, 0.15, 0.12, 0.6}});
  render::ReferenceScene s;
  s.surface.field = field.surfaceField();
  s.surface.cellsPerTile = 96;
  s.lobe = {30, 6};
  s.camera = orthoAlong(Vec3d(0.2, -0.3, 1), 1.0);
  s.environment = smoothEnvironment();
  const auto rays = render::buildPlaneScene(s.surface);
  auto render = [&](int spp, uint64_t seed) {
    render::ReferenceSettings st;
    st.width = st.height = 32;
    st.spp = spp;
    st.seed = seed;
    return render::renderReference(s, *rays, st);
  };
  const render::ReferenceImage ref = render(1024, 99);
  auto rmse = [&](const render::ReferenceImage& im) {
    double sum = 0, refVar = 0;
    for (size_t k = 0; k < im.radiance.pixels.size(); ++k) {
      sum += std::pow(double(im.radiance.pixels[k]) - ref.radiance.pixels[k], 2);
      refVar += ref.variance.pixels[k];
    }
    // Take out the reference's own noise: E[(a - r)²] = var a + var r.
    return std::sqrt(std::max(0.0, sum - refVar) / double(im.radiance.pixels.size()));
  };
  const double e16 = rmse(render(16, 1)), e64 = rmse(render(64, 2));
  const double ratio = e64 / e16;
  std::printf("convergence: RMSE 16 spp %.5g, 64 spp %.5g, ratio %.3f\n", e16, e64, ratio);
  EXPECT_GT(e16, 0);
  EXPECT_GE(ratio, 0.4);
  EXPECT_LE(ratio, 0.6);
}

// One hemispherical pit lit at 10° above the horizon from +x, seen from straight above.
struct PitShadowScene {
  reference_test::RoundPitField field{{{0.5, 0.5, 0.3, 1.0}}};
  render::ReferenceScene scene;
  std::unique_ptr<render::RayScene> rays;
  PitShadowScene() {
    scene.surface.field = field.surfaceField();
    scene.surface.cellsPerTile = 128;
    scene.lobe = {4, 4};
    scene.camera = orthoAlong(Vec3d(0, 0, 1), 1.0);
    const double elevation = 10 * std::numbers::pi / 180;
    scene.directionalLights = {{Vec3d(std::cos(elevation), 0, std::sin(elevation)), Vec3d(1)}};
    rays = render::buildPlaneScene(scene.surface);
  }
};

TEST(ReferenceShadows, GrazingLightDarkensPitInteriors) {
  PitShadowScene p;
  render::ReferenceSettings st;
  st.width = st.height = 64;
  st.spp = 4;
  st.shadows = true;
  const render::ReferenceImage on = render::renderReference(p.scene, *p.rays, st);
  st.shadows = false;
  const render::ReferenceImage off = render::renderReference(p.scene, *p.rays, st);
  EXPECT_EQ(off.stats.shadowRays, 0u);
  EXPECT_EQ(on.stats.nonFiniteSamples, 0u);  // hemisphere rims: horizontal normals, no NaN
  double pitOn = 0, pitOff = 0;
  int darkened = 0, pitPixels = 0, flatPixels = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      // Pixel centre on the plane: x right, y up (row 0 at the top).
      const double u = (x + 0.5) / 64, v = 1 - (y + 0.5) / 64;
      const double r = std::hypot(u - 0.5, v - 0.5);
      const size_t k = 3 * (size_t(y) * 64 + x);
      if (r < 0.27) {  // well inside the pit
        ++pitPixels;
        pitOn += on.radiance.pixels[k];
        pitOff += off.radiance.pixels[k];
        darkened += off.radiance.pixels[k] > 0 && on.radiance.pixels[k] == 0;
      } else if (r > 0.33) {  // flat: nothing above it casts a shadow, and no acne
        ++flatPixels;
        EXPECT_GT(off.radiance.pixels[k], 0) << x << "," << y;
        EXPECT_EQ(on.radiance.pixels[k], off.radiance.pixels[k]) << x << "," << y;
      }
    }
  std::printf(
      "shadows: pit interior mean %.4g with shadows, %.4g without; %d of %d pit pixels go black\n",
      pitOn / pitPixels, pitOff / pitPixels, darkened, pitPixels);
  EXPECT_GT(pitOff, 0);
  EXPECT_LT(pitOn, 0.5 * pitOff);
  EXPECT_GT(darkened, pitPixels / 5);
  EXPECT_GT(flatPixels, 1000);

  // A high light reaches most of the wall that faces it: shadow rays do not blacken pits
  // wholesale (no self-intersection of the walls they start from).
  const double elevation = 60 * std::numbers::pi / 180;
  p.scene.directionalLights = {{Vec3d(std::cos(elevation), 0, std::sin(elevation)), Vec3d(1)}};
  st.shadows = true;
  const render::ReferenceImage highOn = render::renderReference(p.scene, *p.rays, st);
  st.shadows = false;
  const render::ReferenceImage highOff = render::renderReference(p.scene, *p.rays, st);
  double highPitOn = 0, highPitOff = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x)
      if (std::hypot((x + 0.5) / 64 - 0.5, 0.5 - (y + 0.5) / 64) < 0.27) {
        highPitOn += highOn.radiance.pixels[3 * (size_t(y) * 64 + x)];
        highPitOff += highOff.radiance.pixels[3 * (size_t(y) * 64 + x)];
      }
  std::printf("shadows: light at 60 degrees, pit interior keeps %.1f%% of its light\n",
              100 * highPitOn / highPitOff);
  EXPECT_GT(highPitOn, 0.7 * highPitOff);
  EXPECT_LT(highPitOn, highPitOff);  // the rim still shades the far wall's foot
}

// Shading uses the analytic normal, not the mesh's: a vertical ray into a coarsely
// tessellated pit returns the BRDF at the pit's exact normal under the hit.
TEST(ReferenceShading, UsesTheAnalyticNormal) {
  reference_test::RoundPitField field({{0.5, 0.5, 0.3, 1.0}});
  render::ReferenceScene s;
  s.surface.field = field.surfaceField();
  s.surface.cellsPerTile = 12;
  s.lobe = {20, 5};
  const Vec3d l = glm::normalize(Vec3d(-0.4, 0.2, 1));
  s.directionalLights = {{l, Vec3d(1)}};
  const auto rays = render::buildPlaneScene(s.surface);
  int checked = 0;
  for (double x : {-0.17, -0.05, 0.08, 0.21})
    for (double y : {-0.13, 0.02, 0.19}) {
      render::Ray ray;
      ray.org[0] = float(x);
      ray.org[1] = float(y);
      ray.org[2] = 1;
      ray.dir[0] = ray.dir[1] = 0;
      ray.dir[2] = -1;
      const Vec3d got = render::traceReferenceRay(s, *rays, ray, false, 0.5, 0.5);
      const Vec3d n = field.at(double(ray.org[0]) + 0.5, double(ray.org[1]) + 0.5).normal;
      const mdf::Material<double> m{mdf::Variant::Frame, s.lobe, s.f0};
      const Vec3d want = mdf::specularBrdf(m, mdf::Tilt<double>::fromNormal(n), l, Vec3d(0, 0, 1)) *
                         glm::dot(n, l);
      EXPECT_NEAR(got.x, want.x, 1e-9 + 1e-9 * want.x) << x << "," << y;
      checked += want.x > 0;
    }
  EXPECT_GT(checked, 8);
}

TEST(ReferenceDeterminism, BitwiseEqualAcrossThreadCounts) {
  reference_test::RoundPitField field(reference_test::randomPits(40, 0.03, 0.12), 8);
  render::ReferenceScene s;
  s.surface.field = field.surfaceField();
  s.surface.cellsPerTile = 256;
  s.camera.projection = render::Camera::Projection::Pinhole;
  s.camera.position = Vec3d(0.1, -0.9, 0.8);
  s.camera.target = Vec3d(0);
  s.camera.up = Vec3d(0, 0, 1);
  s.camera.fovY = 50;
  s.directionalLights = {{Vec3d(0.3, 0.5, 0.4), Vec3d(2)}};
  s.pointLights = {{Vec3d(-0.3, 0.2, 0.3), Vec3d(0.05)}};
  s.environment = smoothEnvironment();
  const auto rays = render::buildPlaneScene(s.surface);
  render::ReferenceSettings st;
  st.width = 37;  // not a multiple of the work tile
  st.height = 21;
  st.spp = 5;  // not a square: the Latin-hypercube strata
  st.tileSize = 8;
  auto renderWith = [&](int threads, uint64_t seed) {
    tbb::task_arena arena(threads);
    render::ReferenceImage im;
    st.seed = seed;
    arena.execute([&] { im = render::renderReference(s, *rays, st); });
    return im;
  };
  const auto one = renderWith(1, 3), two = renderWith(2, 3), other = renderWith(2, 4);
  ASSERT_EQ(one.radiance.pixels.size(), two.radiance.pixels.size());
  EXPECT_EQ(0, std::memcmp(one.radiance.pixels.data(), two.radiance.pixels.data(),
                           one.radiance.pixels.size() * sizeof(float)));
  EXPECT_EQ(0, std::memcmp(one.variance.pixels.data(), two.variance.pixels.data(),
                           one.variance.pixels.size() * sizeof(float)));
  EXPECT_NE(0, std::memcmp(one.radiance.pixels.data(), other.radiance.pixels.data(),
                           one.radiance.pixels.size() * sizeof(float)));
  EXPECT_EQ(one.stats.rays(), two.stats.rays());
  EXPECT_EQ(one.stats.nonFiniteSamples, 0u);
  double sum = 0;
  for (float p : one.radiance.pixels) {
    ASSERT_TRUE(std::isfinite(p));
    sum += p;
  }
  EXPECT_GT(sum, 0);
}

TEST(ReferenceSettings, RejectsBadInput) {
  Built b = flatScene();
  render::ReferenceSettings st;
  st.spp = 0;
  EXPECT_THROW(render::renderReference(b.scene, *b.rays, st), std::invalid_argument);
  st.spp = 1;
  st.width = 0;
  EXPECT_THROW(render::renderReference(b.scene, *b.rays, st), std::invalid_argument);
  render::PlaneSurface bad;
  bad.tileSize = 0;
  EXPECT_THROW(render::buildPlaneScene(bad), std::invalid_argument);
  EXPECT_EQ(render::tessellationCells(0.01), 800);
  EXPECT_EQ(render::tessellationCells(0), 1);
}

TEST(ReferenceProgress, CancelsWhenTheCallbackSaysSo) {
  Built b = flatScene();
  render::ReferenceSettings st;
  st.width = st.height = 128;
  st.spp = 1;
  st.tileSize = 8;
  int calls = 0;
  st.progress = [&](double) { return ++calls < 3; };
  tbb::task_arena arena(1);
  render::ReferenceImage im;
  arena.execute([&] { im = render::renderReference(b.scene, *b.rays, st); });
  EXPECT_TRUE(im.cancelled);
  EXPECT_LT(im.stats.cameraRays, 128u * 128u);
}

}  // namespace
