// The report's two figures from its data, as plot.png / plot.svg, contact_sheet.png and
// report.html draw them: the plot's points and text (report/plot.h), and the contact
// sheet of the reference, its noise, the heat maps' colour bar and every row with its
// heat map.
#pragma once

#include <string>
#include <vector>

#include "bake/report.h"
#include "report/plot.h"
#include "report/verdict.h"

namespace bake {

// A point per row: frame time (ms) against the error the verdict ranks by.
std::vector<PlotPoint> plotPoints(const ReportData& d, const Verdict& v);
PlotText plotText(const ReportData& d, const Verdict& v);

// The heat maps' full scale: 10% of the reference's peak luminance.
double heatScale(const ReportData& d);

// The contact sheet: the reference, its noise, the colour bar, the shading-only reference
// (scenes with pits), then each row and its heat map against the reference the verdict
// ranks by (the shading-only one when the geometry dominates). `warning`: text not drawn
// (no font), or "".
render::FloatImage contactSheet(const ReportData& d, std::string* warning);

}  // namespace bake
