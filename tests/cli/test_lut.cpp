// mdfbake lut end to end: the file equals the table in memory, the header, --report.
#include <gtest/gtest.h>

#include <sstream>
#include <vector>

#include "cli_harness.h"
#include "mdf/lut.h"
#include "oiio/image_io.h"

using testing_cli::readFile;
using testing_cli::run;

namespace {

TEST(Lut, FileEqualsTheTableInMemoryAndCarriesTheLayout) {
  const auto dir = testing_cli::scratchDir("lut-roundtrip");
  const auto path = dir / "t.exr";
  const auto r =
      run("lut --quiet --variant mdf-jacobian --ex 150 --ey 12 --delta-res 6 --h-res 10 -o " +
          path.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const render::FloatImage img = render::readImage(path);
  const mdf::LutImage mem =
      mdf::tabulate(mdf::LutContent::Mdf, mdf::Variant::MdfJacobian, {150, 12}, {6, 10});
  ASSERT_EQ(img.width, 60);
  ASSERT_EQ(img.height, 60);
  ASSERT_EQ(img.channels, 1);
  ASSERT_EQ(img.pixels.size(), mem.pixels.size());
  for (size_t k = 0; k < mem.pixels.size(); ++k)
    ASSERT_EQ(img.pixels[k], mem.pixels[k]) << "texel " << k;
  EXPECT_EQ(img.attributes.at("mdfbake:layout"), "v1");
  EXPECT_EQ(img.attributes.at("mdfbake:variant"), "mdf-jacobian");
  EXPECT_EQ(img.attributes.at("mdfbake:content"), "mdf");
  EXPECT_EQ(img.attributes.at("mdfbake:ex"), "150");
  EXPECT_EQ(img.attributes.at("mdfbake:ey"), "12");
  EXPECT_EQ(img.attributes.at("mdfbake:deltaRes"), "6");
  EXPECT_EQ(img.attributes.at("mdfbake:hRes"), "10");
  EXPECT_FALSE(img.attributes.at("mdfbake:version").empty());
}

TEST(Lut, LayoutV1PlacesTileAndTexelAsDocumented) {
  // Column X = i·N + a, row Y = j·N + b; row 0 at the top holds Δ.y > 0.
  const auto dir = testing_cli::scratchDir("lut-layout");
  const auto path = dir / "t.exr";
  ASSERT_EQ(run("lut --quiet --variant mdf --delta-res 4 --h-res 8 -o " + path.string()).status, 0);
  const auto img = render::readImage(path);
  const int N = 8;
  for (int i : {0, 3})
    for (int j : {0, 2})
      for (int a : {0, 5})
        for (int b : {1, 7}) {
          const mdf::LutLayout layout{4, N};
          const auto delta = mdf::lutDelta(layout, i, j);
          const auto q = mdf::lutPoint(layout, a, b);
          const float want = float(mdf::deformedMdf(mdf::Variant::Mdf, mdf::Lobe<double>{200, 10},
                                                    mdf::Tilt<double>::fromDelta(delta), q));
          EXPECT_EQ(img.pixels[size_t((j * N + b) * 32 + i * N + a)], want);
        }
  EXPECT_GT(mdf::lutDelta({4, N}, 0, 0).y, 0);  // top row: +v
  EXPECT_LT(mdf::lutDelta({4, N}, 0, 0).x, 0);  // left column: -u
}

TEST(Lut, WarpContentHalfAndBaseTable) {
  const auto dir = testing_cli::scratchDir("lut-contents");
  ASSERT_EQ(run("lut --quiet --content warp --delta-res 4 --h-res 8 --half --compression piz -o " +
                (dir / "w.exr").string())
                .status,
            0);
  const auto w = render::readImage(dir / "w.exr");
  EXPECT_EQ(w.channels, 3);
  EXPECT_EQ(w.attributes.at("mdfbake:content"), "warp");
  const auto mem = mdf::tabulate(mdf::LutContent::Warp, mdf::Variant::Mdf, {0, 0}, {4, 8});
  for (size_t k = 0; k < mem.pixels.size(); ++k)
    ASSERT_NEAR(w.pixels[k], mem.pixels[k],
                1e-3 * std::max(1.0f, std::abs(mem.pixels[k])));  // half
  ASSERT_EQ(run("lut --quiet --variant aniso --h-res 16 -o " + (dir / "a.exr").string()).status, 0);
  const auto a = render::readImage(dir / "a.exr");
  EXPECT_EQ(a.width, 16);  // the base table: N×N whatever --delta-res says
  EXPECT_EQ(a.attributes.at("mdfbake:deltaRes"), "1");
}

TEST(Lut, ByteIdenticalWhateverTheThreadCount) {
  const auto dir = testing_cli::scratchDir("lut-threads");
  ASSERT_EQ(
      run("lut --quiet --threads 1 --delta-res 8 --h-res 16 -o " + (dir / "1.exr").string()).status,
      0);
  ASSERT_EQ(
      run("lut --quiet --threads 2 --delta-res 8 --h-res 16 -o " + (dir / "2.exr").string()).status,
      0);
  EXPECT_EQ(readFile(dir / "1.exr"), readFile(dir / "2.exr"));
}

TEST(Lut, BadInputExitsTwoAndLeavesTheOldFile) {
  const auto dir = testing_cli::scratchDir("lut-bad");
  const auto path = dir / "keep.exr";
  ASSERT_EQ(run("lut --quiet --delta-res 2 --h-res 4 -o " + path.string()).status, 0);
  const std::string before = readFile(path);
  for (const std::string args :
       {"--ex -3", "--ey nan", "--delta-res 0", "--h-res 1", "--variant phong", "--content both",
        "--compression dwaa", "--delta-res 4096 --h-res 16",
        "--content warp --delta-res 1024 --h-res 32"}) {
    const auto r = run("lut --quiet " + args + " -o " + path.string());
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
    EXPECT_EQ(readFile(path), before) << args;
  }
  const auto big =
      run("lut --quiet --content warp --delta-res 1024 --h-res 32 -o " + path.string());
  EXPECT_NE(big.err.find("GiB"), std::string::npos) << big.err;  // refused with the figure
  for (const std::string& out : std::vector<std::string>{
           "", "-o " + (dir / "t.png").string(), "-o /etc/passwd/t.exr", "-o " + dir.string()}) {
    const auto r = run("lut --quiet " + out);
    EXPECT_EQ(r.status, 2) << out << ": " << r.err;
  }
  // No temporary left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

struct Row {
  int m, n;
  double rms, maxRel;
};

std::vector<Row> readReport(const std::string& csv) {
  std::vector<Row> rows;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    Row r{};
    double bake, ns, share;
    long points;
    char c;
    std::istringstream f(line);
    f >> r.m >> c >> r.n >> c >> bake >> c >> ns >> c >> r.rms >> c >> r.maxRel >> c >> share >>
        c >> points;
    rows.push_back(r);
  }
  return rows;
}

TEST(Lut, ReportErrorFallsAsResolutionRises) {
  const auto dir = testing_cli::scratchDir("lut-report");
  for (const char* content : {"mdf", "warp"}) {
    const auto csv = dir / (std::string(content) + ".csv");
    const auto r = run(std::string("lut --report --quiet --content ") + content +
                       " --variant mdf --ex 20 --ey 20 --lut-resolutions 4x8,8x16,16x32,32x64 "
                       "--report-points 20000 -o " +
                       csv.string());
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("RMS rel"), std::string::npos);
    const auto rows = readReport(readFile(csv));
    ASSERT_EQ(rows.size(), 4u);
    for (size_t k = 1; k < rows.size(); ++k)
      EXPECT_LT(rows[k].rms, rows[k - 1].rms) << content << " row " << k;
    EXPECT_LT(rows.back().rms, 0.25 * rows.front().rms) << content;
  }
  const auto j = run("lut --report --json --lut-resolutions 4x8 --report-points 1000");
  ASSERT_EQ(j.status, 0) << j.err;
  EXPECT_EQ(j.out.rfind("{\"command\":\"lut --report\"", 0), 0u) << j.out;
  EXPECT_EQ(run("lut --report --lut-resolutions 4x").status, 2);
}

}  // namespace
