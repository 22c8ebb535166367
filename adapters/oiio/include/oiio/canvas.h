// A picture as a list of drawing operations (lines, boxes, text, images), rasterised by
// OpenImageIO's ImageBufAlgo: the report's plot is built as one, so that the code that
// lays it out does not depend on the library that draws it.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "oiio/image_io.h"

namespace render {

struct Canvas {
  using Colour = std::array<float, 3>;
  enum class Align { Left, Center, Right };
  struct Line {
    int x0, y0, x1, y1;
    Colour colour;
  };
  struct Box {
    int x0, y0, x1, y1;
    Colour colour;
    bool fill = false;
  };
  struct Text {
    int x, y;  // the baseline's start (Left), middle (Center) or end (Right)
    std::string text;
    int size;  // pixels
    Colour colour;
    Align align = Align::Left;
  };
  struct Image {
    int x, y;          // the top-left corner
    FloatImage image;  // RGB in [0, 1]
  };
  using Op = std::variant<Line, Box, Text, Image>;

  int width = 0, height = 0;
  Colour background{1, 1, 1};
  std::vector<Op> ops;  // drawn in order

  void line(int x0, int y0, int x1, int y1, Colour c) { ops.emplace_back(Line{x0, y0, x1, y1, c}); }
  void box(int x0, int y0, int x1, int y1, Colour c, bool fill = false) {
    ops.emplace_back(Box{x0, y0, x1, y1, c, fill});
  }
  void text(int x, int y, std::string s, int size, Colour c, Align a = Align::Left) {
    ops.emplace_back(Text{x, y, std::move(s), size, c, a});
  }
  void image(int x, int y, FloatImage im) { ops.emplace_back(Image{x, y, std::move(im)}); }
};

// The canvas as an RGB image. Text is drawn with the TrueType font at `fontPath` (none
// when it is empty); when the font does not load the rest is still drawn and
// `*textDrawn` (if given) is false.
FloatImage rasterize(const Canvas& canvas, const std::filesystem::path& fontPath,
                     bool* textDrawn = nullptr);

}  // namespace render
