#include "render/contact_sheet.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace render {

namespace OIIO = OIIO_NAMESPACE;

FloatImage toneMapToSrgb(const FloatImage& linear, float exposure) {
  FloatImage out;
  out.width = linear.width;
  out.height = linear.height;
  out.channels = 3;
  out.pixels.resize(size_t(out.width) * out.height * 3);
  for (size_t p = 0; p < size_t(out.width) * out.height; ++p)
    for (int c = 0; c < 3; ++c) {
      float x = linear.pixels[p * linear.channels + size_t(std::min(c, linear.channels - 1))] * exposure;
      x = std::isfinite(x) ? std::max(x, 0.0f) : 0.0f;
      x = x / (1 + x);
      out.pixels[p * 3 + c] = x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1 / 2.4f) - 0.055f;
    }
  return out;
}

std::filesystem::path defaultFontPath() {
  for (const char* p : {"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                        "/usr/share/fonts/TTF/DejaVuSans.ttf", "/usr/share/fonts/dejavu/DejaVuSans.ttf"})
    if (std::filesystem::exists(p)) return p;
  return {};
}

FloatImage makeContactSheet(const std::vector<ContactSheetCell>& cells, int columns, const std::string& title,
                            const std::filesystem::path& fontPath, std::string* warning) {
  if (cells.empty()) throw std::invalid_argument("contact sheet: no images");
  const int w = cells[0].image->width, h = cells[0].image->height;
  for (const auto& c : cells)
    if (c.image->width != w || c.image->height != h)
      throw std::invalid_argument("contact sheet: the images differ in size");
  columns = std::clamp(columns, 1, int(cells.size()));
  const int rows = int((cells.size() + size_t(columns) - 1) / size_t(columns));
  const int font = std::clamp(w / 14, 12, 40);
  const int gap = std::max(4, w / 64), strip = font + font / 2 + gap;
  const int titleStrip = title.empty() ? 0 : strip;
  const int width = columns * w + (columns + 1) * gap;
  const int height = titleStrip + rows * (h + strip) + gap;

  OIIO::ImageBuf sheet(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::FLOAT));
  const float bg[3] = {0.08f, 0.08f, 0.08f};
  OIIO::ImageBufAlgo::fill(sheet, bg);
  for (size_t k = 0; k < cells.size(); ++k) {
    const int col = int(k) % columns, row = int(k) / columns;
    const int x0 = gap + col * (w + gap), y0 = titleStrip + row * (h + strip) + strip;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        sheet.setpixel(x0 + x, y0 + y, &cells[k].image->pixels[(size_t(y) * w + x) * 3]);
  }
  bool textOk = !fontPath.empty();
  const float white[3] = {0.92f, 0.92f, 0.92f};
  if (textOk && !title.empty())
    textOk = OIIO::ImageBufAlgo::render_text(sheet, gap, gap + font, title, font, fontPath.string(), white);
  for (size_t k = 0; textOk && k < cells.size(); ++k) {
    const int col = int(k) % columns, row = int(k) / columns;
    const int x0 = gap + col * (w + gap), y0 = titleStrip + row * (h + strip);
    textOk = OIIO::ImageBufAlgo::render_text(sheet, x0, y0 + font + gap / 2, cells[k].label, font,
                                             fontPath.string(), white);
  }
  if (!textOk && warning)
    *warning = fontPath.empty() ? "no TrueType font found (install fonts-dejavu-core): the labels are missing"
                                : "could not draw text with " + fontPath.string() + ": " + sheet.geterror();
  FloatImage out;
  out.width = width;
  out.height = height;
  out.channels = 3;
  out.pixels.resize(size_t(width) * height * 3);
  sheet.get_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, out.pixels.data());
  return out;
}

}  // namespace render
