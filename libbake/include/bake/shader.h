// The shader stage: the GLSL include of one technique for an engine (render/shader_include.h,
// assembled from shaders/ as the preview's programs are), with the scene's material as
// constants. `[outputs] shader = "name.glsl"` asks for it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bake/stage.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace bake {

struct ShaderParams {
  // The technique of the include; empty: the scene's render.techniques when it names
  // exactly one per-pixel technique.
  std::string technique;
  int lutBinding = 0;  // lut-*: the texture unit of the LUT's sampler
  // The filtered form: the texture unit of the moments' first texture (uMoments; uMomentsXy
  // the next).
  int momentsBinding = 1;
};

// The parameters of [shader].
const scene::ParamTable<ShaderParams>& shaderTable();

struct ShaderRequest {
  scene::Scene scene;
  ShaderParams params;
  fs::path output;  // .glsl
};

std::vector<fs::path> outputsOf(const ShaderRequest& request);

// The technique of the include: shader.technique, else the scene's one technique. Throws
// InputError naming shader.technique when neither gives exactly one per-pixel technique.
std::string shaderTechnique(const ShaderRequest& request);

// Whether the include is the technique's filtered form (MATH.md section 16): the scene's
// render.filter for it (one filter for all, or the entry of the technique in
// render.techniques) is moments and the technique has a filtered form.
bool shaderFiltered(const ShaderRequest& request);

// The output (.glsl, writable) and the technique. Throws InputError.
void validate(const ShaderRequest& request);

// Assembles and writes the include atomically. For lut-* its layout is the scene's LUT
// file's (mdfbake:deltaRes, hRes of its header) or the one [lut] bakes. summary: command,
// output, technique, filter, bytes.
StageResult runShader(const ShaderRequest& request, Progress& progress);

}  // namespace bake
