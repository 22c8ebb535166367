#include "oiio/contact_sheet.h"

#include <algorithm>
#include <cmath>

#include "oiio/canvas.h"
#include "oiio_backend.h"

namespace render {

FloatImage toneMapToSrgb(const FloatImage& linear, float exposure) {
  FloatImage out;
  out.width = linear.width;
  out.height = linear.height;
  out.channels = 3;
  out.pixels.resize(size_t(out.width) * out.height * 3);
  for (size_t p = 0; p < size_t(out.width) * out.height; ++p)
    for (int c = 0; c < 3; ++c) {
      float x =
          linear.pixels[p * linear.channels + size_t(std::min(c, linear.channels - 1))] * exposure;
      x = std::isfinite(x) ? std::max(x, 0.0f) : 0.0f;
      x = x / (1 + x);
      out.pixels[p * 3 + c] =
          x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1 / 2.4f) - 0.055f;
    }
  return out;
}

std::filesystem::path defaultFontPath() {
  for (const char* p :
       {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", "/usr/share/fonts/TTF/DejaVuSans.ttf",
        "/usr/share/fonts/dejavu/DejaVuSans.ttf"})
    if (std::filesystem::exists(p)) return p;
  return {};
}

FloatImage makeContactSheet(const std::vector<ContactSheetCell>& cells, int columns,
                            const std::string& title, const std::filesystem::path& fontPath,
                            std::string* warning) {
  return oiio::backend().makeContactSheet(cells, columns, title, fontPath, warning);
}

FloatImage rasterize(const Canvas& canvas, const std::filesystem::path& fontPath, bool* textDrawn) {
  return oiio::backend().rasterize(canvas, fontPath, textDrawn);
}

}  // namespace render
