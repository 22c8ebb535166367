// The report's stability section (MATH.md section 8): the CPU sweep (report/stability.h)
// and the GLSL sweep (report/glsl_sweep.h) run, and their results as the report keeps
// them: JSON for report.json, the text of stability.md, and report.md's summary line.
#pragma once

#include "bake/report.h"
#include "gl/gl_context.h"

namespace bake {

// Runs both sweeps (the GLSL one on `context`, made current) and fills data.stability,
// data.stabilityMarkdown and the summary (stabilityCases, stabilityNonFinite,
// stabilityWorst, stabilityWorstAt).
void addStabilitySection(ReportData& data, render::GlContext& context);

}  // namespace bake
