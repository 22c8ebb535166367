// What the report's computation (report.cpp, rows.cpp) and its writers (markdown.cpp,
// csv.cpp, json.cpp, html.cpp, figures.cpp) share: the rows it makes and their ids, the
// timing rule, the verdict of the data, and the text of numbers and paths.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bake/report.h"
#include "gl/preview_renderer.h"
#include "mdf/lut.h"
#include "report/verdict.h"

namespace bake {

// Rec. 709 luminance of an RGB pixel.
double luminance(const float* p);

// A row's timing: `rounds` rounds of `perRound` frames (the rule of the preview's cost
// table, preview.cpp), the median round kept.
struct TimingRounds {
  int rounds, perRound;
};
TimingRounds timingRounds(int frames);

// The techniques of params.techniques (gouraud and nmap always, first). Throws InputError
// for an unknown name.
std::vector<render::Technique> reportTechniques(const ReportParams& p);
// The LUT layouts of params.lutResolutions, or the scene's.
std::vector<mdf::LutLayout> lutLayoutsOf(const ReportRequest& rq);
bool isLut(render::Technique t);
// "mdf_1spp", "lut-warp_16x64_ss4", "frame_moments_1spp": technique, LUT layout (may be
// empty), n×n samples, the filter (none: not named).
std::string rowId(const std::string& technique, const std::string& lut, int n,
                  mdf::Filter filter = mdf::Filter::None);
// The (technique, filter) pairs of the rows without a LUT, in order: params.filter none
// or both gives each technique unfiltered, moments or both each one with a filtered form
// filtered (after the unfiltered ones).
std::vector<std::pair<render::Technique, mdf::Filter>> reportShadings(const ReportParams& p);
// The row ids in the order computeReport makes them.
std::vector<std::string> rowIds(const ReportRequest& rq);
// The technique name of the rows of gltf-aniso with the maps fitted for the stock engine
// (MATH.md section 17), drawn where gltf-aniso is and the scene has a normal map surface.
inline constexpr const char* kFittedRow = "gltf-fitted";
bool hasFittedRow(const ReportRequest& rq);

// The verdict of the data (report/verdict.h), its noise estimates included (MATH.md
// section 15): computed on the first call, once the rows are final, and kept in d.
const Verdict& reportVerdict(const ReportData& d);
// Gouraud's 1-spp frame time (0 without that row).
double gouraudSeconds(const ReportData& d);

// A file as the report names it: relative to its directory (a reused reference may be
// elsewhere), so that the report reads the same wherever it is.
std::string inDir(const ReportData& d, const std::filesystem::path& file);
// Milliseconds of `seconds`, 3 decimals.
std::string fmtMs(double seconds);
// 2 decimals, or "" when not finite.
std::string fmtRatio(double x);

}  // namespace bake
