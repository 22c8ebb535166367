// The parameters of the lut stage (`mdfbake lut`, a scene's [lut]), each declared once in
// lutTable(): which table (content mdf: a variant's deformed MDF for the lobe (ex, ey);
// content warp: T^-1(q; Δ) and the Jacobian factor, MATH.md section 4), its layout v1
// (docs/lut-format.md) and its EXR pixel type and compression.
//
// In a scene the table reads [lut] but for three keys: ex and ey are the material's
// ([material] ex, ey), and content follows the output (outputs.lut: mdf, outputs.lut_warp:
// warp); scene/scene.h lutParamsOf() builds the parameters of each.
#pragma once

#include <cstdint>
#include <string>

#include "mdf/lut.h"
#include "mdf/variants.h"
#include "scene/params.h"

namespace scene {

struct LutParams {
  std::string variant = "mdf";      // content mdf: any variant (aniso: the base table)
  double ex = 200, ey = 10;         // Kang 2010, figure 2 (b)
  int64_t deltaRes = 16;            // M: tilts per side
  int64_t hRes = 64;                // N: half-vector texels per side of each tile
  std::string content = "mdf";      // mdf | warp
  bool half = false;                // half floats instead of 32-bit
  std::string compression = "zip";  // zip | piz (lossless)
};

// The table "lut": the flags of `mdfbake lut` (cli/params_cli.h), the keys of a scene's
// [lut] (all but ex, ey, content: see above) and the content key: lutTable().key(p) of
// the parameters of one table (from a scene: lutParamsOf(scene, content)).
const ParamTable<LutParams>& lutTable();

// The keys of lutTable() that a scene's [lut] does not take, with where their value
// comes from instead ("ex": "[material] ex"); empty for the others.
std::string lutKeyElsewhere(const std::string& key);

struct ResolvedLut {
  mdf::Variant variant = mdf::Variant::Mdf;
  mdf::LutContent content = mdf::LutContent::Mdf;
  mdf::LutLayout layout;  // aniso (content mdf): the base table, deltaRes 1
  double bytes = 0;       // the memory the bake needs, about
};

// Checks what the table cannot check key by key (M·N at most 32768); throws ParamConflict.
ResolvedLut resolveLut(const LutParams& params);

}  // namespace scene
