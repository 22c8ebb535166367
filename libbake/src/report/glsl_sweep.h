// The stability sweep of MATH.md section 8 in GLSL, through the preview's shader code:
// shaders/mdf.glsl's deformedMdf (what preview.frag shades with) evaluated by a fragment
// shader at the sweep's points, one texel a point, one draw per lobe, and compared with
// libmdf in double and in float on the same float inputs.
//
// The evaluation is adapters/gl's GlslPointEvaluator (gl/glsl_points.h), which the GLSL
// tests of tests/render use too.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gl/gl_context.h"

namespace bake {

struct GlslVariantStability {
  std::string variant;
  uint64_t cases = 0;
  uint64_t nonFinite = 0;  // NaN or Inf from the GLSL (must be 0)
  uint64_t negative = 0;   // D < 0 from the GLSL (must be 0)
  // The floored relative error of stability.h against libmdf double, off the rim and on
  // it (h.z of q under kRimZ), with the cases that gave them.
  double worstVsDouble = 0, worstVsDoubleRim = 0;
  std::string worstCase, worstCaseRim;
  // The same measure of libmdf float against double on these inputs (off the rim): what
  // float arithmetic does on the CPU, for comparison.
  double worstCpuFloatVsDouble = 0;
};

struct GlslStabilityReport {
  std::string gl;  // the context's description
  std::vector<GlslVariantStability> variants;
  std::string description;
};

// h = the unit vector over the case's q (its z from q in double, rounded to float), ñ =
// (Δ, ñ.z); the tilt is Tilt::fromNormal(ñ) on both sides (the preview's tiltFromNormal).
// The context must be current. Throws render::GlShaderError or std::runtime_error on GL
// failures.
GlslStabilityReport runGlslStabilitySweep(render::GlContext& context);

}  // namespace bake
