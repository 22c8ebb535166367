// The parameters of the pits stage (`mdfbake pits`, a scene's [normal_map.pits]), each
// declared once in pitsTable(), and their conversion into libscratch's options: the pit
// distribution (scratch/generate.h; Kang 2010, section 2.4; MATH.md section 7), the
// placement and the rasterisation (scratch/raster.h). The files and their formats are the
// stage's (bake/pits.h).
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "scene/params.h"
#include "scratch/generate.h"
#include "scratch/raster.h"

namespace scene {

// A map's size in pixels, written "N" (square) or "WxH".
struct PixelSize {
  int width = 1024, height = 1024;
  bool operator==(const PixelSize&) const = default;
};

// As given, checked key by key by pitsTable(): ranges typed (ParamRange), the size a
// PixelSize, the samples a count. Lengths in tile units (the tile is the unit square of
// u, v), angles in degrees counter-clockwise from +u.
struct PitsParams {
  std::string preset = "none";  // a map of the paper: fills the keys not given
  PixelSize size;
  int64_t count = 500;
  double coverage = 0;  // given: pits are added until this share of the tile is carved
  ParamRange radius = ParamRange::fixed(0.02);
  std::string radiusDist = "uniform";         // uniform | log-uniform
  ParamRange depth = ParamRange::fixed(1);    // depth ratio, (0, 1]; 1: hemispheres
  ParamRange stretch = ParamRange::fixed(1);  // >= 1; long: scratches
  std::string orientation = "random";         // random | brushed
  ParamRange angle = ParamRange::fixed(0);    // brushed: the long axis
  ParamRange jitter = ParamRange::fixed(0);   // brushed: single J is uniform in [-J, J]
  std::string placement = "random";           // random | blue-noise
  int64_t relaxIterations = 8;
  int samples = 4;  // N: N×N sub-samples a texel (written N or NxN)
  bool centredSamples = false;
  std::string convention = "opengl";  // opengl | directx (normal-map green)
  int64_t bits = 16;                  // .png and .tif: 8 or 16
  std::string exrType = "half";       // .exr: half | float
  std::string normalLength = "unit";  // unit | mean (MATH.md section 10)
  uint64_t seed = 1;
};

// The table "normal_map.pits": the scene keys, the flags of `mdfbake pits` (cli/params_cli.h)
// and the content key: pitsTable().key(resolvePits(params, given).params), which holds
// the preset's values and the orientation as drawn (the same maps give the same key
// whichever keys were given; the output paths are not in it).
const ParamTable<PitsParams>& pitsTable();

// The presets' names (fig4-pits, fig4-scratches, fig4-brushed, fig9c, fig9d).
std::vector<std::string> pitsPresetNames();

// The parameters made ready for libscratch, resolved once where they enter (the scene's
// [normal_map.pits], the flags of a command) and handed on to the stages as they are.
struct ResolvedPits {
  PitsParams params;  // the preset's values filled in, orientation as drawn
  int width = 0, height = 0, samples = 4;
  bool directx = false;
  scratch::PitDistribution distribution;  // radians
  // Count or coverage, placement (blue noise: relax set by libbake, bake/surface.h), seed.
  scratch::GenerateOptions generate;
  // Size, samples, seed; no map but the normals wanted.
  scratch::RasterOptions raster;
  // Canonical text of the ranges as drawn ("" angle and jitter for random orientation).
  std::string radiusText, depthText, stretchText, angleText, jitterText;
};

// The parameters with the preset's values for the keys not in `given` (unchanged without
// a preset); throws ParamConflict for an unknown preset.
PitsParams applyPreset(const PitsParams& params, const std::set<std::string>& given);

// Applies the preset to the keys not in `given` (the keys the scene or the command line
// set), then checks what the table cannot check key by key: the largest footprint fits
// in half a tile (radius * stretch < 0.5), angle and jitter only with brushed (either
// alone selects brushed unless orientation is given), count or coverage, bits 8 or 16.
// Throws ParamConflict naming the key.
ResolvedPits resolvePits(const PitsParams& params, const std::set<std::string>& given);

}  // namespace scene
