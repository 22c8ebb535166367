// Display images for the preview: tone mapping of linear renders to sRGB, and a labelled
// contact sheet (text drawn by OpenImageIO with a TrueType font).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "oiio/image_io.h"

namespace render {

// Linear RGB to display-referred sRGB in [0, 1]: exposure (a factor), then Reinhard's
// x/(1 + x) per channel (keeps the hue of saturated metal highlights bounded), then the
// sRGB transfer function. Channels beyond the third are dropped.
FloatImage toneMapToSrgb(const FloatImage& linear, float exposure);

struct ContactSheetCell {
  const FloatImage* image;  // display-referred RGB in [0, 1] (toneMapToSrgb)
  std::string label;
};

// The cells in a grid of `columns` columns, each with its label in a strip above it, on a
// dark background; `title` (may be empty) above everything. columns <= 0 (autoColumns):
// the count, a multiple of -columns (1 for 0), whose sheet is nearest 16:9 in aspect. All
// cells must have the same size. fontPath: a TrueType font (DejaVu Sans on Debian); when the font
// cannot be loaded the sheet is made without text and `warning` says why.
constexpr int autoColumns(int multipleOf = 1) {
  return -multipleOf;
}
FloatImage makeContactSheet(const std::vector<ContactSheetCell>& cells, int columns,
                            const std::string& title, const std::filesystem::path& fontPath,
                            std::string* warning);

// DejaVu Sans from fonts-dejavu-core, or the first of a few usual places; empty if none.
std::filesystem::path defaultFontPath();

}  // namespace render
