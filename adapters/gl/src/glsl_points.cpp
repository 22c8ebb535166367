// GlslPointEvaluator (glsl_points.h).
#include "gl/glsl_points.h"

#include <fmt/format.h>

#include <stdexcept>
#include <string>

#include "gl/gl_program.h"
#include "gl/shader_sources.h"

namespace render {

namespace {

const char* kVertex = R"(
// A triangle that covers the viewport, from gl_VertexID 0, 1, 2.
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
)";

const char* kFragment = R"(
// One point a texel: R = deformedMdf, G = logZOverU(u, z), B = logAnisoMdf, at h.
uniform sampler2D uH;
uniform sampler2D uN;
layout(location = 0) out vec4 outValue;
void main() {
  ivec2 texel = ivec2(gl_FragCoord.xy);
  vec3 h = texelFetch(uH, texel, 0).xyz;
  vec3 n = texelFetch(uN, texel, 0).xyz;
  float u = h.x * h.x + h.y * h.y;
  outValue = vec4(deformedMdf(MDF_VARIANT, tiltFromNormal(n), h), logZOverU(u, h.z),
                  logAnisoMdf(h.x, h.y, h.z), 1.0);
}
)";

}  // namespace

GlslPointEvaluator::GlslPointEvaluator(const GlApi& gl, const std::vector<mdf::Vec3<float>>& h,
                                       const std::vector<mdf::Vec3<float>>& n)
    : gl_(gl), count_(int(h.size())), height_((int(h.size()) + kWidth - 1) / kWidth) {
  if (h.size() != n.size() || h.empty())
    throw std::invalid_argument("GlslPointEvaluator: h and ñ need the same, non-zero count");
  // Padding texels get h = ñ = (0, 0, 1), a point every variant evaluates.
  std::vector<float> ht(size_t(kWidth) * size_t(height_) * 4, 0.0f), nt(ht.size(), 0.0f);
  for (size_t k = 0; k < size_t(kWidth) * size_t(height_); ++k) ht[k * 4 + 2] = nt[k * 4 + 2] = 1;
  for (size_t k = 0; k < h.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      ht[k * 4 + size_t(c)] = h[k][c];
      nt[k * 4 + size_t(c)] = n[k][c];
    }
  gl.GenTextures(3, tex_);
  upload(tex_[0], ht.data());
  upload(tex_[1], nt.data());
  upload(tex_[2], nullptr);
  gl.GenFramebuffers(1, &fbo_);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo_);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex_[2], 0);
  if (gl.CheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    // No destructor runs for a constructor that throws: free what was made here.
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    gl.DeleteFramebuffers(1, &fbo_);
    gl.DeleteTextures(3, tex_);
    throw std::runtime_error("GLSL point evaluator: the RGBA32F framebuffer is incomplete");
  }
  gl.GenVertexArrays(1, &vao_);
}

GlslPointEvaluator::~GlslPointEvaluator() {
  for (GLuint p : programs_)
    if (p) gl_.DeleteProgram(p);
  gl_.DeleteVertexArrays(1, &vao_);
  gl_.DeleteFramebuffers(1, &fbo_);
  gl_.DeleteTextures(3, tex_);
}

void GlslPointEvaluator::upload(GLuint texture, const float* data) {
  gl_.BindTexture(GL_TEXTURE_2D, texture);
  gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, kWidth, height_, 0, GL_RGBA, GL_FLOAT, data);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
}

std::vector<float> GlslPointEvaluator::evaluate(mdf::Variant v, float ex, float ey) {
  GLuint& prog = programs_[size_t(v)];
  if (!prog)
    prog = buildProgram(gl_, fmt::format("GLSL points, {}", mdf::variantName(v)),
                        {{"points.vert", kVertex}},
                        {{"<defines>", fmt::format("#define MDF_VARIANT {}\n", int(v))},
                         {"mdf.glsl", std::string(shaderSource("mdf.glsl"))},
                         {"points.frag", kFragment}});
  gl_.UseProgram(prog);
  gl_.Uniform2f(gl_.GetUniformLocation(prog, "uLobe"), ex, ey);
  gl_.Uniform1f(gl_.GetUniformLocation(prog, "uLogNorm"), mdf::Lobe<float>(ex, ey).logNorm);
  gl_.Uniform1i(gl_.GetUniformLocation(prog, "uH"), 0);
  gl_.Uniform1i(gl_.GetUniformLocation(prog, "uN"), 1);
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
  gl_.DrawArrays(GL_TRIANGLES, 0, 3);
  gl_.BindVertexArray(0);
  std::vector<float> rgba(size_t(kWidth) * size_t(height_) * 4);
  gl_.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl_.ReadPixels(0, 0, kWidth, height_, GL_RGBA, GL_FLOAT, rgba.data());
  if (const GLenum e = gl_.GetError(); e != GL_NO_ERROR)
    throw std::runtime_error(fmt::format("GLSL point evaluator: GL error 0x{:x}", e));
  rgba.resize(size_t(count_) * 4);
  return rgba;
}

}  // namespace render
