// OpenImageIO's side of contact_sheet.h and canvas.h (oiio_backend.h): text and shapes
// drawn with ImageBufAlgo.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "image_output.h"
#include "oiio_backend.h"

namespace render {

namespace OIIO = OIIO_NAMESPACE;

namespace oiio {

namespace {

// Text laid out to fit a width: one font size, the lines in order.
struct TextBlock {
  int font = 12;
  std::vector<std::string> lines;
};

constexpr int kMinFont = 7;  // DejaVu Sans stays legible down to about 7 px

// The ink width of `text` at `font`, counting from the pen position (text_size's ROI is
// relative to the start of the baseline; glyphs may start right of it, never needed left).
int inkWidth(const std::string& text, int font, const std::string& fontPath) {
  const OIIO::ROI r = OIIO::ImageBufAlgo::text_size(text, font, fontPath);
  return r.defined() ? r.xend : 0;
}

// Greedy wrapping of `text` into lines of ink width <= width at `font`: at spaces, and,
// when `breakWords`, inside a word that is wider than the line. nullopt when a word does
// not fit and words may not be broken.
std::optional<std::vector<std::string>> wrapText(const std::string& text, int font, int width,
                                                 const std::string& fontPath, bool breakWords) {
  std::vector<std::string> words;
  for (size_t a = 0; a < text.size();) {
    const size_t b = std::min(text.find(' ', a), text.size());
    if (b > a) words.push_back(text.substr(a, b - a));
    a = b + 1;
  }
  std::vector<std::string> lines;
  std::string line;
  auto fits = [&](const std::string& s) { return inkWidth(s, font, fontPath) <= width; };
  for (std::string word : words) {
    if (!line.empty() && fits(line + " " + word)) {
      line += " " + word;
      continue;
    }
    if (!line.empty()) lines.push_back(line);
    line.clear();
    while (!fits(word)) {
      if (!breakWords) return std::nullopt;
      // The longest prefix that fits (at least one character, which may still overflow a
      // tile narrower than one glyph: nothing smaller can be drawn).
      size_t n = 1;
      while (n + 1 < word.size() && fits(word.substr(0, n + 1))) ++n;
      lines.push_back(word.substr(0, n));
      word = word.substr(n);
    }
    line = word;
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// One font size for all `texts` such that each fits `width`: the largest from `font` down
// that keeps every text on one line, down to 10 px; then wrapped at spaces, down to
// kMinFont; then at kMinFont with words broken.
std::vector<TextBlock> fitTexts(const std::vector<std::string>& texts, int font, int width,
                                const std::string& fontPath) {
  auto tryAll = [&](int f, bool wrap, bool breakWords) -> std::optional<std::vector<TextBlock>> {
    std::vector<TextBlock> out;
    for (const std::string& t : texts) {
      if (!wrap) {
        if (inkWidth(t, f, fontPath) > width) return std::nullopt;
        out.push_back({f, {t}});
        continue;
      }
      auto lines = wrapText(t, f, width, fontPath, breakWords);
      if (!lines) return std::nullopt;
      out.push_back({f, *lines});
    }
    return out;
  };
  for (int f = font; f >= std::min(font, 10); --f)
    if (auto r = tryAll(f, false, false)) return *r;
  for (int f = std::min(font, 10); f >= kMinFont; --f)
    if (auto r = tryAll(f, true, false)) return *r;
  return *tryAll(kMinFont, true, true);
}

// A title is cut to kMaxTitleBytes (at a UTF-8 boundary) before it is measured, so that
// fitting stays quick whatever a scene holds, and to kMaxTitleLines once wrapped.
constexpr size_t kMaxTitleBytes = 240;
constexpr size_t kMaxTitleLines = 2;
const char* const kEllipsis = "...";

// Removes the last UTF-8 code point of a non-empty string.
void popCodePoint(std::string& s) {
  while (s.size() > 1 && (static_cast<unsigned char>(s.back()) & 0xC0) == 0x80) s.pop_back();
  s.pop_back();
}

std::string cutTitle(const std::string& title) {
  if (title.size() <= kMaxTitleBytes) return title;
  size_t n = kMaxTitleBytes;
  while (n > 0 && (static_cast<unsigned char>(title[n]) & 0xC0) == 0x80) --n;
  return title.substr(0, n) + kEllipsis;
}

}  // namespace

FloatImage makeContactSheet(const std::vector<ContactSheetCell>& cells, int columns,
                            const std::string& title, const std::filesystem::path& fontPath,
                            std::string* warning) {
  if (cells.empty()) throw std::invalid_argument("contact sheet: no images");
  const int w = cells[0].image->width, h = cells[0].image->height;
  for (const auto& c : cells)
    if (c.image->width != w || c.image->height != h)
      throw std::invalid_argument("contact sheet: the images differ in size");
  const int gap = std::max(4, w / 64);

  // The labels fit their tile's width (a smaller font, then wrapped lines: at --size 64,
  // "mdf-jacobian" at the usual 12 px ran into the next tile); the title fits the sheet.
  // Without a font nothing is measured or drawn.
  const std::string font = fontPath.string();
  std::vector<std::string> labels;
  for (const auto& c : cells) labels.push_back(c.label);
  const int baseFont = std::clamp(w / 14, 12, 40);
  std::vector<TextBlock> labelBlocks(cells.size(), TextBlock{baseFont, {}});
  if (!font.empty()) labelBlocks = fitTexts(labels, baseFont, w, font);
  // A line is font + font/2 high (room for descenders); the strip is its lines and a gap.
  auto lineHeight = [](int f) { return f + f / 2; };
  size_t labelLines = 1;
  for (const auto& b : labelBlocks) labelLines = std::max(labelLines, b.lines.size());
  const int labelFont = labelBlocks[0].font;
  const int strip = int(labelLines) * lineHeight(labelFont) + gap;

  // The sheet's size for a column count: the title's lines depend on its width.
  struct Layout {
    int columns, rows, width, height, titleStrip;
    TextBlock title;
  };
  const auto layout = [&](int cols) {
    Layout l{cols, int((cells.size() + size_t(cols) - 1) / size_t(cols)), 0, 0, 0, {baseFont, {}}};
    l.width = cols * w + (cols + 1) * gap;
    if (!font.empty() && !title.empty()) {
      l.title = fitTexts({cutTitle(title)}, baseFont, l.width - 2 * gap, font)[0];
      if (l.title.lines.size() > kMaxTitleLines) {
        l.title.lines.resize(kMaxTitleLines);
        std::string& last = l.title.lines.back();
        while (!last.empty() && inkWidth(last + kEllipsis, l.title.font, font) > l.width - 2 * gap)
          popCodePoint(last);
        last += kEllipsis;
      }
    }
    l.titleStrip =
        title.empty()
            ? 0
            : int(std::max<size_t>(1, l.title.lines.size())) * lineHeight(l.title.font) + gap;
    l.height = l.titleStrip + l.rows * (h + strip) + gap;
    return l;
  };
  // Automatic columns: the multiple of the step whose sheet's aspect is nearest 16:9 (in
  // log ratio), the fewer columns on a tie.
  Layout chosen = layout(std::clamp(columns, 1, int(cells.size())));
  if (columns <= 0) {
    const int step = std::max(1, -columns);
    double best = INFINITY;
    for (int c = step; c < int(cells.size()) + step; c += step) {
      const Layout l = layout(std::min(c, int(cells.size())));
      const double miss = std::abs(std::log(double(l.width) / l.height / (16.0 / 9.0)));
      if (miss < best - 1e-12) {
        best = miss;
        chosen = l;
      }
    }
  }
  columns = chosen.columns;
  const int width = chosen.width, height = chosen.height, titleStrip = chosen.titleStrip;
  const TextBlock& titleBlock = chosen.title;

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
  // Baselines: the first line's at font + gap/2 below the top of its strip.
  auto draw = [&](const TextBlock& b, int x, int y) {
    for (size_t i = 0; textOk && i < b.lines.size(); ++i)
      textOk = OIIO::ImageBufAlgo::render_text(sheet, x,
                                               y + b.font + gap / 2 + int(i) * lineHeight(b.font),
                                               b.lines[i], b.font, font, white);
  };
  if (textOk && !title.empty()) draw(titleBlock, gap, gap / 2);
  for (size_t k = 0; textOk && k < cells.size(); ++k) {
    const int col = int(k) % columns, row = int(k) / columns;
    draw(labelBlocks[k], gap + col * (w + gap), titleStrip + row * (h + strip));
  }
  if (!textOk && warning)
    *warning = fontPath.empty()
                   ? "no TrueType font found (install fonts-dejavu-core): the labels are missing"
                   : "could not draw text with " + fontPath.string() + ": " + sheet.geterror();
  return detail::rgbOf(sheet);
}

namespace {

OIIO::ImageBufAlgo::TextAlignX textAlign(Canvas::Align a) {
  switch (a) {
    case Canvas::Align::Center:
      return OIIO::ImageBufAlgo::TextAlignX::Center;
    case Canvas::Align::Right:
      return OIIO::ImageBufAlgo::TextAlignX::Right;
    case Canvas::Align::Left:
      break;
  }
  return OIIO::ImageBufAlgo::TextAlignX::Left;
}

}  // namespace

FloatImage rasterize(const Canvas& canvas, const std::filesystem::path& fontPath, bool* textDrawn) {
  const int W = canvas.width, H = canvas.height;
  if (W < 1 || H < 1) throw std::invalid_argument("rasterize: the canvas has no pixels");
  OIIO::ImageBuf img(OIIO::ImageSpec(W, H, 3, OIIO::TypeDesc::FLOAT));
  OIIO::ImageBufAlgo::fill(img, OIIO::cspan<float>(canvas.background.data(), 3));
  const std::string font = fontPath.string();
  bool textOk = !font.empty();
  for (const Canvas::Op& op : canvas.ops) {
    if (const auto* l = std::get_if<Canvas::Line>(&op)) {
      OIIO::ImageBufAlgo::render_line(img, l->x0, l->y0, l->x1, l->y1,
                                      OIIO::cspan<float>(l->colour.data(), 3));
    } else if (const auto* b = std::get_if<Canvas::Box>(&op)) {
      OIIO::ImageBufAlgo::render_box(img, b->x0, b->y0, b->x1, b->y1,
                                     OIIO::cspan<float>(b->colour.data(), 3), b->fill);
    } else if (const auto* im = std::get_if<Canvas::Image>(&op)) {
      const FloatImage& p = im->image;
      if (p.channels != 3 || p.pixels.size() != size_t(p.width) * p.height * 3)
        throw std::invalid_argument("rasterize: an image that is not RGB of its size");
      OIIO::ImageBuf src(OIIO::ImageSpec(p.width, p.height, 3, OIIO::TypeDesc::FLOAT),
                         const_cast<float*>(p.pixels.data()));
      OIIO::ImageBufAlgo::paste(img, im->x, im->y, 0, 0, src);
    } else if (const auto* t = std::get_if<Canvas::Text>(&op); t && textOk) {
      textOk = OIIO::ImageBufAlgo::render_text(img, t->x, t->y, t->text, t->size, font,
                                               OIIO::cspan<float>(t->colour.data(), 3),
                                               textAlign(t->align));
    }
  }
  if (textDrawn) *textDrawn = textOk;
  return detail::rgbOf(img);
}

}  // namespace oiio

}  // namespace render
