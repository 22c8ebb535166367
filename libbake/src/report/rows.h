// The report's rows (report.h, ReportRow): every technique drawn by the preview's
// renderer on the report's camera, at 1 sample per pixel and supersampled, timed, and
// measured against the reference.
#pragma once

#include "bake/report.h"
#include "gl/gl_context.h"
#include "stage_util.h"

namespace bake {

// The references a row is measured against: the full one, and the shading-only one
// (null for a scene without pits; each row's shadingRelRmse is then its relRmse).
struct RowReferences {
  const render::FloatImage& full;
  const render::FloatImage* shadingOnly = nullptr;
};

// Draws and times the rows of rowIds(request), in that order, into data.rows (and
// data.gpuTimer), the LUT rows with their tables tabulated here (bakeSeconds). Progress:
// one update a row. Throws Interrupted.
void drawReportRows(const ReportRequest& request, const SceneAssets& assets,
                    render::GlContext& context, const RowReferences& references, ReportData& data,
                    Progress& progress);

}  // namespace bake
