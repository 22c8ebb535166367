// plot.png and plot.svg (writeReportPlot, bake/report.h): the plot of report/plot.h from
// the report's data.
#include <fmt/format.h>

#include "oiio/contact_sheet.h"
#include "oiio/image_io.h"
#include "report/common.h"
#include "report/figures.h"

namespace bake {

std::vector<PlotPoint> plotPoints(const ReportData& d, const Verdict& v) {
  std::vector<PlotPoint> points;
  for (size_t k = 0; k < d.rows.size(); ++k) {
    const ReportRow& r = d.rows[k];
    points.push_back({r.id, 1e3 * r.frameSeconds,
                      v.geometryDominates ? r.shadingRelRmse : r.relRmse, v.pareto[k]});
  }
  return points;
}

PlotText plotText(const ReportData& d, const Verdict& v) {
  return {
      fmt::format("{}: {} against frame time, {}x{}", d.sceneName,
                  v.geometryDominates ? "shading-only rel. RMSE" : "rel. RMSE", d.params.size,
                  d.params.size),
      fmt::format("frame time, ms ({})",
                  v.timer == "gl-timer-query" ? "GL timer queries" : "CPU clock around glFinish"),
      v.geometryDominates ? "shading rel. RMSE" : "rel. RMSE"};
}

std::string writeReportPlot(const ReportData& d, render::OutputSet& set, const fs::path& png,
                            const fs::path& svg) {
  const Verdict& v = reportVerdict(d);
  const std::vector<PlotPoint> points = plotPoints(d, v);
  std::string warning;
  const render::FloatImage img =
      errorTimePlotImage(points, plotText(d, v), render::defaultFontPath(), &warning);
  render::writeImage(set, png, img, {render::PixelType::UInt8, "zip"});
  set.addText(svg, errorTimePlotSvg(points, plotText(d, v)));
  return warning;
}

}  // namespace bake
