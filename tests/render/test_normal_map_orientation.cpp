// The normal map lands on the surface the right way up: image row 0 is the top of the
// texture (v = 1) and a normal's y component points to +v (MATH.md section 1). A
// vertical flip of the image without negating y would light the wrong wall of every pit.
#include <gtest/gtest.h>

#include "gl_test_support.h"

namespace {

using render::GlBackend;

class NormalMapOrientation : public ::testing::TestWithParam<GlBackend> {};

TEST_P(NormalMapOrientation, TopRowsOfTheImageAreAtPlusV) {
  MDF_GL_CONTEXT_OR_SKIP(ctx, GetParam());
  // Top quarter of the image: ñ tilted towards +v; the rest flat.
  const int side = 16;
  render::FloatImage nmap;
  nmap.width = nmap.height = side;
  nmap.channels = 3;
  nmap.pixels.resize(size_t(side) * side * 3);
  const float tilt[3] = {0.0f, 0.6f, 0.8f}, flat[3] = {0, 0, 1};
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x)
      for (int c = 0; c < 3; ++c)
        nmap.pixels[(size_t(y) * side + x) * 3 + c] = ((y < side / 4 ? tilt : flat)[c] + 1) / 2;

  render::PreviewSetup s;
  s.width = s.height = 64;
  s.mesh = render::makePlane(2.0f, 4);  // +v is +y in the world
  s.cameraPosition = {0, 0, 4.0f};
  s.fovYDegrees = 40;
  s.lights = {{false, {0, 0, 1}, {1, 1, 1}}};
  s.normalMap = &nmap;
  s.debugOutputs = true;
  render::PreviewRenderer r(*ctx, s);
  r.render(render::Technique::Mdf);
  const auto dbg = r.readDebug();
  // The plane spans the rows ~10..54 of the 64-row image (row 0 on top = +y = +v); the
  // tilted quarter of the texture, v > 0.75, the rows ~10..21.
  auto ny = [&](int row) { return dbg.normal.pixels[(size_t(row) * 64 + 32) * 4 + 1]; };
  EXPECT_NEAR(ny(15), 0.6f, 1e-3) << "the top of the texture must be at the top of the plane";
  EXPECT_NEAR(ny(40), 0.0f, 1e-3);
  EXPECT_NEAR(ny(50), 0.0f, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Backends, NormalMapOrientation,
                         ::testing::Values(GlBackend::OSMesa, GlBackend::Egl),
                         [](const auto& param_info) {
                           return std::string(render::glBackendName(param_info.param));
                         });

}  // namespace
