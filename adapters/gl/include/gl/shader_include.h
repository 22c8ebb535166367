// The GLSL of one per-pixel technique: the pieces of shaders/ the preview compiles it from,
// and the same pieces as a self-contained include for an engine (`[outputs] shader`):
// that technique's functions alone, the material's constants in place of the preview's
// uniforms and, for a LUT technique, the table's layout and sampler binding.
#pragma once

#include <glm/vec3.hpp>

#include <string>
#include <string_view>
#include <vector>

#include "gl/gl_program.h"
#include "gl/preview_renderer.h"
#include "mdf/lut.h"
#include "mdf/variants.h"

namespace render {

// The function of shaders/mdf.glsl that evaluates variant v ("frameVariantMdf", ...).
std::string_view variantFunctionName(mdf::Variant v);

// The #define lines that select technique t's code in mdf.glsl, lut.glsl and brdf.glsl:
// MDF_VARIANT and MDF_VARIANT_FUNCTION (lut-*: of lutVariant), and for a LUT technique
// MDF_HAS_LUT and its layout (`lut` must then be given).
std::vector<std::string> techniqueDefines(Technique t, mdf::Variant lutVariant,
                                          const mdf::LutLayout* lut);

// The fragment pieces of technique t's shading: `defines`, mdf.glsl, lut.glsl (LUT
// techniques) and brdf.glsl. Not for gouraud (a vertex technique).
std::vector<ShaderPiece> techniqueShadingPieces(Technique t, const std::string& defines);

struct ShaderIncludeSpec {
  Technique technique = Technique::Mdf;
  float ex = 200, ey = 10;  // the material's exponents (MATH.md section 2)
  glm::vec3 f0{1};          // linear RGB F0
  float brushing = 0;       // the e_x direction, radians counter-clockwise from +u
  mdf::Variant lutVariant = mdf::Variant::Mdf;  // lut-*: the variant the table holds
  mdf::LutLayout lutLayout;                     // lut-*: the table's layout
  int lutBinding = 0;                           // lut-*: the sampler's texture unit
  // The filtered form (MATH.md section 16; techniqueHasFilteredForm): the include then
  // holds mdfbakeSpecularFiltered, which samples the moments' two textures, bound to
  // units momentsBinding (uMoments) and momentsBinding + 1 (uMomentsXy).
  bool filtered = false;
  int momentsBinding = 1;
};

// The include's text: a comment header on how to call it, the constants, then the
// declarations of techniqueShadingPieces() that mdfbakeSpecular() reaches, in their
// order, with the preprocessor conditionals resolved for the technique (filtered:
// mdfbakeSpecularFiltered() and what it reaches). Throws std::invalid_argument for
// gouraud, or `filtered` with a technique that has no filtered form.
std::string shaderInclude(const ShaderIncludeSpec& spec);

}  // namespace render
