// The report's plot: error against run time on log axes, drawn on a render::Canvas
// (lines, boxes, text), a point per row, the Pareto front
// (no other point is both faster and closer) joined and ringed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace bake {

struct PlotPoint {
  std::string label;
  double seconds = 0;  // x, > 0
  double error = 0;    // y, > 0
};

// Indices of the points on the Pareto front, by increasing time.
std::vector<size_t> paretoFront(const std::vector<PlotPoint>& points);

// Writes a PNG. Points with a non-positive coordinate are left out. Text is drawn only
// when the font loads (`warning` then says why not). Throws std::runtime_error on a
// write failure.
void writeErrorTimePlot(const std::filesystem::path& png, const std::vector<PlotPoint>& points,
                        const std::string& title, const std::string& xLabel,
                        const std::string& yLabel, const std::filesystem::path& fontPath,
                        std::string* warning);

}  // namespace bake
