// What the GL tests share: a context per backend (skipping backends not compiled in), a
// small scene whose pixels cover many tilts, and relative-error statistics.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "gl/gl_context.h"
#include "gl/preview_renderer.h"

namespace testgl {

// The context of `backend`, or nullptr after GTEST_SKIP() when it is not compiled in.
// A compiled-in backend that fails is a test failure (the message says why).
inline std::unique_ptr<render::GlContext> contextOrSkip(render::GlBackend backend) {
  if (!render::glBackendCompiled(backend)) return nullptr;
  return render::createGlContext(backend);
}

#define MDF_GL_CONTEXT_OR_SKIP(var, backend)                                 \
  if (!render::glBackendCompiled(backend))                                   \
    GTEST_SKIP() << render::glBackendName(backend) << " is not compiled in"; \
  std::unique_ptr<render::GlContext> var;                                    \
  ASSERT_NO_THROW(var = render::createGlContext(backend))                    \
      << "no context for " << render::glBackendName(backend);

// A tangent-space normal map of bumps with tilts |Δ| from 0 up to about 0.9, as
// RGB = (n + 1)/2 in float (no 8-bit rounding).
inline render::FloatImage bumpNormalMap(int side) {
  render::FloatImage img;
  img.width = img.height = side;
  img.channels = 3;
  img.pixels.resize(size_t(side) * side * 3);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const double u = (x + 0.5) / side, v = 1 - (y + 0.5) / side;
      const double gx = 1.6 * std::sin(2 * M_PI * 2 * u) * std::cos(2 * M_PI * v);
      const double gy = 1.6 * std::sin(2 * M_PI * 3 * v + 0.7) * std::cos(2 * M_PI * u);
      const double len = std::sqrt(gx * gx + gy * gy + 1);
      const double n[3] = {gx / len, gy / len, 1 / len};
      for (int c = 0; c < 3; ++c)
        img.pixels[(size_t(y) * side + x) * 3 + c] = float((n[c] + 1) / 2);
    }
  return img;
}

// A sphere filling most of the frame, one directional light from the upper left.
inline render::PreviewSetup sphereSetup(int size) {
  render::PreviewSetup s;
  s.width = s.height = size;
  s.mesh = render::makeSphere(1.0f, 48);
  s.cameraPosition = {0, 0, 3.4f};
  s.fovYDegrees = 38;
  s.lights = {{false, {-0.6f, 0.5f, 0.8f}, {3, 3, 3}}};
  s.ex = 60;
  s.ey = 8;
  s.brushing = 0.3f;
  return s;
}

struct ErrorStats {
  double maxRel = 0;       // over values >= floor
  double maxAbsSmall = 0;  // |g - c| / peak over values below floor
  long compared = 0;
  bool finite = true;
  void add(double gpu, double cpu, double floor, double peak) {
    if (!std::isfinite(gpu)) finite = false;
    if (cpu >= floor) {
      maxRel = std::max(maxRel, std::abs(gpu - cpu) / cpu);
      ++compared;
    } else {
      maxAbsSmall = std::max(maxAbsSmall, std::abs(gpu - cpu) / peak);
    }
  }
};

}  // namespace testgl
