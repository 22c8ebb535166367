// The pits stage: a seamless tile of pits and scratches (Kang 2010, section 2.4; MATH.md
// section 7) and its maps: normals, and optionally height, pit ids, coverage mask and
// LEAN slope moments (Olano and Baker 2010). `mdfbake pits` and the bake engine call it.
#pragma once

#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "bake/stage.h"
#include "bake/surface.h"
#include "scene/pits_params.h"

namespace bake {

struct PitsRequest {
  // The parameters as resolved where they entered (a scene's ScenePits::resolved, or
  // scene::resolvePits of a command's flags): the stage reads them as they are.
  scene::ResolvedPits pits;
  // The maps to write; empty: not written. The format follows the extension: .png and .tif
  // (params.bits), .exr (params.exrType; ids always float); moments only .exr.
  fs::path normalMap, height, ids, mask, moments;
  // The bake's surface of these parameters (bake/surface.h); null: drawn here, in bands.
  std::shared_ptr<SurfaceSource> surface;
};

// The maps beside the normals the request writes.
SurfaceChannels channelsOf(const PitsRequest& request);

// The files the request writes, normal map first, as named.
std::vector<fs::path> outputsOf(const PitsRequest& request);

// Every check of the outputs that needs no computing (the parameters were checked where
// they were resolved): an output at least, the extensions, no two outputs naming one
// file, writable places, an id map that holds the count. Throws InputError with the
// flag's name in the message ("--ids x.png: 300 pits do not fit ...").
void validate(const PitsRequest& request);

// Places the pits (progress step "placing") and draws the maps in bands of rows while
// each band of the previous is encoded (step "drawing"), or takes them from the shared
// surface, every file written atomically.
// The files' bytes depend on the request only (not on the thread count, the directory or
// the time). Throws InputError (validate's, or an id map the measured count overflows),
// Interrupted (Progress::update returned false: nothing written), std::runtime_error (a
// file could not be written). summary: command, width, height, pits, coverage, samples,
// seed, convention, outputs [{map, path, type}], placeSeconds, rasterSeconds, totalSeconds.
StageResult runPits(const PitsRequest& request, Progress& progress);

}  // namespace bake
