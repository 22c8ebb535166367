// The contact sheet of mdfbake preview: on narrow tiles (--size 64) each label's ink lies
// inside its own tile's column, above its image and below the image of the row above, and
// every label has ink. The tiles are black and the background is 0.08, so ink (> 0.3) is
// told apart from both.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "oiio/contact_sheet.h"

namespace {

struct Rect {
  int x0, y0, x1, y1;  // [x0, x1) x [y0, y1)
  bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; }
};

// The black tiles of the sheet, found by scanning: runs of exact zeros.
std::vector<Rect> findTiles(const render::FloatImage& s, int w, int h) {
  std::vector<Rect> tiles;
  auto at = [&](int x, int y) { return s.pixels[(size_t(y) * s.width + x) * 3]; };
  auto inTile = [&](int x, int y) {
    for (const Rect& r : tiles)
      if (r.contains(x, y)) return true;
    return false;
  };
  for (int y = 0; y + h <= s.height; ++y)
    for (int x = 0; x + w <= s.width; ++x)
      if (at(x, y) == 0.0f && !inTile(x, y) && at(x + w - 1, y + h - 1) == 0.0f)
        tiles.push_back({x, y, x + w, y + h});
  return tiles;
}

void checkLabelsInsideTiles(int size, int columns, const std::vector<std::string>& labels) {
  const std::filesystem::path font = render::defaultFontPath();
  if (font.empty()) GTEST_SKIP() << "no TrueType font (fonts-dejavu-core)";
  render::FloatImage black;
  black.width = black.height = size;
  black.channels = 3;
  black.pixels.assign(size_t(size) * size * 3, 0.0f);
  std::vector<render::ContactSheetCell> cells;
  for (const std::string& l : labels) cells.push_back({&black, l});
  std::string warning;
  const render::FloatImage sheet = render::makeContactSheet(cells, columns, "", font, &warning);
  ASSERT_TRUE(warning.empty()) << warning;

  const std::vector<Rect> tiles = findTiles(sheet, size, size);
  ASSERT_EQ(tiles.size(), labels.size()) << "the tiles were not found: the test is wrong";
  // The label box of tile k: its columns, from the bottom of the tile above (or the top of
  // the sheet) to its own top.
  std::vector<Rect> boxes;
  for (const Rect& t : tiles) {
    int top = 0;
    for (const Rect& u : tiles)
      if (u.x0 == t.x0 && u.y1 <= t.y0) top = std::max(top, u.y1);
    boxes.push_back({t.x0, top, t.x1, t.y0});
  }
  std::vector<long> ink(labels.size(), 0);
  long stray = 0;
  std::string firstStray;
  for (int y = 0; y < sheet.height; ++y)
    for (int x = 0; x < sheet.width; ++x) {
      const float v = sheet.pixels[(size_t(y) * sheet.width + x) * 3];
      bool inTile = false;
      for (const Rect& t : tiles) inTile = inTile || t.contains(x, y);
      if (inTile) {
        if (v != 0.0f && stray++ == 0)
          firstStray = "text over an image at " + std::to_string(x) + "," + std::to_string(y);
        continue;
      }
      if (v <= 0.3f) continue;
      bool boxed = false;
      for (size_t k = 0; k < boxes.size(); ++k)
        if (boxes[k].contains(x, y)) boxed = true, ++ink[k];
      if (!boxed && stray++ == 0)
        firstStray =
            "ink outside every label box at " + std::to_string(x) + "," + std::to_string(y);
    }
  EXPECT_EQ(stray, 0) << firstStray << " (size " << size << ", " << columns << " columns)";
  for (size_t k = 0; k < labels.size(); ++k) {
    // The tiles are found in reading order, as the cells were placed.
    EXPECT_GT(ink[k], 20) << "label \"" << labels[k] << "\" has (almost) no ink";
  }
}

const std::vector<std::string> kTechniques = {"gouraud",      "aniso",  "nmap",    "frame",   "mdf",
                                              "mdf-jacobian", "mobius", "lut-mdf", "lut-warp"};

TEST(ContactSheet, LabelsFitNarrowTilesInOneRow) {
  checkLabelsInsideTiles(64, 9, kTechniques);
}

TEST(ContactSheet, LabelsFitNarrowTilesInAColumn) {
  checkLabelsInsideTiles(64, 1, kTechniques);
}

TEST(ContactSheet, LongVariationLabelsWrap) {
  checkLabelsInsideTiles(64, 3, {"mdf-jacobian e=(1000, 10)", "mobius brushed 30 degrees", "nmap"});
}

TEST(ContactSheet, TinyTilesBreakWords) {
  checkLabelsInsideTiles(24, 2, {"mdf-jacobian", "lut-warp"});
}

}  // namespace

// A title of any length takes at most two lines of the sheet: the sheets of 20 KB titles
// are no taller than an untitled one plus two lines of the base font (12 px at 64² tiles,
// a line 1.5 font high) and the gap.
TEST(ContactSheet, ALongTitleIsCutToTwoLines) {
  const std::filesystem::path font = render::defaultFontPath();
  if (font.empty()) GTEST_SKIP() << "no TrueType font (fonts-dejavu-core)";
  render::FloatImage black;
  black.width = black.height = 64;
  black.channels = 3;
  black.pixels.assign(64 * 64 * 3, 0.0f);
  const std::vector<render::ContactSheetCell> cells(2, {&black, "mdf"});
  const auto heightFor = [&](const std::string& title) {
    return render::makeContactSheet(cells, 2, title, font, nullptr).height;
  };
  std::string words;
  while (words.size() < 20000) words += "lorem ipsum dolor ";
  const int untitled = heightFor(""), bound = untitled + 2 * 18 + 4;
  for (const std::string& title : {words, std::string(20000, 'x')}) {
    EXPECT_GT(heightFor(title), untitled);
    EXPECT_LE(heightFor(title), bound);
  }
}

// Automatic columns: for 4 to 12 cells of 64² with labels and a title, the sheet's aspect
// is within a factor 1.5 of 16:9 (4 cells: 4 x 1 is 2.6:1, 3 x 2 is 1.1:1; one row of 8 would
// be about 5:1), and no explicit column
// count gives one nearer; with pairs (autoColumns(2)) the count is even. Without a font the
// strips still take their height, so the bound holds either way.
TEST(ContactSheet, AutomaticColumnsMakeASheetNearSixteenByNine) {
  const std::filesystem::path font = render::defaultFontPath();
  render::FloatImage black;
  black.width = black.height = 64;
  black.channels = 3;
  black.pixels.assign(64 * 64 * 3, 0.0f);
  const auto miss = [](const render::FloatImage& s) {
    return std::abs(std::log(double(s.width) / s.height / (16.0 / 9.0)));
  };
  for (size_t n = 4; n <= 12; ++n) {
    const std::vector<render::ContactSheetCell> cells(n, {&black, "mdf-jacobian"});
    const render::FloatImage sheet =
        render::makeContactSheet(cells, render::autoColumns(), "a title", font, nullptr);
    EXPECT_LT(miss(sheet), std::log(1.5)) << n << " cells: " << sheet.width << "x" << sheet.height;
    for (int c = 1; c <= int(n); ++c)
      EXPECT_GE(miss(render::makeContactSheet(cells, c, "a title", font, nullptr)),
                miss(sheet) - 1e-12)
          << n << " cells, " << c << " columns";
    if (n % 2 == 0) {
      const render::FloatImage pairs =
          render::makeContactSheet(cells, render::autoColumns(2), "a title", font, nullptr);
      const int gap = 4, columns = (pairs.width - gap) / (64 + gap);
      EXPECT_EQ(columns % 2, 0) << n << " cells: " << pairs.width;
    }
  }
}
