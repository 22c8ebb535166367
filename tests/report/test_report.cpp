// mdfbake report end to end: its numbers recomputed here from the EXRs it wrote (an
// independent implementation of the measures documented in libbake/include/bake/report.h), the
// reference cache used on a second run, and bad input refused with exit status 2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "../cli/cli_harness.h"
#include "oiio/image_io.h"

namespace {

// The plane, camera, material and light of every scene of these tests, with `normalMap`
// after them (TOML of a [normal_map] table, or empty for none).
std::string sceneText(const std::string& title, const std::string& normalMap) {
  return "title = \"" + title + "\"\n" + R"toml([geometry]
shape = "plane"
size = 2.0
rotation = [-55, 0, 0]
[camera]
position = [0, 0, 2.6]
fov = 40
[material]
ex = 200
ey = 10
[[light]]
direction = [0.0, 0.55, 0.8]
intensity = 3.0
)toml" + normalMap;
}

// A small plane with a few large pits: 100 grid cells a tile, 32² pixels, 4 spp.
const std::string kScene = sceneText("report test", R"toml([normal_map]
tiling = 1
[normal_map.pits]
count = 12
radius = 0.08
depth = 0.7
size = 64
samples = 2
seed = 4
)toml");

const std::string kArgs =
    " --size 32 --spp 4 --techniques aniso,mdf,lut-mdf --lut-resolutions 4x16 "
    "--supersample 2 --frames 2 --quiet --json";

std::vector<std::map<std::string, std::string>> readCsv(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) head.push_back(f);
  }
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string f;
    std::map<std::string, std::string> row;
    for (size_t k = 0; k < head.size() && std::getline(ss, f, ','); ++k) row[head[k]] = f;
    if (f.empty() && head.back() != "" && row.size() < head.size()) row[head.back()] = "";
    rows.push_back(row);
  }
  return rows;
}

double lum(const float* p) {
  return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}
double tone(double x) {
  x = std::max(x, 0.0);
  x = x / (1 + x);
  return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
}

struct Measures {
  double rel, max, highlight, psnr;
};

Measures measure(const render::FloatImage& a, const render::FloatImage& r) {
  const size_t n = size_t(r.width) * r.height;
  double peakLum = 0, peak = 0;
  for (size_t k = 0; k < n; ++k) {
    peakLum = std::max(peakLum, lum(&r.pixels[k * 3]));
    for (int c = 0; c < 3; ++c) peak = std::max(peak, double(r.pixels[k * 3 + c]));
  }
  double se = 0, sr = 0, hse = 0, hsr = 0, mx = 0, tse = 0;
  for (size_t k = 0; k < n; ++k) {
    const bool hi = lum(&r.pixels[k * 3]) > 0.1 * peakLum;
    for (int c = 0; c < 3; ++c) {
      const double x = a.pixels[k * a.channels + c], y = r.pixels[k * 3 + c];
      se += (x - y) * (x - y);
      sr += y * y;
      if (hi) hse += (x - y) * (x - y), hsr += y * y;
      mx = std::max(mx, std::abs(x - y));
      tse += std::pow(tone(x) - tone(y), 2);  // exposure 1 in the scene
    }
  }
  return {std::sqrt(se / sr), mx / peak, std::sqrt(hse / hsr),
          10 * std::log10(double(3 * n) / tse)};
}

std::string jsonField(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return "";
  auto start = at + key.size() + 3;
  if (json[start] == '"') return json.substr(start + 1, json.find('"', start + 1) - start - 1);
  return json.substr(start, json.find_first_of(",}", start) - start);
}

std::string fmtCount(long long n) {
  return std::to_string(n);
}

// Every row's pareto flag recomputed from the CSV's own columns (frame_ms and the column
// the verdict ranks by), rank a permutation ordered by that column, the verdict's front
// and budgets consistent with them.
void checkVerdictColumns(const std::vector<std::map<std::string, std::string>>& rows,
                         const nlohmann::json& j) {
  const nlohmann::json& v = j.at("verdict");
  const std::string by = v.at("rankedBy");
  ASSERT_TRUE(by == "rel_rmse" || by == "shading_rel_rmse") << by;
  // A row no better than a flat image (the verdict's flatRelRmse) is on no front and
  // dominates none.
  const double flat = v.at("noise").at("flatRelRmse");
  ASSERT_GT(flat, 0);
  ASSERT_LE(flat, 1);
  const auto isFlat = [&](const std::map<std::string, std::string>& r) {
    return std::stod(r.at(by)) >= flat;
  };
  std::vector<int> ranks;
  for (const auto& a : rows) {
    const double ta = std::stod(a.at("frame_ms")), ea = std::stod(a.at(by));
    bool dominated = isFlat(a);
    for (const auto& b : rows) {
      const double tb = std::stod(b.at("frame_ms")), eb = std::stod(b.at(by));
      if (&a != &b && !isFlat(b) && tb <= ta && eb <= ea && (tb < ta || eb < ea)) dominated = true;
    }
    EXPECT_EQ(std::count(v.at("flat").begin(), v.at("flat").end(), a.at("id")) > 0, isFlat(a))
        << a.at("id");
    EXPECT_EQ(a.at("pareto"), dominated ? "false" : "true") << a.at("id");
    const bool inFront = std::count(v.at("front").begin(), v.at("front").end(), a.at("id")) > 0;
    EXPECT_EQ(inFront, !dominated) << a.at("id");
    ranks.push_back(std::stoi(a.at("rank")));
    for (const auto& b : rows) {
      if (std::stod(b.at(by)) < ea) {
        EXPECT_LT(std::stoi(b.at("rank")), ranks.back()) << a.at("id");
      }
    }
  }
  std::vector<int> sorted = ranks;
  std::sort(sorted.begin(), sorted.end());
  for (size_t k = 0; k < sorted.size(); ++k) EXPECT_EQ(sorted[k], int(k + 1));
  // JSON rows agree with the CSV.
  ASSERT_EQ(j.at("rows").size(), rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    EXPECT_EQ(j["rows"][k]["pareto"].get<bool>(), rows[k].at("pareto") == "true");
    EXPECT_EQ(j["rows"][k]["rank"].get<int>(), std::stoi(rows[k].at("rank")));
  }
  // Each budget's choice: within budget × nmap_1spp's frame, no better than flat left out,
  // and no row within it ranked better.
  double nmap = 0;
  for (const auto& r : rows)
    if (r.at("id") == "nmap_1spp") nmap = std::stod(r.at("frame_ms"));
  ASSERT_GT(nmap, 0);
  for (const auto& b : v.at("budgets")) {
    const double limit = b.at("budget").get<double>() * nmap;
    int bestRank = 1 << 30;
    std::string best;
    for (const auto& r : rows)
      if (!isFlat(r) && std::stod(r.at("frame_ms")) <= limit * (1 + 1e-5) &&
          std::stoi(r.at("rank")) < bestRank)
        bestRank = std::stoi(r.at("rank")), best = r.at("id");
    EXPECT_EQ(b.at("best").is_null() ? "" : b.at("best").get<std::string>(), best) << b;
  }
}

TEST(CliReport, NumbersRecomputeFromItsExrsAndTheCacheIsUsed) {
  const auto dir = testing_cli::scratchDir("report");
  const auto scene = dir / "scene.toml";
  std::ofstream(scene) << kScene;
  const auto out = dir / "out";
  const auto r1 = testing_cli::run("report " + scene.string() + " -o " + out.string() + kArgs);
  ASSERT_EQ(r1.status, 0) << r1.err;
  EXPECT_EQ(jsonField(r1.out, "referenceCached"), "false") << r1.out;
  for (const char* f : {"report.md", "report.csv", "report.json", "report.html", "plot.png",
                        "plot.svg", "contact_sheet.png", "stability.md"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;

  const std::string json = testing_cli::readFile(out / "report.json");
  const std::string refName = jsonField(json, "file");
  ASSERT_FALSE(refName.empty()) << json;
  const render::FloatImage ref = render::readImage(out / refName);
  ASSERT_EQ(ref.width, 32);

  const std::string shadingName = jsonField(json, "shadingOnlyFile");
  ASSERT_FALSE(shadingName.empty()) << json;
  const render::FloatImage shadingRef = render::readImage(out / shadingName);
  EXPECT_NEAR(std::stod(jsonField(json, "geometryRelRmse")), measure(shadingRef, ref).rel, 1e-5);

  const auto rows = readCsv(out / "report.csv");
  // gouraud and nmap (always), aniso, mdf, lut-mdf 4x16, each at 1 spp and 2x2.
  ASSERT_EQ(rows.size(), 10u);
  bool sawLut = false;
  for (const auto& row : rows) {
    const render::FloatImage img = render::readImage(out / row.at("image"));
    const Measures m = measure(img, ref);
    const std::string id = row.at("id");
    EXPECT_NEAR(std::stod(row.at("rel_rmse")), m.rel, 1e-5 * m.rel + 1e-9) << id;
    EXPECT_NEAR(std::stod(row.at("max_error")), m.max, 1e-5 * m.max + 1e-9) << id;
    EXPECT_NEAR(std::stod(row.at("highlight_rel_rmse")), m.highlight, 1e-5 * m.highlight + 1e-9)
        << id;
    EXPECT_NEAR(std::stod(row.at("psnr_db")), m.psnr, 1e-4) << id;
    const double shading = measure(img, shadingRef).rel;
    EXPECT_NEAR(std::stod(row.at("shading_rel_rmse")), shading, 1e-5 * shading + 1e-9) << id;
    EXPECT_GT(std::stod(row.at("frame_ms")), 0) << id;
    if (row.at("technique") == "lut-mdf") {
      sawLut = true;
      EXPECT_EQ(row.at("lut"), "4x16");
      EXPECT_GT(std::stod(row.at("bake_ms")), 0);
    }
  }
  EXPECT_TRUE(sawLut);
  checkVerdictColumns(rows, nlohmann::json::parse(json));
  // The noise figures from the EXRs: the reference's own rel. RMSE sqrt(Σ var / Σ R²) and
  // the flat image of its mean colour, against the reference the verdict ranks with.
  {
    const nlohmann::json verdict = nlohmann::json::parse(json).at("verdict");
    const bool shadingRanks = verdict.at("rankedBy") == "shading_rel_rmse";
    const render::FloatImage& against = shadingRanks ? shadingRef : ref;
    const std::string varName =
        shadingRanks
            ? shadingName.substr(0, shadingName.size() - 4) + ".variance.exr"
            : nlohmann::json::parse(json).at("reference").at("variance").get<std::string>();
    const render::FloatImage var = render::readImage(out / varName);
    double sv = 0, sr = 0, mean[3] = {0, 0, 0}, flat = 0;
    const size_t n = size_t(against.width) * against.height;
    for (size_t k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c) {
        sv += var.pixels[k * var.channels + c];
        sr += std::pow(against.pixels[k * against.channels + c], 2);
        mean[c] += against.pixels[k * against.channels + c] / double(n);
      }
    for (size_t k = 0; k < n; ++k)
      for (int c = 0; c < 3; ++c)
        flat += std::pow(against.pixels[k * against.channels + c] - mean[c], 2);
    EXPECT_NEAR(verdict.at("noise").at("referenceRelRmse").get<double>(), std::sqrt(sv / sr), 1e-6);
    EXPECT_NEAR(verdict.at("noise").at("flatRelRmse").get<double>(), std::sqrt(flat / sr), 1e-6);
    EXPECT_EQ(verdict.at("noise").at("sigma").size(), rows.size());
  }

  // The verdict at the top of report.md, in plain words before how it was reached, the stability
  // sweep in its own file with a one-line summary here.
  const std::string md = testing_cli::readFile(out / "report.md");
  EXPECT_LT(md.find("## Verdict"), md.find("## Error against the reference")) << md;
  EXPECT_LT(md.find("## Verdict\n\n- Within "), md.find("### How the verdict was reached")) << md;
  EXPECT_LT(md.find("The reference's own noise"), md.find("### How the verdict was reached")) << md;
  EXPECT_NE(md.find(", ship "), std::string::npos) << md;
  EXPECT_NE(md.find("[stability.md](stability.md)"), std::string::npos) << md;
  EXPECT_EQ(md.find("| variant | cases |"), std::string::npos) << md;
  EXPECT_NE(testing_cli::readFile(out / "stability.md").find("| variant | cases |"),
            std::string::npos);
  const nlohmann::json summary = nlohmann::json::parse(json)["stabilitySummary"];
  EXPECT_GT(summary["cases"].get<long long>(), 100000) << summary;
  EXPECT_EQ(summary["nonFinite"].get<long long>(), 0) << summary;
  EXPECT_NE(md.find(fmtCount(summary["cases"].get<long long>()) + " cases"), std::string::npos)
      << md;
  // The stability sweep covers every variant (its numbers are asserted by test_stability),
  // looked for in its own array: the GLSL sweep's entries below have the same prefix.
  const auto cpuFrom = json.find("\"stability\":{\"variants\":[");
  const auto cpuTo = json.find("],\"warps\":[", cpuFrom);
  ASSERT_NE(cpuFrom, std::string::npos) << json;
  ASSERT_NE(cpuTo, std::string::npos) << json;
  const std::string cpuSweep = json.substr(cpuFrom, cpuTo - cpuFrom);
  for (const char* v : {"aniso", "nmap", "frame", "mdf", "mdf-jacobian", "mobius", "gltf-aniso"})
    EXPECT_NE(cpuSweep.find(std::string("{\"variant\":\"") + v + "\",\"cases\":"),
              std::string::npos)
        << v;
  // The GLSL sweep (report/glsl_sweep.h): every variant through mdf.glsl, no NaN/Inf or
  // negative D, and off the rim within 1e-2 of libmdf double, floored at 1e-6 of the peak
  // (measured on llvmpipe: 2.1e-3 mdf, 1.8e-3 mdf-jacobian, 1.4e-4 frame, under 2e-5 the
  // others).
  const auto glsl = json.find("\"glsl\":{");
  ASSERT_NE(glsl, std::string::npos) << json;
  for (const char* v : {"aniso", "nmap", "frame", "mdf", "mdf-jacobian", "mobius", "gltf-aniso"}) {
    const auto at = json.find(std::string("{\"variant\":\"") + v + "\"", glsl);
    ASSERT_NE(at, std::string::npos) << v;
    const std::string obj = json.substr(at, json.find('}', at) - at + 1);
    EXPECT_GT(std::stoll(jsonField(obj, "cases")), 50000) << obj;
    EXPECT_EQ(jsonField(obj, "nonFinite"), "0") << obj;
    EXPECT_EQ(jsonField(obj, "negative"), "0") << obj;
    EXPECT_LT(std::stod(jsonField(obj, "worstVsDouble")), 1e-2) << obj;
  }

  // Second run: the reference is read from the cache, not rendered again.
  const auto mtime = std::filesystem::last_write_time(out / refName);
  const auto r2 = testing_cli::run("report " + scene.string() + " -o " + out.string() + kArgs);
  ASSERT_EQ(r2.status, 0) << r2.err;
  EXPECT_EQ(jsonField(r2.out, "referenceCached"), "true") << r2.out;
  EXPECT_EQ(std::filesystem::last_write_time(out / refName), mtime);
  EXPECT_NE(testing_cli::readFile(out / "report.md").find("cached"), std::string::npos);

  // Another spp is another reference: not the cached one.
  const auto r3 =
      testing_cli::run("report " + scene.string() + " -o " + out.string() +
                       " --size 32 --spp 1 --techniques aniso --supersample 1 --frames 1 --quiet "
                       "--json --no-convergence --no-stability");
  ASSERT_EQ(r3.status, 0) << r3.err;
  EXPECT_EQ(jsonField(r3.out, "referenceCached"), "false") << r3.out;
}

// The scene of the accuracy tests: kScene's plane, camera and light with `pits` (TOML of a
// [normal_map] table, or empty for none).
std::string accuracyScene(const std::string& pits) {
  return sceneText("report accuracy", pits);
}

const char* kPits = R"toml([normal_map]
tiling = 1
[normal_map.pits]
count = 12
radius = 0.08
size = 256
samples = 2
seed = 4
depth = )toml";

struct Accuracy {
  std::map<std::string, double> rel, shading;  // by row id
  std::map<std::string, int> rank;             // the verdict's, by row id
  std::string geometry;                        // geometryRelRmse as written ("null": no pits)
  nlohmann::json verdict;
};

Accuracy reportAccuracy(const std::string& name, const std::string& sceneText) {
  const auto dir = testing_cli::scratchDir(name);
  std::ofstream(dir / "scene.toml") << sceneText;
  const auto r =
      testing_cli::run("report " + (dir / "scene.toml").string() + " -o " + (dir / "out").string() +
                       " --size 48 --spp 16 --techniques aniso,nmap,frame,mdf,mdf-jacobian,mobius "
                       "--supersample 4 --frames 1 --no-convergence --no-stability --quiet --json");
  Accuracy a;
  EXPECT_EQ(r.status, 0) << r.err;
  for (const auto& row : readCsv(dir / "out" / "report.csv")) {
    a.rel[row.at("id")] = std::stod(row.at("rel_rmse"));
    a.shading[row.at("id")] = std::stod(row.at("shading_rel_rmse"));
    a.rank[row.at("id")] = std::stoi(row.at("rank"));
  }
  const std::string json = testing_cli::readFile(dir / "out" / "report.json");
  a.geometry = jsonField(json, "geometryRelRmse");
  a.verdict = nlohmann::json::parse(json).at("verdict");
  return a;
}

const char* kPitTechniques[] = {"frame", "mdf", "mdf-jacobian", "mobius"};

// The stock model with the maps fitted for it (gltf-fitted, MATH.md section 17) against
// the same model with the material's lobe (gltf-aniso), on deep pits (the geometry moves
// the reference 0.70) and on a brushed lobe (ex 200, ey 10) where the file keeps the
// extension, and on a narrow isotropic lobe (e 400) where it leaves it out: no worse
// against either reference, at 1 spp and supersampled. The map's texels are about the
// 1 spp pixels: under strong minification an engine's own mips of the fitted roughness
// (a linear mean) blur the flat texels beside the walls (section 17.5).
TEST(CliReport, FittedMapsAreNoWorseThanThePlainOnesForTheStockModel) {
  for (const auto& [lobe, model] : {std::pair{"ex = 200\ney = 10", "extension"},
                                    std::pair{"ex = 400\ney = 400", "isotropic"}}) {
    const auto dir = testing_cli::scratchDir("report-fitted");
    std::string text = accuracyScene(std::string(kPits) + "0.2\n");
    text.replace(text.find("ex = 200\ney = 10"), std::string("ex = 200\ney = 10").size(), lobe);
    std::ofstream(dir / "scene.toml") << text;
    const auto r = testing_cli::run("report " + (dir / "scene.toml").string() + " -o " +
                                    (dir / "out").string() +
                                    " --size 48 --spp 16 --techniques frame,gltf-aniso "
                                    "--supersample 2 --frames 1 --no-convergence --no-stability "
                                    "--quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    std::map<std::string, double> rel, shading;
    for (const auto& row : readCsv(dir / "out" / "report.csv")) {
      rel[row.at("id")] = std::stod(row.at("rel_rmse"));
      shading[row.at("id")] = std::stod(row.at("shading_rel_rmse"));
    }
    const nlohmann::json j =
        nlohmann::json::parse(testing_cli::readFile(dir / "out" / "report.json"));
    EXPECT_EQ(j.at("fitted").at("model"), model) << lobe;
    for (const char* n : {"_1spp", "_ss2"}) {
      const std::string fitted = std::string("gltf-fitted") + n,
                        plain = std::string("gltf-aniso") + n;
      ASSERT_TRUE(shading.count(fitted)) << "no " << fitted << " row";
      EXPECT_LE(shading.at(fitted), shading.at(plain)) << lobe << n;
      EXPECT_LE(rel.at(fitted), rel.at(plain)) << lobe << n;
      RecordProperty(std::string(model) + fitted, std::to_string(shading.at(fitted)));
      RecordProperty(std::string(model) + plain, std::to_string(shading.at(plain)));
    }
    std::filesystem::remove_all(dir);
  }
}

// The conventions shared by the reference (height field) and the preview (normal map):
// orientation, v direction, tangent, tiling, camera, lights, exposure. Each bound below
// fails by far when one of them differs: with the field flipped in v against the map (the
// preview's bug before commit c1abb11), frame_ss4 was 0.33 in the shallow test (bound 0.15)
// and 0.80 in the deep one (bound 0.25). Measured values (2026-12-13) in the comments; 48²,
// 16 spp.
TEST(CliReport, FlatPlaneEveryTechniqueMatchesTheReference) {
  const Accuracy a = reportAccuracy("report-flat", accuracyScene(""));
  EXPECT_EQ(a.geometry, "null");
  for (const char* t : {"aniso", "nmap", "frame", "mdf", "mdf-jacobian", "mobius"}) {
    // Without a normal map every variant is the reference's BRDF; what is left is the
    // reference's noise and, at 1 spp, the aliased edge of the plane (0.0096 and 0.074).
    EXPECT_LT(a.rel.at(std::string(t) + "_ss4"), 0.03) << t;
    EXPECT_LT(a.rel.at(std::string(t) + "_1spp"), 0.15) << t;
  }
}

TEST(CliReport, ShallowPitsTechniquesThatModelThemBeatAniso) {
  // Depth ratio 0.05: parallax and shadows are small (the geometry moves the reference
  // 0.045 from its shading-only version), so the full reference judges the shading.
  const Accuracy a = reportAccuracy("report-shallow", accuracyScene(std::string(kPits) + "0.05\n"));
  ASSERT_NE(a.geometry, "null");
  EXPECT_LT(std::stod(a.geometry), 0.1);
  // frame is the reference's own BRDF on the normal map: 0.074.
  EXPECT_LT(a.rel.at("frame_ss4"), 0.15);
  // Every technique that models the pits well ahead of aniso (0.263): frame 0.074, mdf
  // 0.123, mdf-jacobian 0.114, mobius 0.108; nmap (the paper's N-Map lobe) 0.217.
  for (const char* t : kPitTechniques)
    EXPECT_LT(a.rel.at(std::string(t) + "_ss4"), 0.6 * a.rel.at("aniso_ss4")) << t;
  EXPECT_LT(a.rel.at("nmap_ss4"), a.rel.at("aniso_ss4"));
  // The verdict: the geometry is small, so the full error ranks, and the techniques that
  // model the pits rank ahead of nmap, supersampled and at 1 spp.
  EXPECT_FALSE(a.verdict.at("geometryDominates").get<bool>()) << a.verdict;
  EXPECT_EQ(a.verdict.at("rankedBy"), "rel_rmse");
  for (const char* t : kPitTechniques)
    for (const char* n : {"_ss4", "_1spp"})
      EXPECT_LT(a.rank.at(std::string(t) + n), a.rank.at(std::string("nmap") + n)) << t << n;
}

TEST(CliReport, DeepPitsGeometryIsToldApartFromShading) {
  // Depth ratio 0.7, pits 4 pixels across, 55° from the normal: the real geometry moves
  // the reference 0.70 from its shading-only version, and every technique is near aniso
  // against the full reference; against the shading-only one the pit techniques lead.
  const Accuracy a = reportAccuracy("report-deep", accuracyScene(std::string(kPits) + "0.7\n"));
  ASSERT_NE(a.geometry, "null");
  EXPECT_GT(std::stod(a.geometry), 0.3);
  // frame 0.141, mdf 0.274, mdf-jacobian 0.277, mobius 0.210; aniso 0.582.
  EXPECT_LT(a.shading.at("frame_ss4"), 0.25);
  for (const char* t : kPitTechniques)
    EXPECT_LT(a.shading.at(std::string(t) + "_ss4"), 0.6 * a.shading.at("aniso_ss4")) << t;
  // The verdict says the geometry dominates and ranks by the shading-only error, by which
  // the pit techniques lead nmap.
  EXPECT_TRUE(a.verdict.at("geometryDominates").get<bool>()) << a.verdict;
  EXPECT_EQ(a.verdict.at("rankedBy"), "shading_rel_rmse");
  EXPECT_NE(a.verdict.at("sentences").at("ranking").get<std::string>().find("geometry"),
            std::string::npos);
  for (const char* t : kPitTechniques)
    EXPECT_LT(a.rank.at(std::string(t) + "_ss4"), a.rank.at("nmap_ss4")) << t;
}

// The sphere traced on its own shape (MATH.md section 13): the shading-only reference (the
// smooth sphere shaded with the pits' analytic normals in its tangent frame) is what
// `frame` draws from the normal map, supersampled 4 × 4, within the reference's noise.
// The statistic is the mean square difference over the reference's estimated variance of
// its pixel means (Σ var, from its variance EXR: an overestimate under stratification):
// it is about 1 when the two agree and only the reference's noise separates them; the
// 16 box-filtered samples of `frame` and its 256² map's filtering add their own share.
// Measured: frame_ss4 1.10, aniso_ss4 (the pits ignored) 31.9, and 137 with the field
// flipped in v against the map; the bound is 4 (the RMS difference within twice the
// reference's standard error).
TEST(CliReport, SphereShadingOnlyReferenceAgreesWithFrameWithinItsNoise) {
  const auto dir = testing_cli::scratchDir("report-sphere");
  std::ofstream(dir / "scene.toml") << R"toml(title = "report sphere"
[geometry]
shape = "sphere"
radius = 1
[camera]
position = [0, 0, 3.6]
fov = 35
[material]
ex = 200
ey = 10
brushing = 20
[[light]]
direction = [0.4, 0.5, 0.8]
intensity = 3.0
[normal_map]
tiling = [2, 1]
[normal_map.pits]
count = 14
radius = 0.07
depth = 0.4
size = 256
samples = 2
seed = 4
)toml";
  const auto out = dir / "out";
  const auto r =
      testing_cli::run("report " + (dir / "scene.toml").string() + " -o " + out.string() +
                       " --size 40 --spp 16 --techniques aniso,frame --supersample 4 --frames 1 "
                       "--no-convergence --no-stability --quiet --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string json = testing_cli::readFile(out / "report.json");
  const std::string shadingName = jsonField(json, "shadingOnlyFile");
  ASSERT_FALSE(shadingName.empty()) << json;
  std::filesystem::path shadingVariance = out / shadingName;
  shadingVariance.replace_extension();
  const render::FloatImage ref = render::readImage(out / shadingName);
  const render::FloatImage var = render::readImage(shadingVariance.string() + ".variance.exr");
  auto ratio = [&](const std::string& row) {
    const render::FloatImage img = render::readImage(out / "images" / (row + ".exr"));
    double se = 0, sv = 0;
    for (int k = 0; k < ref.width * ref.height; ++k)
      for (int c = 0; c < 3; ++c) {
        const double d = img.pixels[size_t(k) * img.channels + c] - ref.pixels[size_t(k) * 3 + c];
        se += d * d;
        sv += var.pixels[size_t(k) * 3 + c];
      }
    EXPECT_GT(sv, 0);
    return se / sv;
  };
  const double frame = ratio("frame_ss4"), aniso = ratio("aniso_ss4");
  EXPECT_LT(frame, 4) << "frame: mean square difference / mean variance";
  EXPECT_GT(aniso, 4) << "aniso: mean square difference / mean variance";
  std::printf(
      "sphere: mean square difference / reference variance: frame_ss4 %.3f, aniso_ss4 %.3f\n",
      frame, aniso);
  // The sphere is traced on its own shape: report.md names no plane version of it.
  EXPECT_EQ(testing_cli::readFile(out / "report.md").find("plane version"), std::string::npos);
}

// report.html opened in headless Chromium: every image (the SVG plot, the colour bar, the
// contact sheet, all data URIs) decoded, as the page's own script reports in its title,
// and a screenshot taken. Skipped where Debian's chromium is not installed.
TEST(CliReport, HtmlOpensInHeadlessChromiumWithEveryImage) {
  const std::filesystem::path chromium = "/usr/bin/chromium";
  if (!std::filesystem::exists(chromium))
    GTEST_SKIP() << chromium << " is absent (Debian package chromium): report.html not opened";
  const auto dir = testing_cli::scratchDir("report-html");
  std::ofstream(dir / "scene.toml") << kScene;
  const auto out = dir / "out";
  const auto r =
      testing_cli::run("report " + (dir / "scene.toml").string() + " -o " + out.string() +
                       " --size 32 --spp 2 --techniques mdf --supersample 1 --frames 1 "
                       "--no-convergence --no-stability --quiet --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = testing_cli::readFile(out / "report.html");
  EXPECT_EQ(html.find("src=\"images/"), std::string::npos) << "an image not inlined";
  EXPECT_NE(html.find("Verdict"), std::string::npos);
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --disable-background-networking "
      "--disable-component-update --disable-sync --no-first-run --user-data-dir=";
  const std::string url = " file://" + std::filesystem::absolute(out / "report.html").string();
  const auto dom = dir / "dom.html", shot = dir / "shot.png";
  const int domStatus =
      std::system(("timeout 120 " + chromium.string() + flags + (dir / "profile-dom").string() +
                   " --dump-dom" + url + " > " + dom.string() + " 2> " + (dir / "dom.err").string())
                      .c_str());
  ASSERT_EQ(domStatus, 0) << testing_cli::readFile(dir / "dom.err");
  // Three images: the plot, the colour bar, the contact sheet.
  EXPECT_NE(testing_cli::readFile(dom).find("<title>images-ok 3</title>"), std::string::npos)
      << testing_cli::readFile(dom).substr(0, 400);
  const int shotStatus =
      std::system(("timeout 120 " + chromium.string() + flags + (dir / "profile-shot").string() +
                   " --window-size=1280,2400 --screenshot=" + shot.string() + url + " > " +
                   (dir / "shot.err").string() + " 2>&1")
                      .c_str());
  ASSERT_EQ(shotStatus, 0) << testing_cli::readFile(dir / "shot.err");
  const render::FloatImage img = render::readImage(shot);
  EXPECT_EQ(img.width, 1280);
  // Not blank: some pixels far from the white page (text, the plot, the images).
  size_t dark = 0;
  for (size_t k = 0; k + 2 < img.pixels.size(); k += size_t(img.channels))
    if (img.pixels[k] + img.pixels[k + 1] + img.pixels[k + 2] < 1.5) ++dark;
  EXPECT_GT(dark, size_t(img.width) * 20) << "the screenshot is nearly blank";
}

// The timer: auto is the CPU clock on a software rasteriser and GL timer queries on a
// GPU, as the verdict says; --timer gl runs the query path wherever (llvmpipe answers
// GL_TIME_ELAPSED queries too) and gives positive frame times.
TEST(CliReport, TheTimerIsChosenByTheRendererAndNamed) {
  const auto dir = testing_cli::scratchDir("report-timer");
  std::ofstream(dir / "scene.toml") << kScene;
  for (const std::string timer : {"auto", "gl"}) {
    const auto out = dir / timer;
    const auto r = testing_cli::run("report " + (dir / "scene.toml").string() + " -o " +
                                    out.string() + " --timer " + timer +
                                    " --size 16 --spp 1 --techniques mdf --supersample 1 "
                                    "--frames 3 --no-convergence --no-stability --quiet --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(testing_cli::readFile(out / "report.json"));
    const bool software = j.at("gl").get<std::string>().find("llvmpipe") != std::string::npos;
    const std::string want = timer == "gl" || !software ? "gl-timer-query" : "cpu-clock";
    EXPECT_EQ(j.at("verdict").at("timer"), want) << j.at("gl");
    const std::string sentence = j.at("verdict").at("sentences").at("timer");
    EXPECT_NE(sentence.find(want == "cpu-clock" ? "CPU clock" : "GL timer queries"),
              std::string::npos)
        << sentence;
    if (software) {
      EXPECT_NE(sentence.find("ratio to nmap"), std::string::npos) << sentence;
    }
    for (const auto& row : j.at("rows")) EXPECT_GT(row.at("frameMs").get<double>(), 0) << row;
  }
}

TEST(CliReport, BadInputIsExitTwo) {
  const auto dir = testing_cli::scratchDir("report-bad");
  // A plane whose tiling stretches the field (a sphere or torus is traced on its shape).
  const auto stretched = dir / "stretched.toml";
  std::ofstream(stretched) << "[geometry]\nshape = \"plane\"\n[normal_map]\ntiling = [2, 1]\n"
                              "[normal_map.pits]\ncount = 4\nradius = 0.1\n";
  const auto out = (dir / "out").string();
  const std::vector<std::string> cases = {" --size 2",
                                          " --lut-resolutions 3y4",
                                          " --techniques mdf,bogus",
                                          " --spp 0",
                                          " " + stretched.string(),
                                          " " + (dir / "missing.toml").string(),
                                          " --budgets 0,1",
                                          " --budgets 1,x",
                                          " --timer fast",
                                          ""};
  for (const std::string& args : cases) {
    const std::string cmd =
        args.empty() ? "report --size 16 --quiet" : "report -o " + out + args + " --quiet";
    const auto r = testing_cli::run(cmd);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
  }
  const auto r = testing_cli::run("report -o " + out + " " + stretched.string());
  EXPECT_NE(r.err.find("normal_map.tiling"), std::string::npos) << r.err;
}

}  // namespace

namespace {

// --filter both: the filtered forms' rows beside the unfiltered ones, named by the filter
// column; on a plane without a normal map the filtered form is the technique itself
// (MATH.md section 16), so each filtered row's error is its unfiltered row's.
TEST(CliReport, FilterBothAddsTheFilteredRowsWithTheirColumn) {
  const auto dir = testing_cli::scratchDir("report-filter");
  std::ofstream(dir / "scene.toml") << accuracyScene("");
  const auto r =
      testing_cli::run("report " + (dir / "scene.toml").string() + " -o " + (dir / "out").string() +
                       " --size 24 --spp 2 --techniques frame,mdf,lut-mdf "
                       "--lut-resolutions 4x16 --supersample 2 --frames 1 --filter both "
                       "--no-convergence --no-stability --quiet --json");
  ASSERT_EQ(r.status, 0) << r.err;
  std::map<std::string, std::map<std::string, std::string>> rows;
  for (const auto& row : readCsv(dir / "out" / "report.csv")) rows[row.at("id")] = row;
  for (const char* t : {"nmap", "frame", "mdf"})
    for (const char* n : {"_1spp", "_ss2"}) {
      const std::string plain = std::string(t) + n;
      const std::string filtered = std::string(t) + "_moments" + n;
      ASSERT_TRUE(rows.count(plain) && rows.count(filtered)) << filtered;
      EXPECT_EQ(rows[plain].at("filter"), "none");
      EXPECT_EQ(rows[filtered].at("filter"), "moments");
      EXPECT_EQ(rows[filtered].at("rel_rmse"), rows[plain].at("rel_rmse")) << filtered;
    }
  // gouraud and the LUTs have no filtered form.
  EXPECT_FALSE(rows.count("gouraud_moments_1spp"));
  EXPECT_FALSE(rows.count("lut-mdf_4x16_moments_1spp"));
  EXPECT_TRUE(rows.count("lut-mdf_4x16_1spp"));
  // report.html carries the filter as a column too.
  std::ifstream in(dir / "out" / "report.html");
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(html.find("<th>row</th><th>filter</th>"), std::string::npos);
  EXPECT_NE(html.find("<td>frame_moments_1spp</td><td>moments</td>"), std::string::npos);
  EXPECT_NE(html.find("<td>frame_1spp</td><td>none</td>"), std::string::npos);
}

}  // namespace
