// The lut stage: a variant's deformed MDF, or the warp, tabulated into an EXR lookup
// texture of layout v1 (docs/lut-format.md). `mdfbake lut` and the bake engine call it.
#pragma once

#include <filesystem>
#include <vector>

#include "bake/stage.h"
#include "scene/lut_params.h"

namespace bake {

struct LutRequest {
  scene::LutParams params;
  fs::path output;  // .exr
};

std::vector<fs::path> outputsOf(const LutRequest& request);

// The parameters (scene::resolveLut), the output (.exr, writable) and the memory the
// table needs against this machine's. Throws InputError naming the flag.
void validate(const LutRequest& request);

// Tabulates (progress step "tabulating") and writes the table atomically; its header holds
// mdfbake:layout, content, variant, ex, ey, deltaRes, hRes, version (no time, no path).
// Throws InputError, Interrupted (nothing written) or std::runtime_error. summary:
// command, output, content, variant, deltaRes, hRes, width, height, bakeSeconds.
StageResult runLut(const LutRequest& request, Progress& progress);

}  // namespace bake
