// The GLSL stability sweep (glsl_sweep.h).
#include "report/glsl_sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mdf/variants.h"
#include "render/gl_program.h"
#include "render/shader_sources.h"
#include "report/stability.h"

namespace cli {

namespace {

constexpr int kWidth = 256;  // texels a row of the point textures

const char* kVertex = R"(
// A triangle over the viewport, from the indices 0, 1, 2.
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

const char* kFragment = R"(
// One point a texel: R = deformedMdf(MDF_VARIANT, tiltFromNormal(n), h) (mdf.glsl), the
// function preview.frag shades with.
uniform sampler2D uH;
uniform sampler2D uN;
layout(location = 0) out vec4 outValue;
void main() {
  ivec2 texel = ivec2(gl_FragCoord.xy);
  vec3 h = texelFetch(uH, texel, 0).xyz;
  vec3 n = texelFetch(uN, texel, 0).xyz;
  outValue = vec4(deformedMdf(MDF_VARIANT, tiltFromNormal(n), h), 0.0, 0.0, 1.0);
}
)";

// The GL objects of one sweep: the points' h and ñ as RGBA32F textures, an RGBA32F
// target, a VAO and the three indices of the covering triangle.
class PointPass {
 public:
  PointPass(const render::GlApi& gl, const std::vector<float>& h, const std::vector<float>& n,
            int count)
      : gl_(gl), height_((count + kWidth - 1) / kWidth) {
    gl.GenTextures(3, tex_);
    upload(tex_[0], h.data());
    upload(tex_[1], n.data());
    upload(tex_[2], nullptr);
    gl.GenFramebuffers(1, &fbo_);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex_[2], 0);
    if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("GLSL sweep: the RGBA32F framebuffer is incomplete");
    gl.GenVertexArrays(1, &vao_);
    gl.BindVertexArray(vao_);
    const GLuint indices[3] = {0, 1, 2};
    gl.GenBuffers(1, &ibo_);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo_);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, sizeof indices, indices, GL_STATIC_DRAW);
    gl.BindVertexArray(0);
  }
  ~PointPass() {
    gl_.DeleteBuffers(1, &ibo_);
    gl_.DeleteVertexArrays(1, &vao_);
    gl_.DeleteFramebuffers(1, &fbo_);
    gl_.DeleteTextures(3, tex_);
  }
  PointPass(const PointPass&) = delete;
  PointPass& operator=(const PointPass&) = delete;

  // The R channel of every texel, for `program` with the lobe set.
  std::vector<float> draw(GLuint program, float ex, float ey) {
    gl_.UseProgram(program);
    gl_.Uniform2f(gl_.GetUniformLocation(program, "uLobe"), ex, ey);
    gl_.Uniform1f(gl_.GetUniformLocation(program, "uLogNorm"), mdf::Lobe<float>(ex, ey).logNorm);
    gl_.Uniform1i(gl_.GetUniformLocation(program, "uH"), 0);
    gl_.Uniform1i(gl_.GetUniformLocation(program, "uN"), 1);
    gl_.ActiveTexture(GL_TEXTURE0);
    gl_.BindTexture(GL_TEXTURE_2D, tex_[0]);
    gl_.ActiveTexture(GL_TEXTURE1);
    gl_.BindTexture(GL_TEXTURE_2D, tex_[1]);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
    const GLenum buffer = GL_COLOR_ATTACHMENT0;
    gl_.DrawBuffers(1, &buffer);
    gl_.Viewport(0, 0, kWidth, height_);
    gl_.Disable(GL_DEPTH_TEST);
    gl_.Disable(GL_BLEND);
    gl_.BindVertexArray(vao_);
    gl_.DrawElements(GL_TRIANGLES, 3, GL_UNSIGNED_INT, nullptr);
    gl_.BindVertexArray(0);
    std::vector<float> rgba(size_t(kWidth) * height_ * 4);
    gl_.ReadBuffer(GL_COLOR_ATTACHMENT0);
    gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
    gl_.ReadPixels(0, 0, kWidth, height_, GL_RGBA, GL_FLOAT, rgba.data());
    if (const GLenum e = gl_.GetError(); e != GL_NO_ERROR)
      throw std::runtime_error(fmt::format("GLSL sweep: GL error 0x{:x}", e));
    std::vector<float> r(size_t(kWidth) * height_);
    for (size_t k = 0; k < r.size(); ++k) r[k] = rgba[k * 4];
    return r;
  }

 private:
  void upload(GLuint t, const float* data) {
    gl_.BindTexture(GL_TEXTURE_2D, t);
    gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kWidth, height_, 0, GL_RGBA, GL_FLOAT, data);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  }

  const render::GlApi& gl_;
  int height_;
  GLuint tex_[3] = {}, fbo_ = 0, vao_ = 0, ibo_ = 0;
};

}  // namespace

GlslStabilityReport runGlslStabilitySweep(render::GlContext& context) {
  const render::GlApi& gl = context.gl();
  GlslStabilityReport out;
  out.gl = context.description();
  const std::vector<SweepCase> cases = stabilitySweepCases();
  // Every lobe has the same points in the same order (stability.h): the first lobe's
  // cases are the points, and case k of lobe j is cases[j * perLobe + k].
  size_t perLobe = 0;
  while (perLobe < cases.size() && cases[perLobe].ex == cases[0].ex &&
         cases[perLobe].ey == cases[0].ey)
    ++perLobe;
  if (perLobe == 0 || cases.size() % perLobe != 0)
    throw std::logic_error("GLSL sweep: the sweep's lobes do not share one point set");
  const size_t lobes = cases.size() / perLobe;
  const int height = int((perLobe + kWidth - 1) / kWidth);
  std::vector<float> h(size_t(kWidth) * height * 4, 0.0f), n(h.size(), 0.0f);
  std::vector<mdf::Vec3<float>> hf(perLobe), nf(perLobe);
  for (size_t k = 0; k < size_t(kWidth) * height; ++k) h[k * 4 + 2] = n[k * 4 + 2] = 1;  // padding
  for (size_t k = 0; k < perLobe; ++k) {
    const SweepCase& c = cases[k];
    const double qx = c.qx, qy = c.qy;
    hf[k] = mdf::Vec3<float>(c.qx, c.qy, float(std::sqrt(std::max(0.0, (1 - qx * qx) - qy * qy))));
    nf[k] = mdf::Vec3<float>(c.dx, c.dy, c.nz);
    for (int i = 0; i < 3; ++i) {
      h[k * 4 + i] = hf[k][i];
      n[k * 4 + i] = nf[k][i];
    }
  }
  PointPass pass(gl, h, n, int(perLobe));
  for (mdf::Variant v : mdf::kAllVariants) {
    GlslVariantStability s;
    s.variant = std::string(mdf::variantName(v));
    const std::string defines = fmt::format("#define MDF_VARIANT {}\n", int(v));
    const GLuint program = render::buildProgram(
        gl, fmt::format("report GLSL sweep, {}", s.variant), {{"sweep.vert", kVertex}},
        {{"<defines>", defines},
         {"mdf.glsl", std::string(render::shaderSource("mdf.glsl"))},
         {"sweep.frag", kFragment}});
    try {
      for (size_t j = 0; j < lobes; ++j) {
        const SweepCase& first = cases[j * perLobe];
        const std::vector<float> g = pass.draw(program, first.ex, first.ey);
        const mdf::Lobe<double> ld(first.ex, first.ey);
        const mdf::Lobe<float> lf(first.ex, first.ey);
        std::vector<double> d(perLobe);
        // The peak of the floor: per (lobe, Δ) group, as in the CPU sweep.
        std::vector<double> peak(perLobe, 0.0);
        for (size_t k = 0; k < perLobe; ++k)
          d[k] = mdf::deformedMdf(v, ld, mdf::Tilt<double>::fromNormal(mdf::Vec3<double>(nf[k])),
                                  mdf::Vec3<double>(hf[k]));
        for (size_t k = 0; k < perLobe;) {
          size_t e = k;
          double p = 0;
          while (e < perLobe && cases[e].group == cases[k].group)
            p = std::max(p, std::isfinite(d[e]) ? d[e] : 0), ++e;
          std::fill(peak.begin() + long(k), peak.begin() + long(e), p);
          k = e;
        }
        for (size_t k = 0; k < perLobe; ++k) {
          ++s.cases;
          const SweepCase& c = cases[j * perLobe + k];
          if (!std::isfinite(g[k])) {
            ++s.nonFinite;
            continue;
          }
          if (g[k] < 0) ++s.negative;
          if (!std::isfinite(d[k]) || !(peak[k] > 0)) continue;
          const double rel = flooredRelativeError(g[k], d[k], peak[k]);
          const double qz2 = 1 - (double(c.qx) * c.qx + double(c.qy) * c.qy);
          const std::string where = [&] {
            return describeSweepCase(c) + fmt::format(" D={:.3g} peak={:.3g}", d[k], peak[k]);
          }();
          if (qz2 < kRimZ * kRimZ) {
            if (rel > s.worstVsDoubleRim) s.worstVsDoubleRim = rel, s.worstCaseRim = where;
            continue;
          }
          if (rel > s.worstVsDouble) s.worstVsDouble = rel, s.worstCase = where;
          const float f = mdf::deformedMdf(v, lf, mdf::Tilt<float>::fromNormal(nf[k]), hf[k]);
          if (std::isfinite(f))
            s.worstCpuFloatVsDouble =
                std::max(s.worstCpuFloatVsDouble, flooredRelativeError(f, d[k], peak[k]));
        }
      }
    } catch (...) {
      gl.DeleteProgram(program);
      throw;
    }
    gl.DeleteProgram(program);
    out.variants.push_back(s);
  }
  out.description = fmt::format(
      "The same {} cases per variant through shaders/mdf.glsl's deformedMdf (the function "
      "preview.frag shades "
      "with) in a fragment shader, one texel a point, on {}: h the unit vector over q, ñ = (Δ, "
      "ñ.z), the tilt "
      "tiltFromNormal(ñ) (libmdf: Tilt::fromNormal), against libmdf double on the same float "
      "inputs with the "
      "floored measure above; libmdf float on these inputs for comparison.",
      perLobe * lobes, out.gl);
  return out;
}

}  // namespace cli
