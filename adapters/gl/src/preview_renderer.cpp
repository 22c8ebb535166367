#include "gl/preview_renderer.h"

#include <fmt/format.h>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "files/input_file.h"
#include "gl/gl_program.h"
#include "gl/shader_include.h"
#include "gl/shader_sources.h"
#include "mdf/aniso.h"
#include "scratch/mips.h"
#include "scratch/pits.h"

namespace render {

std::string_view techniqueName(Technique t) {
  switch (t) {
    case Technique::Gouraud:
      return "gouraud";
    case Technique::Aniso:
      return "aniso";
    case Technique::Nmap:
      return "nmap";
    case Technique::Frame:
      return "frame";
    case Technique::Mdf:
      return "mdf";
    case Technique::MdfJacobian:
      return "mdf-jacobian";
    case Technique::Mobius:
      return "mobius";
    case Technique::GltfAniso:
      return "gltf-aniso";
    case Technique::LutMdf:
      return "lut-mdf";
    case Technique::LutWarp:
      return "lut-warp";
  }
  return "?";
}

std::optional<Technique> parseTechnique(std::string_view name) {
  for (Technique t : kAllTechniques)
    if (techniqueName(t) == name) return t;
  return std::nullopt;
}

std::optional<mdf::Variant> techniqueVariant(Technique t, mdf::Variant lutVariant) {
  switch (t) {
    case Technique::Gouraud:
      return std::nullopt;
    case Technique::Aniso:
      return mdf::Variant::Aniso;
    case Technique::Nmap:
      return mdf::Variant::Nmap;
    case Technique::Frame:
      return mdf::Variant::Frame;
    case Technique::Mdf:
      return mdf::Variant::Mdf;
    case Technique::MdfJacobian:
      return mdf::Variant::MdfJacobian;
    case Technique::Mobius:
      return mdf::Variant::Mobius;
    case Technique::GltfAniso:
      return mdf::Variant::GltfAniso;
    case Technique::LutMdf:
    case Technique::LutWarp:
      return lutVariant;
  }
  return std::nullopt;
}

bool techniqueHasFilteredForm(Technique t) {
  switch (t) {
    case Technique::Nmap:
    case Technique::Frame:
    case Technique::Mdf:
    case Technique::MdfJacobian:
    case Technique::Mobius:
    case Technique::GltfAniso:
      return true;
    default:
      return false;
  }
}

namespace {

constexpr int kMaxLights = 8;
constexpr GLenum kTextureMaxAnisotropy = 0x84FE;     // GL 4.6, EXT_texture_filter_anisotropic
constexpr GLenum kMaxTextureMaxAnisotropy = 0x84FF;  // the same

// The normal map as a scratch::SurfaceMap: unit OpenGL normals (n = 2c - 1, green negated
// for DirectX, n.z kept >= 1e-3 as the shader keeps it) and the moments given, or each
// texel's own slope's (MATH.md 10.8), limited to the rasteriser's slope limit.
scratch::SurfaceMap surfaceOf(const FloatImage& map, bool directx, const FloatImage* moments) {
  scratch::SurfaceMap s;
  s.width = map.width;
  s.height = map.height;
  const size_t texels = size_t(map.width) * map.height;
  s.normal.resize(3 * texels);
  s.moments.resize(5 * texels);
  for (size_t p = 0; p < texels; ++p) {
    const float* c = &map.pixels[p * size_t(map.channels)];
    glm::dvec3 n(2.0 * c[0] - 1, (2.0 * c[1] - 1) * (directx ? -1 : 1), 2.0 * c[2] - 1);
    n.z = std::max(n.z, 1e-3);
    n = glm::normalize(n);
    for (int k = 0; k < 3; ++k) s.normal[3 * p + size_t(k)] = float(n[k]);
    float* m = &s.moments[5 * p];
    if (moments) {
      for (int k = 0; k < 5; ++k) m[k] = moments->pixels[p * size_t(moments->channels) + size_t(k)];
      continue;
    }
    glm::dvec2 sl(n.x / n.z, n.y / n.z);
    const double len = glm::length(sl);
    if (len > scratch::kDefaultMaxSlope) sl *= scratch::kDefaultMaxSlope / len;
    const float sx = float(sl.x), sy = float(sl.y);
    m[0] = sx, m[1] = sy, m[2] = sx * sx, m[3] = sy * sy, m[4] = sx * sy;
  }
  return s;
}

}  // namespace

namespace {

void checkGl(const GlApi& gl, const char* where) {
  const GLenum e = gl.GetError();
  if (e != GL_NO_ERROR)
    throw std::runtime_error(fmt::format("OpenGL error 0x{:x} in {}", e, where));
}

struct Program {
  GLuint id = 0;
  std::string fragmentSource;
  std::map<std::string, GLint> uniforms;
};

}  // namespace

struct PreviewRenderer::Impl {
  const GlApi& gl;
  PreviewSetup setup;  // without the image pointers' lifetime (uploaded in the constructor)
  bool hasNormalMap = false, hasEnvironment = false, hasGltfMap = false;
  GLuint vao = 0, vbo = 0, ibo = 0, fbo = 0, depth = 0;
  GLuint colorTextures[4] = {0, 0, 0, 0};
  GLuint normalMap = 0, environment = 0, lutMdf = 0, lutWarp = 0, gltfMap = 0;
  GLuint moments = 0, momentsXy = 0;  // RGBA: E[sx], E[sy], E[sx²], E[sy²]; R: E[sx sy]
  float anisotropy = 1;
  mdf::LutLayout lutMdfLayout, lutWarpLayout;
  float envTexelSolidAngle = 0;
  GLsizei indexCount = 0;
  std::map<std::pair<Technique, mdf::Filter>, Program> programs;

  explicit Impl(const GlApi& api) : gl(api) {}

  // `what` names the image in the error of one larger than the GL's largest texture.
  GLuint uploadTexture(const FloatImage& image, int wantChannels, bool mipmaps, GLenum wrapS,
                       GLenum wrapT, bool nearest, const std::string& what) {
    GLint maxSide = 0;
    gl.GetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSide);
    if (image.width > maxSide || image.height > maxSide)
      throw render::InputError(
          fmt::format("{}: {}x{} is larger than this GL's largest texture, {} texels "
                      "a side: the preview cannot draw it",
                      what, image.width, image.height, maxSide));
    // Row 0 of the image becomes texel row 0 (t = 0): shaders address it that way.
    std::vector<float> data(size_t(image.width) * image.height * wantChannels, 0.0f);
    for (size_t p = 0; p < size_t(image.width) * image.height; ++p)
      for (int c = 0; c < wantChannels; ++c)
        data[p * wantChannels + c] =
            image.pixels[p * image.channels + size_t(std::min(c, image.channels - 1))];
    GLuint tex = 0;
    gl.GenTextures(1, &tex);
    gl.BindTexture(GL_TEXTURE_2D, tex);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    const GLenum internal = wantChannels == 1   ? GL_R32F
                            : wantChannels == 4 ? GL_RGBA32F
                                                : GL_RGB32F;
    const GLenum format = wantChannels == 1 ? GL_RED : wantChannels == 4 ? GL_RGBA : GL_RGB;
    gl.TexImage2D(GL_TEXTURE_2D, 0, GLint(internal), image.width, image.height, 0, format, GL_FLOAT,
                  data.data());
    if (mipmaps) gl.GenerateMipmap(GL_TEXTURE_2D);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER,
                     nearest   ? GL_NEAREST
                     : mipmaps ? GL_LINEAR_MIPMAP_LINEAR
                               : GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, nearest ? GL_NEAREST : GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GLint(wrapS));
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GLint(wrapT));
    checkGl(gl, "texture upload");
    return tex;
  }

  // The moments' mip chain (MATH.md 10.5) as two textures, every level given, filtered
  // trilinearly and, where the GL has it, anisotropically.
  void uploadMoments(const FloatImage& map, const FloatImage* given) {
    if (given && (given->width != map.width || given->height != map.height || given->channels < 5))
      throw std::invalid_argument("the slope moments need 5 channels and the normal map's size");
    const std::vector<scratch::SurfaceMap> levels =
        scratch::surfaceMips(surfaceOf(map, setup.normalMapDirectX, given));
    while (gl.GetError() != GL_NO_ERROR) {
    }
    GLint maxAniso = 0;
    gl.GetIntegerv(kMaxTextureMaxAnisotropy, &maxAniso);
    const bool hasAniso =
        gl.GetError() == GL_NO_ERROR && maxAniso > 1 && setup.momentAnisotropy > 1;
    anisotropy = hasAniso ? std::min(setup.momentAnisotropy, float(maxAniso)) : 1.0f;
    GLuint tex[2] = {0, 0};
    gl.GenTextures(2, tex);
    for (int t = 0; t < 2; ++t) {
      gl.BindTexture(GL_TEXTURE_2D, tex[t]);
      gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
      for (size_t l = 0; l < levels.size(); ++l) {
        const scratch::SurfaceMap& lv = levels[l];
        const size_t texels = size_t(lv.width) * lv.height;
        std::vector<float> data(texels * (t == 0 ? 4 : 1));
        for (size_t p = 0; p < texels; ++p) {
          if (t == 0)
            for (int k = 0; k < 4; ++k) data[4 * p + size_t(k)] = lv.moments[5 * p + size_t(k)];
          else
            data[p] = lv.moments[5 * p + 4];
        }
        gl.TexImage2D(GL_TEXTURE_2D, GLint(l), GLint(t == 0 ? GL_RGBA32F : GL_R32F), lv.width,
                      lv.height, 0, t == 0 ? GL_RGBA : GL_RED, GL_FLOAT, data.data());
      }
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, GLint(levels.size() - 1));
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
      if (hasAniso) gl.TexParameteri(GL_TEXTURE_2D, kTextureMaxAnisotropy, GLint(anisotropy));
    }
    checkGl(gl, "moments upload");
    moments = tex[0];
    momentsXy = tex[1];
  }

  GLuint uploadLut(const mdf::LutImage& lut) {
    FloatImage image;
    image.width = image.height = int(lut.layout.side());
    image.channels = lut.channels;
    image.pixels = lut.pixels;
    return uploadTexture(image, lut.channels == 1 ? 1 : 3, false, GL_CLAMP_TO_EDGE,
                         GL_CLAMP_TO_EDGE, true, "the LUT");
  }

  std::vector<std::string> defines(Technique t, mdf::Filter f) const {
    const bool warp = t == Technique::LutWarp;
    const bool lut = t == Technique::LutMdf || warp;
    std::vector<std::string> d = techniqueDefines(
        t, setup.lutVariant, lut ? (warp ? &lutWarpLayout : &lutMdfLayout) : nullptr);
    d.push_back(fmt::format("#define MDF_NUM_LIGHTS {}", setup.lights.size()));
    if (t == Technique::Gouraud) return d;
    if (hasNormalMap) d.push_back("#define MDF_HAS_NORMAL_MAP");
    if (hasGltfMap && t == Technique::GltfAniso) d.push_back("#define MDF_HAS_GLTF_MAP");
    if (setup.gltfCore && t == Technique::GltfAniso) d.push_back("#define MDF_GLTF_CORE");
    if (f == mdf::Filter::Moments) d.push_back("#define MDF_FILTERED");
    if (hasEnvironment) {
      d.push_back("#define MDF_HAS_ENVIRONMENT");
      d.push_back(fmt::format("#define MDF_ENV_SAMPLES {}", std::max(1, setup.environmentSamples)));
    }
    if (setup.debugOutputs) d.push_back("#define MDF_DEBUG_OUTPUTS");
    return d;
  }

  Program& program(Technique t, mdf::Filter f) {
    // Without a normal map the filtered form is the technique (a flat map, MATH.md 16).
    if (!hasNormalMap && techniqueHasFilteredForm(t)) f = mdf::Filter::None;
    auto it = programs.find({t, f});
    if (it != programs.end()) return it->second;
    if (f == mdf::Filter::Moments && !techniqueHasFilteredForm(t))
      throw std::invalid_argument(
          fmt::format("technique {} has no filtered form (filter moments)", techniqueName(t)));
    if (f == mdf::Filter::Moments && !moments)
      throw std::invalid_argument(fmt::format(
          "technique {} with filter moments needs a normal map and the setup's `filtered`",
          techniqueName(t)));
    if (t == Technique::LutMdf && !lutMdf)
      throw std::invalid_argument("technique lut-mdf needs a LUT of content mdf");
    if (t == Technique::LutWarp && !lutWarp)
      throw std::invalid_argument("technique lut-warp needs a LUT of content warp");
    std::string defs;
    for (const std::string& line : defines(t, f)) defs += line + "\n";
    const std::string label = fmt::format("technique {}{}", techniqueName(t),
                                          f == mdf::Filter::Moments ? " (filter moments)" : "");
    std::vector<ShaderPiece> vertex, fragment;
    if (t == Technique::Gouraud) {
      vertex = {{"<defines>", defs}, {"gouraud.vert", std::string(shaderSource("gouraud.vert"))}};
      fragment = {{"<defines>", defs}, {"gouraud.frag", std::string(shaderSource("gouraud.frag"))}};
    } else {
      vertex = {{"<defines>", defs}, {"preview.vert", std::string(shaderSource("preview.vert"))}};
      fragment = techniqueShadingPieces(t, defs);
      fragment.push_back({"preview.frag", std::string(shaderSource("preview.frag"))});
    }
    Program p;
    p.id = buildProgram(gl, label, vertex, fragment);
    p.fragmentSource = assembleShader(fragment);
    return programs.emplace(std::pair(t, f), std::move(p)).first->second;
  }

  GLint uniform(Program& p, const char* name) {
    auto it = p.uniforms.find(name);
    if (it != p.uniforms.end()) return it->second;
    const GLint loc = gl.GetUniformLocation(p.id, name);
    p.uniforms.emplace(name, loc);
    return loc;
  }

  void setUniforms(Technique t, mdf::Filter f, Program& p) {
    const PreviewSetup& s = setup;
    const glm::mat4 view = glm::lookAt(s.cameraPosition, s.cameraTarget, s.cameraUp);
    const glm::mat4 proj = glm::perspective(glm::radians(s.fovYDegrees),
                                            float(s.width) / float(s.height), 0.01f, 100.0f);
    const glm::mat4 viewProj = proj * view;
    const glm::mat3 normalMatrix = glm::inverseTranspose(glm::mat3(s.model));
    gl.UniformMatrix4fv(uniform(p, "uModel"), 1, GL_FALSE, glm::value_ptr(s.model));
    gl.UniformMatrix3fv(uniform(p, "uNormalMatrix"), 1, GL_FALSE, glm::value_ptr(normalMatrix));
    gl.UniformMatrix4fv(uniform(p, "uViewProjection"), 1, GL_FALSE, glm::value_ptr(viewProj));
    gl.Uniform3fv(uniform(p, "uCameraPosition"), 1, glm::value_ptr(s.cameraPosition));
    gl.Uniform3fv(uniform(p, "uF0"), 1, glm::value_ptr(s.f0));
    gl.Uniform2f(uniform(p, f == mdf::Filter::Moments ? "uBaseLobe" : "uLobe"), s.ex, s.ey);
    // In float with log1p on the CPU: the shader has no log1p (mirrors logNormalization).
    gl.Uniform1f(uniform(p, f == mdf::Filter::Moments ? "uBaseLogNorm" : "uLogNorm"),
                 mdf::logNormalization(mdf::Lobe<float>{s.ex, s.ey}));
    gl.Uniform2f(uniform(p, "uBrushing"), std::cos(s.brushing), std::sin(s.brushing));
    std::vector<float> positions, radiances;
    for (const PreviewLight& l : s.lights) {
      positions.insert(positions.end(),
                       {l.position.x, l.position.y, l.position.z, l.point ? 1.0f : 0.0f});
      radiances.insert(radiances.end(), {l.radiance.x, l.radiance.y, l.radiance.z});
    }
    if (!s.lights.empty()) {
      gl.Uniform4fv(uniform(p, "uLightPosition"), GLsizei(s.lights.size()), positions.data());
      gl.Uniform3fv(uniform(p, "uLightRadiance"), GLsizei(s.lights.size()), radiances.data());
    }
    if (t == Technique::Gouraud) return;
    int unit = 0;
    if (hasNormalMap) {
      gl.ActiveTexture(GL_TEXTURE0 + unit);
      gl.BindTexture(GL_TEXTURE_2D, normalMap);
      gl.Uniform1i(uniform(p, "uNormalMap"), unit++);
      gl.Uniform2f(uniform(p, "uTiling"), s.tiling.x, s.tiling.y);
      gl.Uniform1f(uniform(p, "uGreenSign"), s.normalMapDirectX ? -1.0f : 1.0f);
    }
    if (f == mdf::Filter::Moments) {
      gl.ActiveTexture(GL_TEXTURE0 + unit);
      gl.BindTexture(GL_TEXTURE_2D, moments);
      gl.Uniform1i(uniform(p, "uMoments"), unit++);
      gl.ActiveTexture(GL_TEXTURE0 + unit);
      gl.BindTexture(GL_TEXTURE_2D, momentsXy);
      gl.Uniform1i(uniform(p, "uMomentsXy"), unit++);
    }
    if (hasGltfMap && t == Technique::GltfAniso) {
      gl.ActiveTexture(GL_TEXTURE0 + unit);
      gl.BindTexture(GL_TEXTURE_2D, gltfMap);
      gl.Uniform1i(uniform(p, "uGltfMap"), unit++);
      gl.Uniform2f(uniform(p, "uTiling"), s.tiling.x, s.tiling.y);
    }
    if (hasEnvironment) {
      gl.ActiveTexture(GL_TEXTURE0 + unit);
      gl.BindTexture(GL_TEXTURE_2D, environment);
      gl.Uniform1i(uniform(p, "uEnvironment"), unit++);
      gl.Uniform1f(uniform(p, "uEnvIntensity"), s.environmentIntensity);
      gl.Uniform1f(uniform(p, "uEnvTexelSolidAngle"), envTexelSolidAngle);
    }
    if (t == Technique::LutMdf || t == Technique::LutWarp) {
      gl.ActiveTexture(GL_TEXTURE0 + unit);
      gl.BindTexture(GL_TEXTURE_2D, t == Technique::LutMdf ? lutMdf : lutWarp);
      gl.Uniform1i(uniform(p, "uLut"), unit++);
    }
    gl.ActiveTexture(GL_TEXTURE0);
  }

  void draw(Technique t, mdf::Filter f) {
    Program& p = program(t, f);
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.Viewport(0, 0, setup.width, setup.height);
    const float bg[4] = {setup.background.x, setup.background.y, setup.background.z, 1.0f};
    const float zero[4] = {0, 0, 0, 0};
    gl.ClearBufferfv(GL_COLOR, 0, bg);
    if (setup.debugOutputs)
      for (int k = 1; k < 4; ++k) gl.ClearBufferfv(GL_COLOR, k, zero);
    gl.Clear(GL_DEPTH_BUFFER_BIT);
    gl.UseProgram(p.id);
    setUniforms(t, f, p);
    gl.BindVertexArray(vao);
    gl.DrawElements(GL_TRIANGLES, indexCount, GL_UNSIGNED_INT, nullptr);
    gl.BindVertexArray(0);
  }

  FloatImage read(int attachment, int channels) {
    gl.Finish();
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.ReadBuffer(GLenum(GL_COLOR_ATTACHMENT0 + attachment));
    gl.PixelStorei(GL_PACK_ALIGNMENT, 4);
    std::vector<float> rgba(size_t(setup.width) * setup.height * 4);
    gl.ReadPixels(0, 0, setup.width, setup.height, GL_RGBA, GL_FLOAT, rgba.data());
    checkGl(gl, "glReadPixels");
    FloatImage out;
    out.width = setup.width;
    out.height = setup.height;
    out.channels = channels;
    out.pixels.resize(size_t(setup.width) * setup.height * channels);
    // GL rows start at the bottom; images at the top.
    for (int y = 0; y < setup.height; ++y)
      for (int x = 0; x < setup.width; ++x)
        for (int c = 0; c < channels; ++c)
          out.pixels[(size_t(y) * setup.width + x) * channels + c] =
              rgba[(size_t(setup.height - 1 - y) * setup.width + x) * 4 + c];
    return out;
  }
};

PreviewRenderer::PreviewRenderer(GlContext& context, const PreviewSetup& setup)
    : context_(context), impl_(std::make_unique<Impl>(context.gl())) {
  Impl& m = *impl_;
  const GlApi& gl = m.gl;
  m.setup = setup;
  if (setup.width < 1 || setup.height < 1 || setup.width > 16384 || setup.height > 16384)
    throw std::invalid_argument(fmt::format("preview size {}x{}: each side must be in [1, 16384]",
                                            setup.width, setup.height));
  if (setup.lights.size() > size_t(kMaxLights))
    throw std::invalid_argument(
        fmt::format("{} lights: at most {}", setup.lights.size(), kMaxLights));
  if (setup.mesh.indices.empty()) throw std::invalid_argument("preview: empty mesh");
  m.setup.normalMap = m.setup.environment = m.setup.gltfMap = nullptr;
  m.setup.slopeMoments = nullptr;
  m.setup.lutMdf = m.setup.lutWarp = nullptr;

  // Geometry.
  gl.GenVertexArrays(1, &m.vao);
  gl.BindVertexArray(m.vao);
  gl.GenBuffers(1, &m.vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
  gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(setup.mesh.vertices.size() * sizeof(float)),
                setup.mesh.vertices.data(), GL_STATIC_DRAW);
  gl.GenBuffers(1, &m.ibo);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ibo);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(setup.mesh.indices.size() * sizeof(uint32_t)),
                setup.mesh.indices.data(), GL_STATIC_DRAW);
  const GLsizei stride = Mesh::kFloatsPerVertex * sizeof(float);
  const int sizes[4] = {3, 3, 4, 2};  // Mesh: position, normal, tangent + sign, uv
  size_t offset = 0;
  for (GLuint k = 0; k < 4; ++k) {
    gl.EnableVertexAttribArray(k);
    gl.VertexAttribPointer(k, sizes[k], GL_FLOAT, GL_FALSE, stride,
                           reinterpret_cast<const void*>(offset * sizeof(float)));
    offset += size_t(sizes[k]);
  }
  gl.BindVertexArray(0);
  m.indexCount = GLsizei(setup.mesh.indices.size());
  checkGl(gl, "mesh upload");

  // Framebuffer: RGBA32F colour (four attachments with the debug outputs) and depth.
  gl.GenFramebuffers(1, &m.fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  const int attachments = setup.debugOutputs ? 4 : 1;
  GLenum drawBuffers[4];
  for (int k = 0; k < attachments; ++k) {
    gl.GenTextures(1, &m.colorTextures[k]);
    gl.BindTexture(GL_TEXTURE_2D, m.colorTextures[k]);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, setup.width, setup.height, 0, GL_RGBA, GL_FLOAT,
                  nullptr);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GLenum(GL_COLOR_ATTACHMENT0 + k), GL_TEXTURE_2D,
                            m.colorTextures[k], 0);
    drawBuffers[k] = GLenum(GL_COLOR_ATTACHMENT0 + k);
  }
  gl.DrawBuffers(attachments, drawBuffers);
  gl.GenRenderbuffers(1, &m.depth);
  gl.BindRenderbuffer(GL_RENDERBUFFER, m.depth);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, setup.width, setup.height);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, m.depth);
  const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error(
        fmt::format("the RGBA32F framebuffer is incomplete (status 0x{:x})", status));
  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.Disable(GL_CULL_FACE);
  checkGl(gl, "framebuffer");

  // Textures.
  if (setup.normalMap) {
    if (setup.normalMap->channels < 3)
      throw std::invalid_argument("the normal map needs 3 channels (RGB)");
    m.normalMap = m.uploadTexture(*setup.normalMap, 3, true, GL_REPEAT, GL_REPEAT, false,
                                  setup.normalMapName);
    m.hasNormalMap = true;
    if (setup.filtered) m.uploadMoments(*setup.normalMap, setup.slopeMoments);
  }
  if (setup.gltfMap) {
    if (setup.gltfMap->channels != 4)
      throw std::invalid_argument("the glTF map needs 4 channels (roughness, strength, direction)");
    m.gltfMap =
        m.uploadTexture(*setup.gltfMap, 4, true, GL_REPEAT, GL_REPEAT, false, "the glTF maps");
    m.hasGltfMap = true;
  }
  if (setup.environment) {
    m.environment = m.uploadTexture(*setup.environment, 3, true, GL_REPEAT, GL_CLAMP_TO_EDGE, false,
                                    setup.environmentName);
    m.envTexelSolidAngle = float(4.0 * std::numbers::pi /
                                 (double(setup.environment->width) * setup.environment->height));
    m.hasEnvironment = true;
  }
  if (setup.lutMdf) {
    m.lutMdf = m.uploadLut(*setup.lutMdf);
    m.lutMdfLayout = setup.lutMdf->layout;
  }
  if (setup.lutWarp) {
    if (setup.lutWarp->content != mdf::LutContent::Warp)
      throw std::invalid_argument("lutWarp: not of content warp");
    m.lutWarp = m.uploadLut(*setup.lutWarp);
    m.lutWarpLayout = setup.lutWarp->layout;
  }
}

PreviewRenderer::~PreviewRenderer() {
  Impl& m = *impl_;
  const GlApi& gl = m.gl;
  for (auto& [t, p] : m.programs) gl.DeleteProgram(p.id);
  GLuint textures[] = {m.colorTextures[0], m.colorTextures[1], m.colorTextures[2],
                       m.colorTextures[3], m.normalMap,        m.environment,
                       m.lutMdf,           m.lutWarp,          m.gltfMap,
                       m.moments,          m.momentsXy};
  gl.DeleteTextures(GLsizei(std::size(textures)), textures);
  gl.DeleteRenderbuffers(1, &m.depth);
  gl.DeleteFramebuffers(1, &m.fbo);
  gl.DeleteBuffers(1, &m.vbo);
  gl.DeleteBuffers(1, &m.ibo);
  gl.DeleteVertexArrays(1, &m.vao);
}

void PreviewRenderer::prepare(Technique t, mdf::Filter filter) {
  impl_->program(t, filter);
}

std::string PreviewRenderer::fragmentSource(Technique t, mdf::Filter filter) const {
  return impl_->program(t, filter).fragmentSource;
}

float PreviewRenderer::momentAnisotropy() const {
  return impl_->anisotropy;
}

void PreviewRenderer::setLobe(float ex, float ey) {
  impl_->setup.ex = ex;
  impl_->setup.ey = ey;
}

void PreviewRenderer::setLutMdf(const mdf::LutImage* lut) {
  Impl& m = *impl_;
  if (!lut) return;
  if (m.lutMdf && lut->layout.deltaRes == m.lutMdfLayout.deltaRes &&
      lut->layout.hRes == m.lutMdfLayout.hRes) {
    m.gl.DeleteTextures(1, &m.lutMdf);
    m.lutMdf = m.uploadLut(*lut);
    return;
  }
  if (m.lutMdf) m.gl.DeleteTextures(1, &m.lutMdf);
  m.lutMdf = m.uploadLut(*lut);
  m.lutMdfLayout = lut->layout;
  auto it = m.programs.find({Technique::LutMdf, mdf::Filter::None});  // the layout is compiled in
  if (it != m.programs.end()) {
    m.gl.DeleteProgram(it->second.id);
    m.programs.erase(it);
  }
}

void PreviewRenderer::render(Technique t, mdf::Filter filter) {
  impl_->draw(t, filter);
}

FloatImage PreviewRenderer::readColor() {
  return impl_->read(0, 3);
}

PreviewRenderer::DebugImages PreviewRenderer::readDebug() {
  if (!impl_->setup.debugOutputs)
    throw std::logic_error("readDebug: the setup has no debug outputs");
  return {impl_->read(1, 4), impl_->read(2, 4), impl_->read(3, 4)};
}

PreviewRenderer::FrameTimer PreviewRenderer::defaultFrameTimer() const {
  const auto* r = reinterpret_cast<const char*>(impl_->gl.GetString(GL_RENDERER));
  const std::string renderer = r ? r : "";
  for (const char* software : {"llvmpipe", "softpipe", "swrast"})
    if (renderer.find(software) != std::string::npos) return FrameTimer::CpuClock;
  return FrameTimer::GlTimerQuery;
}

double PreviewRenderer::secondsPerFrame(Technique t, int frames, FrameTimer timer,
                                        mdf::Filter filter) {
  const GlApi& gl = impl_->gl;
  frames = std::max(frames, 1);
  gl.Finish();
  if (timer == FrameTimer::GlTimerQuery) {
    GLuint query = 0;
    gl.GenQueries(1, &query);
    gl.BeginQuery(GL_TIME_ELAPSED, query);
    for (int k = 0; k < frames; ++k) impl_->draw(t, filter);
    gl.EndQuery(GL_TIME_ELAPSED);
    GLuint64 ns = 0;
    gl.GetQueryObjectui64v(query, GL_QUERY_RESULT, &ns);  // waits for the result
    gl.DeleteQueries(1, &query);
    return double(ns) * 1e-9 / frames;
  }
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < frames; ++k) impl_->draw(t, filter);
  gl.Finish();
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(t1 - t0).count() / frames;
}

}  // namespace render
