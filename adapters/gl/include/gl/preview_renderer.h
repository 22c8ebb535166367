// The GL preview of mdfbake preview: one mesh, its lights and environment, shaded by
// each technique of MATH.md section 3 (GLSL in shaders/, mirroring libmdf) into a float
// framebuffer, read back as linear RGB.
//
// A program is assembled per technique for the setup: what the setup does not use (the
// normal map, the environment map, the LUT, the debug outputs) is not compiled in.
#pragma once

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geom/mesh.h"
#include "gl/gl_context.h"
#include "mdf/filtered.h"
#include "mdf/lut.h"
#include "mdf/variants.h"
#include "oiio/image_io.h"

namespace render {

enum class Technique {
  Gouraud,
  Aniso,
  Nmap,
  Frame,
  Mdf,
  MdfJacobian,
  Mobius,
  GltfAniso,
  LutMdf,
  LutWarp
};

inline constexpr std::array<Technique, 10> kAllTechniques = {
    Technique::Gouraud, Technique::Aniso,       Technique::Nmap,   Technique::Frame,
    Technique::Mdf,     Technique::MdfJacobian, Technique::Mobius, Technique::GltfAniso,
    Technique::LutMdf,  Technique::LutWarp};

// "gouraud", "aniso", "nmap", "frame", "mdf", "mdf-jacobian", "mobius", "gltf-aniso",
// "lut-mdf", "lut-warp"
std::string_view techniqueName(Technique t);
std::optional<Technique> parseTechnique(std::string_view name);
// The MDF variant a per-pixel technique evaluates (lut-*: the setup's lutVariant);
// nullopt for gouraud.
std::optional<mdf::Variant> techniqueVariant(Technique t, mdf::Variant lutVariant);
// Whether technique t has a filtered form (MATH.md section 16): the per-pixel techniques
// that read the normal map, not aniso (it ignores the map), gouraud or the LUTs (a table
// is baked for one lobe; a widened lobe would need a table per exponent pair).
bool techniqueHasFilteredForm(Technique t);

struct PreviewLight {
  bool point = false;
  glm::vec3 position{0, 0, 1};  // directional: the direction towards the light (any length)
  glm::vec3 radiance{1};        // directional: irradiance at normal incidence; point: at distance 1
};

struct PreviewSetup {
  int width = 256, height = 256;
  Mesh mesh;
  glm::mat4 model{1};
  glm::vec3 cameraPosition{0, 0, 3}, cameraTarget{0}, cameraUp{0, 1, 0};
  float fovYDegrees = 35;
  glm::vec3 background{0};
  std::vector<PreviewLight> lights;

  // The material (MATH.md sections 2, 3). The brushing angle turns the e_x direction
  // away from +u, counter-clockwise in texture space, in radians.
  float ex = 200, ey = 10;
  glm::vec3 f0{0.913f, 0.922f, 0.924f};
  float brushing = 0;

  // Optional inputs; null: not used and not compiled in. The images are not copied:
  // they must outlive the constructor only (they are uploaded there).
  const FloatImage* normalMap = nullptr;  // RGB = (n + 1)/2, tangent space, row 0 on top
  glm::vec2 tiling{1, 1};
  bool normalMapDirectX = false;  // green = -v (DirectX convention)
  // The filtered techniques (mdf::Filter::Moments, MATH.md section 16) read the mips of
  // the map's LEAN moments, made by scratch::surfaceMips (Box) when `filtered` is set:
  // from `slopeMoments` (5 channels a texel, E[sx], E[sy], E[sx²], E[sy²], E[sx sy], the
  // OpenGL convention, the normal map's size and rows) or, when it is null, from each
  // texel's own slope (MATH.md 10.8). They are sampled trilinearly, and anisotropically
  // where the GL has it (GL 4.6 or GL_EXT_texture_filter_anisotropic) up to
  // `momentAnisotropy` (1: trilinear only, the default: llvmpipe's anisotropic filter is
  // wider than one texel even where a pixel covers one, and measured less accurate and
  // slower there, docs/benchmarks.md).
  bool filtered = false;
  float momentAnisotropy = 1;
  const FloatImage* slopeMoments = nullptr;
  // gltf-aniso's material per texel, 4 channels as scratch::MaterialMaps::gltf (roughness,
  // anisotropy strength, direction cos and sin in tangent space), with the normal map's
  // tiling; null: the material's exponents (MATH.md section 11).
  const FloatImage* gltfMap = nullptr;
  // gltf-aniso as core glTF draws a file without KHR_materials_anisotropy: the frame
  // (t', b', ñ) orthonormal about ñ, GGX about ñ (MATH.md section 17.4; isotropic with
  // the fitted maps' strength 0).
  bool gltfCore = false;
  const FloatImage* environment = nullptr;  // lat-long RGB, row 0 = straight up
  // What errors call the two maps (a scene key and its file), e.g. one over the GL's
  // largest texture.
  std::string normalMapName = "the normal map", environmentName = "the environment map";
  float environmentIntensity = 1;
  int environmentSamples = 16;
  const mdf::LutImage* lutMdf = nullptr;   // content mdf, baked for lutVariant and (ex, ey)
  const mdf::LutImage* lutWarp = nullptr;  // content warp
  mdf::Variant lutVariant = mdf::Variant::Mdf;

  // Tests: attachments 1-3 receive ñ (with D in w), l and v of the first light in the
  // material frame, attachment 0 f_s of the first light alone.
  bool debugOutputs = false;
};

class PreviewRenderer {
 public:
  // Uploads the mesh and textures and makes the framebuffer. The context must be current
  // and outlive the renderer. Throws std::runtime_error on GL errors.
  PreviewRenderer(GlContext& context, const PreviewSetup& setup);
  ~PreviewRenderer();
  PreviewRenderer(const PreviewRenderer&) = delete;
  PreviewRenderer& operator=(const PreviewRenderer&) = delete;

  // Compiles (once) and returns nothing; throws GlShaderError with the annotated log, or
  // std::invalid_argument when the technique needs an input the setup lacks (a LUT; for
  // `filter` Moments a normal map and `filtered`) or has no filtered form
  // (techniqueHasFilteredForm). Without a normal map a filtered form is the technique's
  // own program (a flat map's footprint has no covariance).
  void prepare(Technique t, mdf::Filter filter = mdf::Filter::None);
  // The GLSL of technique t's fragment stage, as compiled (for tests and --dump).
  std::string fragmentSource(Technique t, mdf::Filter filter = mdf::Filter::None) const;

  // New exponents (figure 3 compares materials); a LUT of content mdf must be replaced
  // with one for the new lobe (setLutMdf), or lut-mdf renders the old one.
  void setLobe(float ex, float ey);
  void setLutMdf(const mdf::LutImage* lut);

  // Draws one frame of technique t into the framebuffer (no glFinish).
  void render(Technique t, mdf::Filter filter = mdf::Filter::None);
  // glFinish, then the colour attachment as linear RGB, row 0 on top.
  FloatImage readColor();
  // The debug attachments (debugOutputs): 4 channels each, row 0 on top.
  struct DebugImages {
    FloatImage normal, light, view;
  };
  DebugImages readDebug();
  // How secondsPerFrame times: the CPU clock around glFinish, or a GL_TIME_ELAPSED query
  // around the frames (the GPU's own clock; on llvmpipe it measures nothing useful).
  enum class FrameTimer { CpuClock, GlTimerQuery };
  // GlTimerQuery unless GL_RENDERER names a software rasteriser (llvmpipe, softpipe,
  // swrast).
  FrameTimer defaultFrameTimer() const;
  // Seconds per frame of technique t over `frames` frames, by `timer`. Warm up first
  // (render + readColor).
  double secondsPerFrame(Technique t, int frames, FrameTimer timer = FrameTimer::CpuClock,
                         mdf::Filter filter = mdf::Filter::None);
  // The largest anisotropy the moments' textures are sampled with (1: none).
  float momentAnisotropy() const;

  const GlContext& context() const { return context_; }

 private:
  struct Impl;
  GlContext& context_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace render
