// The shader include of a technique (render/shader_include.h): compiled inside a bare
// program of its own (the vertex and fragment shaders below, not the preview's), it
// renders the preview's image of the same scene and technique within 1e-5; it holds that
// technique's functions alone, and the scene's constants in place of the uniforms.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "gl/gl_program.h"
#include "gl/shader_include.h"
#include "gl_test_support.h"

namespace {

using render::Technique;

constexpr int kSize = 64;
constexpr int kLutUnit = 3;

const char* kVertex = R"(
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec3 aTangent;
uniform mat4 uViewProjection;
out vec3 vPosition;
out vec3 vNormal;
out vec3 vTangent;
void main() {
  vPosition = aPosition;
  vNormal = aNormal;
  vTangent = aTangent;
  gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
)";

// The material frame as the include's header describes it, one directional light.
const char* kFragment = R"(
in vec3 vPosition;
in vec3 vNormal;
in vec3 vTangent;
uniform vec3 uEye;
uniform vec3 uToLight;
uniform vec3 uRadiance;
layout(location = 0) out vec4 outColor;
void main() {
  vec3 n = normalize(vNormal);
  vec3 t = normalize(vTangent - dot(vTangent, n) * n);
  vec3 b = cross(n, t);
  vec3 tm = kMdfbakeBrushing.x * t + kMdfbakeBrushing.y * b;
  vec3 bm = -kMdfbakeBrushing.y * t + kMdfbakeBrushing.x * b;
  vec3 V = normalize(uEye - vPosition);
  vec3 L = normalize(uToLight);
  vec3 v = vec3(dot(V, tm), dot(V, bm), dot(V, n));
  vec3 l = vec3(dot(L, tm), dot(L, bm), dot(L, n));
  vec3 sn = vec3(0.0, 0.0, 1.0);
  outColor = vec4(mdfbakeSpecular(sn, l, v) * uRadiance * max(dot(sn, l), 0.0), 1.0);
}
)";

// The image of the bare program (row 0 on top, RGB), drawn with the include `include`.
render::FloatImage renderBare(const render::GlApi& gl, const render::PreviewSetup& s,
                              const std::string& include, const mdf::LutImage* lut) {
  const GLuint program =
      render::buildProgram(gl, "bare include program", {{"bare.vert", kVertex}},
                           {{"include.glsl", include}, {"bare.frag", kFragment}});
  GLuint vao = 0, vbo = 0, ibo = 0, fbo = 0, color = 0, depth = 0, lutTex = 0;
  gl.GenVertexArrays(1, &vao);
  gl.BindVertexArray(vao);
  gl.GenBuffers(1, &vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
  gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(s.mesh.vertices.size() * sizeof(float)),
                s.mesh.vertices.data(), GL_STATIC_DRAW);
  gl.GenBuffers(1, &ibo);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(s.mesh.indices.size() * sizeof(uint32_t)),
                s.mesh.indices.data(), GL_STATIC_DRAW);
  const GLsizei stride = render::Mesh::kFloatsPerVertex * sizeof(float);
  for (GLuint k = 0; k < 3; ++k) {
    gl.EnableVertexAttribArray(k);
    gl.VertexAttribPointer(k, 3, GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(size_t(3 * k) * sizeof(float)));
  }
  gl.GenFramebuffers(1, &fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
  gl.GenTextures(1, &color);
  gl.BindTexture(GL_TEXTURE_2D, color);
  gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, s.width, s.height, 0, GL_RGBA, GL_FLOAT, nullptr);
  gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, color, 0);
  const GLenum buffer = GL_COLOR_ATTACHMENT0;
  gl.DrawBuffers(1, &buffer);
  gl.GenRenderbuffers(1, &depth);
  gl.BindRenderbuffer(GL_RENDERBUFFER, depth);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, s.width, s.height);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
  if (lut) {
    // As the header says: GL_R32F (GL_RGB32F for warp), row 0 at texel row 0, NEAREST.
    const int side = int(lut->layout.side());
    gl.GenTextures(1, &lutTex);
    gl.ActiveTexture(GL_TEXTURE0 + kLutUnit);
    gl.BindTexture(GL_TEXTURE_2D, lutTex);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    const bool one = lut->channels == 1;
    gl.TexImage2D(GL_TEXTURE_2D, 0, GLint(one ? GL_R32F : GL_RGB32F), side, side, 0,
                  one ? GL_RED : GL_RGB, GL_FLOAT, lut->pixels.data());
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.ActiveTexture(GL_TEXTURE0);
  }
  gl.Viewport(0, 0, s.width, s.height);
  const float zero[4] = {0, 0, 0, 1};
  gl.ClearBufferfv(GL_COLOR, 0, zero);
  gl.Clear(GL_DEPTH_BUFFER_BIT);
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_CULL_FACE);
  gl.UseProgram(program);
  const glm::mat4 view = glm::lookAt(s.cameraPosition, s.cameraTarget, s.cameraUp);
  const glm::mat4 proj = glm::perspective(glm::radians(s.fovYDegrees),
                                          float(s.width) / float(s.height), 0.01f, 100.0f);
  const glm::mat4 viewProj = proj * view;
  gl.UniformMatrix4fv(gl.GetUniformLocation(program, "uViewProjection"), 1, GL_FALSE,
                      glm::value_ptr(viewProj));
  gl.Uniform3fv(gl.GetUniformLocation(program, "uEye"), 1, glm::value_ptr(s.cameraPosition));
  gl.Uniform3fv(gl.GetUniformLocation(program, "uToLight"), 1,
                glm::value_ptr(s.lights[0].position));
  gl.Uniform3fv(gl.GetUniformLocation(program, "uRadiance"), 1,
                glm::value_ptr(s.lights[0].radiance));
  gl.DrawElements(GL_TRIANGLES, GLsizei(s.mesh.indices.size()), GL_UNSIGNED_INT, nullptr);
  gl.Finish();
  std::vector<float> rgba(size_t(s.width) * s.height * 4);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
  gl.ReadPixels(0, 0, s.width, s.height, GL_RGBA, GL_FLOAT, rgba.data());
  EXPECT_EQ(gl.GetError(), GLenum(GL_NO_ERROR));
  render::FloatImage out;
  out.width = s.width;
  out.height = s.height;
  out.channels = 3;
  out.pixels.resize(size_t(s.width) * s.height * 3);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      for (int c = 0; c < 3; ++c)
        out.pixels[(size_t(y) * s.width + x) * 3 + c] =
            rgba[(size_t(s.height - 1 - y) * s.width + x) * 4 + c];
  gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
  gl.BindVertexArray(0);
  gl.DeleteProgram(program);
  GLuint textures[] = {color, lutTex};
  gl.DeleteTextures(2, textures);
  gl.DeleteRenderbuffers(1, &depth);
  gl.DeleteFramebuffers(1, &fbo);
  gl.DeleteBuffers(1, &vbo);
  gl.DeleteBuffers(1, &ibo);
  gl.DeleteVertexArrays(1, &vao);
  return out;
}

class ShaderInclude : public ::testing::TestWithParam<Technique> {};

TEST_P(ShaderInclude, BareProgramRendersThePreviewsImage) {
  const Technique t = GetParam();
  auto ctx = render::createGlContext(render::GlBackend::Auto);
  render::PreviewSetup s = testgl::sphereSetup(kSize);
  s.lutVariant = t == Technique::LutWarp ? mdf::Variant::MdfJacobian : mdf::Variant::Mdf;
  mdf::LutImage lut;
  if (t == Technique::LutMdf) {
    lut = mdf::tabulate(mdf::LutContent::Mdf, s.lutVariant, {double(s.ex), double(s.ey)}, {8, 32});
    s.lutMdf = &lut;
  }
  if (t == Technique::LutWarp) {
    lut = mdf::tabulate(mdf::LutContent::Warp, s.lutVariant, {}, {8, 32});
    s.lutWarp = &lut;
  }
  const bool isLut = t == Technique::LutMdf || t == Technique::LutWarp;
  render::FloatImage ref;
  {
    render::PreviewRenderer r(*ctx, s);
    r.render(t);
    ref = r.readColor();
  }
  render::ShaderIncludeSpec spec;
  spec.technique = t;
  spec.ex = s.ex;
  spec.ey = s.ey;
  spec.f0 = s.f0;
  spec.brushing = s.brushing;
  spec.lutVariant = s.lutVariant;
  spec.lutLayout = lut.layout;
  spec.lutBinding = kLutUnit;
  const std::string include = render::shaderInclude(spec);
  const render::FloatImage bare = renderBare(ctx->gl(), s, include, isLut ? &lut : nullptr);

  double peak = 0;
  for (float x : ref.pixels) peak = std::max(peak, double(x));
  ASSERT_GT(peak, 0) << "nothing lit: the test scene is wrong";
  double worst = 0;
  long lit = 0;
  for (size_t k = 0; k < ref.pixels.size(); ++k) {
    const double a = ref.pixels[k], b = bare.pixels[k];
    ASSERT_TRUE(std::isfinite(b)) << "value " << k;
    worst = std::max(worst, std::abs(a - b) / std::max(std::abs(a), 1e-3 * peak));
    if (a >= 1e-3 * peak) ++lit;
  }
  std::printf(
      "[shader-include] %s: %zu bytes, max relative difference to the preview %.3g over %ld "
      "values\n",
      std::string(render::techniqueName(t)).c_str(), include.size(), worst, lit);
  EXPECT_GT(lit, 300);
  EXPECT_LE(worst, 1e-5);
}

std::string paramName(const ::testing::TestParamInfo<Technique>& info) {
  std::string name(render::techniqueName(info.param));
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(PerPixelTechniques, ShaderInclude,
                         ::testing::Values(Technique::Aniso, Technique::Nmap, Technique::Frame,
                                           Technique::Mdf, Technique::MdfJacobian,
                                           Technique::Mobius, Technique::GltfAniso,
                                           Technique::LutMdf, Technique::LutWarp),
                         paramName);

// Only the technique's functions: each include lacks the other variants' (and a non-LUT
// one the table's), and has the constants, not the preview's uniforms.
TEST(ShaderInclude, HoldsTheTechniquesFunctionsAndConstantsAlone) {
  render::ShaderIncludeSpec spec;
  spec.ex = 120;
  spec.ey = 30;
  spec.f0 = {0.9f, 0.6f, 0.3f};
  const std::map<Technique, std::vector<std::string>> own = {
      {Technique::Aniso, {"anisoMdf("}},
      {Technique::Frame, {"shadingFrameFromTilt(", "frameVariantMdf("}},
      {Technique::Mdf, {"radialPreimage("}},
      {Technique::Mobius, {"inverseMobiusWarpWithJacobian(", "mobiusMdf("}},
      {Technique::GltfAniso, {"ggxAnisoD(", "ggxAnisoV(", "gltfBrdfD(", "clampedCosine("}}};
  const std::vector<std::string> others = {"nmapMdf(",   "radialJacobianFactor(",
                                           "mobiusMdf(", "gltfAnisoMdf(",
                                           "lookupLut(", "frameVariantMdf("};
  for (const auto& [t, mine] : own) {
    spec.technique = t;
    const std::string inc = render::shaderInclude(spec);
    for (const std::string& f : mine)
      EXPECT_NE(inc.find(f), std::string::npos) << techniqueName(t) << " " << f;
    for (const std::string& f : others) {
      if (std::find(mine.begin(), mine.end(), f) == mine.end()) {
        EXPECT_EQ(inc.find(f), std::string::npos) << techniqueName(t) << " holds " << f;
      }
    }
    EXPECT_NE(inc.find("const vec2 uLobe = vec2(120.0, 30.0);"), std::string::npos) << inc;
    EXPECT_NE(inc.find("const vec3 uF0 = vec3(0.899999976, 0.600000024, 0.300000012);"),
              std::string::npos);
    EXPECT_EQ(inc.find("uniform vec2 uLobe"), std::string::npos);
    EXPECT_EQ(inc.find("#if"), std::string::npos) << "a conditional left unresolved";
    EXPECT_NE(inc.find("mdfbakeSpecular(vec3 n, vec3 l, vec3 v)"), std::string::npos);
  }
  spec.technique = Technique::LutMdf;
  spec.lutLayout = {16, 64};
  spec.lutBinding = 5;
  const std::string inc = render::shaderInclude(spec);
  EXPECT_NE(inc.find("layout(binding = 5) uniform sampler2D uLut;"), std::string::npos) << inc;
  EXPECT_NE(inc.find("#define MDF_LUT_M 16"), std::string::npos);
  EXPECT_NE(inc.find("#define MDF_LUT_N 64"), std::string::npos);
  EXPECT_NE(inc.find("1024 x 1024 texels"), std::string::npos);
  EXPECT_EQ(inc.find("radialPreimage("), std::string::npos)
      << "the LUT's include evaluates no warp";
  spec.technique = Technique::Gouraud;
  EXPECT_THROW(render::shaderInclude(spec), std::invalid_argument);
}

}  // namespace
