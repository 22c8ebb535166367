// The shader include of a technique (render/shader_include.h): compiled inside a bare
// program of its own (the vertex and fragment shaders below, not the preview's), it
// renders the preview's image of the same scene and technique within 1e-5; it holds that
// technique's functions alone, and the scene's constants in place of the uniforms. Its
// filtered form (MATH.md section 16), with the moments' mips bound as its header says,
// renders the preview's filtered image.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <map>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "gl/gl_program.h"
#include "gl/shader_include.h"
#include "gl_test_support.h"
#include "scratch/mips.h"

namespace {

using render::Technique;

constexpr int kIncludeSide = 64;
constexpr int kLutUnit = 3;
constexpr int kMomentsUnit = 5;

const char* kVertex = R"(
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec3 aTangent;
layout(location = 3) in vec2 aUv;
uniform mat4 uViewProjection;
out vec3 vPosition;
out vec3 vNormal;
out vec3 vTangent;
out vec2 vUv;
void main() {
  vPosition = aPosition;
  vNormal = aNormal;
  vTangent = aTangent;
  vUv = aUv;
  gl_Position = uViewProjection * vec4(aPosition, 1.0);
}
)";

// The material frame as the include's header describes it, one directional light; the
// shading of either program's main().
const char* kMaterialFrame = R"(
in vec3 vPosition;
in vec3 vNormal;
in vec3 vTangent;
in vec2 vUv;
uniform vec3 uEye;
uniform vec3 uToLight;
uniform vec3 uRadiance;
uniform vec2 uTiling;
layout(location = 0) out vec4 outColor;
void materialVectors(out vec3 l, out vec3 v) {
  vec3 n = normalize(vNormal);
  vec3 t = normalize(vTangent - dot(vTangent, n) * n);
  vec3 b = cross(n, t);
  vec3 tm = kMdfbakeBrushing.x * t + kMdfbakeBrushing.y * b;
  vec3 bm = -kMdfbakeBrushing.y * t + kMdfbakeBrushing.x * b;
  vec3 V = normalize(uEye - vPosition);
  vec3 L = normalize(uToLight);
  v = vec3(dot(V, tm), dot(V, bm), dot(V, n));
  l = vec3(dot(L, tm), dot(L, bm), dot(L, n));
}
)";
const char* kFragment = R"(
void main() {
  vec3 l, v;
  materialVectors(l, v);
  vec3 sn = vec3(0.0, 0.0, 1.0);
  outColor = vec4(mdfbakeSpecular(sn, l, v) * uRadiance * max(dot(sn, l), 0.0), 1.0);
}
)";
// The filtered form at the map's coordinates.
const char* kFilteredFragment = R"(
void main() {
  vec3 l, v, sn;
  materialVectors(l, v);
  vec3 f = mdfbakeSpecularFiltered(vUv * uTiling, l, v, sn);
  outColor = vec4(f * uRadiance * max(dot(sn, l), 0.0), 1.0);
}
)";

// Two textures of every level of `chain`'s moments, as the filtered include's header
// says: RGBA = E[sx], E[sy], E[sx²], E[sy²] on unit kMomentsUnit, R = E[sx sy] on the next.
std::array<GLuint, 2> bindMoments(const render::GlApi& gl,
                                  const std::vector<scratch::SurfaceMap>& chain) {
  std::array<GLuint, 2> tex = {0, 0};
  gl.GenTextures(2, tex.data());
  for (int k = 0; k < 2; ++k) {
    gl.ActiveTexture(GLenum(GL_TEXTURE0 + kMomentsUnit + k));
    gl.BindTexture(GL_TEXTURE_2D, tex[size_t(k)]);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    for (size_t l = 0; l < chain.size(); ++l) {
      const size_t texels = size_t(chain[l].width) * chain[l].height;
      std::vector<float> data;
      for (size_t p = 0; p < texels; ++p)
        for (int c = k == 0 ? 0 : 4; c < (k == 0 ? 4 : 5); ++c)
          data.push_back(chain[l].moments[5 * p + size_t(c)]);
      gl.TexImage2D(GL_TEXTURE_2D, GLint(l), GLint(k == 0 ? GL_RGBA32F : GL_R32F), chain[l].width,
                    chain[l].height, 0, k == 0 ? GL_RGBA : GL_RED, GL_FLOAT, data.data());
    }
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, GLint(chain.size() - 1));
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
  }
  gl.ActiveTexture(GL_TEXTURE0);
  return tex;
}

// The include's material and technique as the preview setup `s` has them.
render::ShaderIncludeSpec specOf(const render::PreviewSetup& s, Technique t) {
  render::ShaderIncludeSpec spec;
  spec.technique = t;
  spec.ex = s.ex;
  spec.ey = s.ey;
  spec.f0 = s.f0;
  spec.brushing = s.brushing;
  return spec;
}

// The image of the bare program (row 0 on top, RGB), drawn with the include `include`.
// With `moments`, the filtered form's program (kFilteredFragment) and their textures.
render::FloatImage renderBare(const render::GlApi& gl, const render::PreviewSetup& s,
                              const std::string& include, const mdf::LutImage* lut,
                              const std::vector<scratch::SurfaceMap>* moments = nullptr) {
  const GLuint program =
      render::buildProgram(gl, "bare include program", {{"bare.vert", kVertex}},
                           {{"include.glsl", include},
                            {"frame.frag", kMaterialFrame},
                            {"bare.frag", moments ? kFilteredFragment : kFragment}});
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
  gl.EnableVertexAttribArray(3);  // Mesh: the uv after position, normal, tangent + sign
  gl.VertexAttribPointer(3, 2, GL_FLOAT, GL_FALSE, stride,
                         reinterpret_cast<const void*>(size_t(10) * sizeof(float)));
  std::array<GLuint, 2> momentTextures = {0, 0};
  if (moments) momentTextures = bindMoments(gl, *moments);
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
  if (moments) gl.Uniform2f(gl.GetUniformLocation(program, "uTiling"), s.tiling.x, s.tiling.y);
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
  GLuint textures[] = {color, lutTex, momentTextures[0], momentTextures[1]};
  gl.DeleteTextures(4, textures);
  gl.DeleteRenderbuffers(1, &depth);
  gl.DeleteFramebuffers(1, &fbo);
  gl.DeleteBuffers(1, &vbo);
  gl.DeleteBuffers(1, &ibo);
  gl.DeleteVertexArrays(1, &vao);
  return out;
}

// The largest difference of `bare` to `ref` relative to each value (at least 1e-3 of the
// peak); `lit` receives the count of values above that floor.
double maxRelativeDifference(const render::FloatImage& ref, const render::FloatImage& bare,
                             long& lit) {
  double peak = 0;
  for (float x : ref.pixels) peak = std::max(peak, double(x));
  EXPECT_GT(peak, 0) << "nothing lit: the test scene is wrong";
  double worst = 0;
  lit = 0;
  for (size_t k = 0; k < ref.pixels.size(); ++k) {
    const double a = ref.pixels[k], b = bare.pixels[k];
    EXPECT_TRUE(std::isfinite(b)) << "value " << k;
    worst = std::max(worst, std::abs(a - b) / std::max(std::abs(a), 1e-3 * peak));
    if (a >= 1e-3 * peak) ++lit;
  }
  return worst;
}

class ShaderInclude : public ::testing::TestWithParam<Technique> {};

TEST_P(ShaderInclude, BareProgramRendersThePreviewsImage) {
  const Technique t = GetParam();
  auto ctx = render::createGlContext(render::GlBackend::Auto);
  render::PreviewSetup s = testgl::sphereSetup(kIncludeSide);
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
  render::ShaderIncludeSpec spec = specOf(s, t);
  spec.lutVariant = s.lutVariant;
  spec.lutLayout = lut.layout;
  spec.lutBinding = kLutUnit;
  const std::string include = render::shaderInclude(spec);
  const render::FloatImage bare = renderBare(ctx->gl(), s, include, isLut ? &lut : nullptr);

  long lit = 0;
  const double worst = maxRelativeDifference(ref, bare, lit);
  std::printf(
      "[shader-include] %s: %zu bytes, max relative difference to the preview %.3g over %ld "
      "values\n",
      std::string(render::techniqueName(t)).c_str(), include.size(), worst, lit);
  EXPECT_GT(lit, 300);
  EXPECT_LE(worst, 1e-5);
}

std::string includeName(const ::testing::TestParamInfo<Technique>& info) {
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
                         includeName);

// The slope moments of a map of bumps with a spread inside each texel (level 0 has a
// covariance, as a surface's sub-texel moments), and their mips (MATH.md 10.5).
std::vector<scratch::SurfaceMap> spreadBumpMoments(int side) {
  const render::FloatImage map = testgl::bumpNormalMap(side);
  scratch::SurfaceMap base;
  base.width = base.height = side;
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x) {
      const float* c = &map.pixels[(size_t(y) * side + x) * 3];
      const double n[3] = {2.0 * c[0] - 1, 2.0 * c[1] - 1, 2.0 * c[2] - 1};
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (double k : n) base.normal.push_back(float(k / len));
      const double sx = n[0] / n[2], sy = n[1] / n[2];
      const double vx = 0.02 * (1.2 + std::sin(0.7 * x)), vy = 0.01 * (1.5 + std::cos(0.5 * y));
      const double cxy = 0.4 * std::sqrt(vx * vy) * std::sin(0.3 * (x + y));
      for (double m : {sx, sy, sx * sx + vx, sy * sy + vy, sx * sy + cxy})
        base.moments.push_back(float(m));
    }
  return scratch::surfaceMips(base);
}

class FilteredShaderInclude : public ::testing::TestWithParam<Technique> {};

// A plane seen at a slant, the map tiled 3 times (footprints from under one texel to
// several), one light: the include's filtered form with the moments bound as its header
// says renders the preview's filtered technique.
TEST_P(FilteredShaderInclude, BareProgramRendersThePreviewsFilteredImage) {
  const Technique t = GetParam();
  auto ctx = render::createGlContext(render::GlBackend::Auto);
  render::PreviewSetup s;
  s.width = s.height = kIncludeSide;
  s.mesh = render::makePlane(2.0f, 4);
  s.cameraPosition = {0, -1.9f, 1.6f};
  s.fovYDegrees = 50;
  s.lights = {{false, {-0.3f, 0.6f, 0.8f}, {3, 3, 3}}};
  s.ex = 120;
  s.ey = 12;
  s.brushing = 0.4f;
  const render::FloatImage map = testgl::bumpNormalMap(32);
  const std::vector<scratch::SurfaceMap> chain = spreadBumpMoments(32);
  render::FloatImage given;
  given.width = given.height = 32;
  given.channels = 5;
  given.pixels = chain[0].moments;
  s.normalMap = &map;
  s.slopeMoments = &given;
  s.filtered = true;
  s.tiling = {3, 3};
  render::FloatImage ref;
  {
    render::PreviewRenderer r(*ctx, s);
    r.render(t, mdf::Filter::Moments);
    ref = r.readColor();
  }
  render::ShaderIncludeSpec spec = specOf(s, t);
  spec.filtered = true;
  spec.momentsBinding = kMomentsUnit;
  const std::string include = render::shaderInclude(spec);
  EXPECT_NE(include.find(fmt::format("layout(binding = {}) uniform sampler2D uMomentsXy;",
                                     kMomentsUnit + 1)),
            std::string::npos);
  EXPECT_EQ(include.find("#if"), std::string::npos) << "a conditional left unresolved";
  const render::FloatImage bare = renderBare(ctx->gl(), s, include, nullptr, &chain);
  long lit = 0;
  const double worst = maxRelativeDifference(ref, bare, lit);
  std::printf("[shader-include] %s filtered: %zu bytes, max relative difference %.3g over %ld\n",
              std::string(render::techniqueName(t)).c_str(), include.size(), worst, lit);
  EXPECT_GT(lit, 300);
  EXPECT_LE(worst, 1e-3);  // the GLSL tolerance (mdf.glsl's header)
}

INSTANTIATE_TEST_SUITE_P(FilteredForms, FilteredShaderInclude,
                         ::testing::Values(Technique::Nmap, Technique::Frame, Technique::Mdf,
                                           Technique::MdfJacobian, Technique::Mobius,
                                           Technique::GltfAniso),
                         includeName);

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
  spec.technique = Technique::Aniso;
  spec.filtered = true;
  EXPECT_THROW(render::shaderInclude(spec), std::invalid_argument);
}

}  // namespace
