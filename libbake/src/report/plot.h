// The report's plot: error against frame time on log axes, a point per row labelled with
// its id, the Pareto front (report/verdict.h) joined and ringed in red. One layout, two
// renderings: SVG text (crisp at any zoom) and an image drawn on a render::Canvas
// (lines, boxes, text) for plot.png.
//
// Labels are placed so that none overlaps another label, a point or the frame: each tries
// a ring of positions around its point, nearest first; a label that finds no free place
// gets a number there instead and its id in the list beside the plot.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "oiio/image_io.h"

namespace bake {

struct PlotPoint {
  std::string label;
  double time = 0;   // x, > 0 (the report gives milliseconds)
  double error = 0;  // y, > 0
  bool pareto = false;
};

struct PlotText {
  std::string title, xLabel, yLabel;
};

// A label's box on the canvas (pixels, y down) and where it was put.
struct PlotLabel {
  size_t point = 0;
  std::string text;                            // the label, or its number when it did not fit
  double x = 0, y = 0, width = 0, height = 0;  // the box; text baseline at y + height
  bool numbered = false;
  bool leader = false;  // away from its point: a thin line joins them
};

struct PlotLayout {
  int width = 1100, height = 760, left = 100, right = 300, top = 60, bottom = 90;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // log10 of the axes' ends
  std::vector<size_t> shown;              // points drawn (positive coordinates)
  std::vector<PlotLabel> labels;
  double px(double time) const;
  double py(double error) const;
};

// The layout of `points` (positive coordinates only are shown). The margin on the right
// is widened only when some label is numbered (its id then listed there).
PlotLayout layoutErrorTimePlot(const std::vector<PlotPoint>& points);

// The plot as an SVG document.
std::string errorTimePlotSvg(const std::vector<PlotPoint>& points, const PlotText& text);

// The plot as an sRGB image. Text is drawn only when the font loads (`warning` then says
// why not).
render::FloatImage errorTimePlotImage(const std::vector<PlotPoint>& points, const PlotText& text,
                                      const std::filesystem::path& fontPath, std::string* warning);

// Text escaped for XML (SVG, HTML): & < > " '.
std::string xmlEscape(const std::string& text);

}  // namespace bake
