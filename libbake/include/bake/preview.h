// The preview stage: a scene drawn headless with OpenGL 4.5 core (OSMesa or EGL) by every
// chosen technique (MATH.md section 3): per technique a linear EXR and a tone-mapped sRGB
// PNG, a labelled contact sheet, and on request the cost table of Kang 2010, figure 14
// (time per frame relative to Gouraud, and fps).
//
// The images never depend on timings: the timing loop runs after they are written, and
// only when a cost table is asked for.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bake/stage.h"
#include "bake/surface.h"
#include "mdf/filtered.h"
#include "scene/params.h"
#include "scene/scene.h"

namespace bake {

struct PreviewParams {
  std::string gl = "auto";  // osmesa | egl | auto (EGL first, then OSMesa)
  int size = 0;             // image side, pixels; 0: the scene's render.size
  std::string techniques;   // comma list or "all"; empty: the scene's render.techniques
  std::string filter;       // none, moments, or a list parallel to the techniques; empty:
                            // the scene's render.filter
  int frames = 60;          // frames timed per technique (0: no timing)
  int warmup = 5;           // untimed frames per technique before timing
};

// The parameters of [preview] (and of the flags of mdfbake preview).
const scene::ParamTable<PreviewParams>& previewTable();

struct PreviewRequest {
  scene::Scene scene;
  PreviewParams params;
  fs::path sheet = "preview.png";  // .png, .exr, .jpg or .tif
  // The cost table as JSON: scene (its file name), gl, size, frames, warmup and the
  // timing rows of the summary, no paths; empty: none. Timing runs
  // when this is given or `timing` is set, and params.frames > 0.
  fs::path costTable;
  bool timing = false;
  // Inputs from other stages, in place of the scene's: the normal map (mdfbake pits) and
  // the lut-mdf / lut-warp tables (mdfbake lut). Empty: the scene's own.
  fs::path normalMap, lutMdf, lutWarp;
  // The export stage's glTF maps (bake/export.h: metallicRoughness and
  // KHR_materials_anisotropy PNGs, both or neither), which gltf-aniso then reads per texel
  // as an engine loading the glTF does; empty: gltf-aniso shades the material's exponents.
  fs::path roughnessMap, anisotropyMap;
  // The bake's surface of [normal_map.pits] (bake/surface.h); null: drawn here. With
  // `normalMap` given, the filtered techniques read its slope moments (MATH.md 16).
  std::shared_ptr<SurfaceSource> surface;
};

// The techniques a request draws, in order (the scene's list, the parameter's, or all).
// Throws InputError naming an unknown technique.
std::vector<std::string> previewTechniques(const PreviewRequest& request);
// The filter of each of previewTechniques (params.filter, else the scene's render.filter:
// one for all, or one per technique; MATH.md section 16). Throws InputError for a list of
// another length, or moments on a technique without a filtered form.
std::vector<mdf::Filter> previewFilters(const PreviewRequest& request);

// Every file runPreview writes: the sheet, then per variation and technique
// <stem>_<technique>[_<a, b, ...>].exr and .png beside it, then the cost table.
std::vector<fs::path> outputsOf(const PreviewRequest& request);

// Checks the request before any work: extensions, techniques, the GL backend, no two
// outputs of the same name, writable paths, memory. Throws InputError.
void validate(const PreviewRequest& request);

// Draws and writes. summary: scene, gl, size, frames (0 when not timed), gltfMaps (true
// when gltf-aniso read the export's maps), contactSheet,
// imageSeconds, images [{technique, variation, exr, png}], timing [{technique,
// msPerFrame, fps, cost, roundsMs}]. Throws InputError, Interrupted, std::runtime_error
// (GL, files).
StageResult runPreview(const PreviewRequest& request, Progress& progress);

}  // namespace bake
