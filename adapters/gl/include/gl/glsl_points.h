// shaders/mdf.glsl evaluated at a list of points: one texel a point, one draw a call.
// What the GLSL tests (tests/render/test_glsl_stiff.cpp) and the report's GLSL stability
// sweep (libbake/src/report/glsl_sweep.cpp) compare with libmdf. For each point (h, ñ), in the
// base tangent frame, the fragment shader writes
//   R = deformedMdf(variant, tiltFromNormal(ñ), h)   (what preview.frag shades with)
//   G = logZOverU(h.x² + h.y², h.z)                  (the L(u) of the stable log form)
//   B = logAnisoMdf(h.x, h.y, h.z)                   (log D of the base lobe)
#pragma once

#include <array>
#include <vector>

#include "gl/gl_api.h"
#include "mdf/variants.h"

namespace render {

class GlslPointEvaluator {
 public:
  // The points' h and ñ (float, as a texture holds them); the same count of each.
  GlslPointEvaluator(const GlApi& gl, const std::vector<mdf::Vec3<float>>& h,
                     const std::vector<mdf::Vec3<float>>& n);
  ~GlslPointEvaluator();
  GlslPointEvaluator(const GlslPointEvaluator&) = delete;
  GlslPointEvaluator& operator=(const GlslPointEvaluator&) = delete;

  // R, G, B of every point (4 floats a point, A = 1), for the variant and the lobe. The
  // program of a variant is built at its first use (a compile error throws with the log).
  std::vector<float> evaluate(mdf::Variant v, float ex, float ey);

 private:
  static constexpr int kWidth = 256;  // texels a row of the point textures
  void upload(GLuint texture, const float* data);

  const GlApi& gl_;
  int count_, height_;
  GLuint tex_[3] = {}, fbo_ = 0, vao_ = 0;
  std::array<GLuint, mdf::kAllVariants.size()> programs_{};
};

}  // namespace render
