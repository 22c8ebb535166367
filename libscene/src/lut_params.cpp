#include "scene/lut_params.h"

#include <fmt/format.h>

namespace scene {

namespace {
constexpr int64_t kMaxLutSide = 1 << 15;
}  // namespace

const ParamTable<LutParams>& lutTable() {
  static const ParamTable<LutParams> table = [] {
    ParamTable<LutParams> t("lut");
    std::vector<std::string> variants;
    for (mdf::Variant v : mdf::kAllVariants) variants.emplace_back(mdf::variantName(v));
    using P = LutParams;
    t.choice("variant", &P::variant, variants, "MDF variant (content mdf)")
        .real("ex", &P::ex, 0, 1e8,
              "Ashikhmin-Shirley exponent along the tangent (brushing) direction")
        .real("ey", &P::ey, 0, 1e8, "Ashikhmin-Shirley exponent along the bitangent")
        .integer("delta_res", &P::deltaRes, 1, kMaxLutSide,
                 "M: tilts per side of the table (aniso: always 1)")
        .integer("h_res", &P::hRes, 2, kMaxLutSide, "N: half-vector texels per side of each tile")
        .choice("content", &P::content, {"mdf", "warp"},
                "mdf: the variant's MDF (1 channel); warp: T^-1(q) and the Jacobian factor (3 "
                "channels)")
        .flag("half", &P::half, "store half floats instead of 32-bit floats")
        .choice("compression", &P::compression, {"zip", "piz"}, "lossless EXR compression");
    return t;
  }();
  return table;
}

std::string lutKeyElsewhere(const std::string& key) {
  if (key == "ex") return "[material] ex";
  if (key == "ey") return "[material] ey";
  if (key == "content") return "the output: outputs.lut (mdf) or outputs.lut_warp (warp)";
  return "";
}

ResolvedLut resolveLut(const LutParams& p) {
  ResolvedLut r;
  const auto v = mdf::parseVariant(p.variant);
  if (!v) throw ParamConflict("variant", "unknown variant");
  r.variant = *v;
  r.content = p.content == "warp" ? mdf::LutContent::Warp : mdf::LutContent::Mdf;
  // D alone does not depend on Δ: its table is the single N×N base tile.
  const bool base = r.content == mdf::LutContent::Mdf && r.variant == mdf::Variant::Aniso;
  r.layout = {base ? 1 : int(p.deltaRes), int(p.hRes)};
  if (r.layout.side() > kMaxLutSide)
    throw ParamConflict(
        "delta_res", fmt::format("M x N = {} x {} = {} pixels a side; at most {}",
                                 r.layout.deltaRes, r.layout.hRes, r.layout.side(), kMaxLutSide));
  // The table as floats and the N² disk points and unit vectors (16 + 24 bytes) that
  // mdf::tabulate shares across the tiles; the encoder writes from the table in place.
  // Measured peaks above the program's own 190 MB (2026-12-16): 16384² mdf 1053 MB
  // (estimate 1074), warp 3174 MB (3221), 1x2048 169 MB (185): the points dominate a
  // table of few large tiles (tests/io Inputs.TheLutMemoryEstimateCoversTheMeasuredPeak).
  r.bytes = double(r.layout.texels()) * mdf::LutLayout::channels(r.content) * 4.0 +
            double(r.layout.hRes) * double(r.layout.hRes) * 40.0;
  return r;
}

}  // namespace scene
