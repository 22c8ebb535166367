// mdfbake eval end to end: values, precision, input errors.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <vector>

#include "cli_harness.h"
#include "mdf/brdf.h"

using testing_cli::run;

namespace {

std::vector<double> numbersOf(const std::string& text) {
  std::vector<double> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(std::stod(l));
  return v;
}

TEST(Eval, DiskPointsMatchLibmdfInDouble) {
  const std::string input = "0,0,0,0\n0.1,0.05,0.2,0.1\n-0.7,0.3,0.5,-0.4\n0.999,0,0.9,0\n";
  for (mdf::Variant v : mdf::kAllVariants) {
    const auto r = run(
        std::string("eval --ex 200 --ey 10 --variant ") + std::string(mdf::variantName(v)), input);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto got = numbersOf(r.out);
    ASSERT_EQ(got.size(), 4u);
    const double pts[4][4] = {
        {0, 0, 0, 0}, {0.1, 0.05, 0.2, 0.1}, {-0.7, 0.3, 0.5, -0.4}, {0.999, 0, 0.9, 0}};
    for (int k = 0; k < 4; ++k) {
      const auto tilt = mdf::Tilt<double>::fromDelta({pts[k][2], pts[k][3]});
      const double want = mdf::deformedMdf(v, mdf::Lobe<double>{200, 10}, tilt,
                                           mdf::Vec2<double>(pts[k][0], pts[k][1]));
      EXPECT_EQ(got[k], want) << mdf::variantName(v) << " line " << k + 1;  // full precision
    }
  }
}

TEST(Eval, PeakOfTheBaseMdfIsItsNormalisation) {
  const auto r = run("eval --variant aniso --ex 200 --ey 10", "0,0,0,0\n");
  ASSERT_EQ(r.status, 0);
  EXPECT_DOUBLE_EQ(std::stod(r.out), std::sqrt(201.0 * 11.0) / (2 * std::numbers::pi));
}

TEST(Eval, FloatPathDiffersFromDoubleOnlyByRounding) {
  const std::string input = "0.1,0.05,0.2,0.1\n0.3,-0.2,0.25,-0.1\n";
  const auto d = run("eval --variant mdf-jacobian --precision double", input);
  const auto f = run("eval --variant mdf-jacobian --precision float", input);
  ASSERT_EQ(d.status, 0);
  ASSERT_EQ(f.status, 0);
  const auto vd = numbersOf(d.out), vf = numbersOf(f.out);
  ASSERT_EQ(vd.size(), vf.size());
  for (size_t k = 0; k < vd.size(); ++k) {
    EXPECT_NEAR(vf[k], vd[k], 1e-4 * vd[k]);
    EXPECT_NE(vf[k], vd[k]);  // the float path really is float
  }
}

TEST(Eval, BrdfOfDirections) {
  const auto r = run("eval --brdf --metal gold --variant frame",
                     "0.3,0.1,1,-0.4,0.2,1,0.2,0.1,1\n0,0,-1,0,0,1,0,0,1\n");
  ASSERT_EQ(r.status, 0) << r.err;
  std::istringstream in(r.out);
  std::string first, second;
  std::getline(in, first);
  std::getline(in, second);
  double rr, g, b;
  char c1, c2;
  std::istringstream(first) >> rr >> c1 >> g >> c2 >> b;
  const auto l = glm::normalize(mdf::Vec3<double>(0.3, 0.1, 1)),
             v = glm::normalize(mdf::Vec3<double>(-0.4, 0.2, 1));
  const auto tilt = mdf::Tilt<double>::fromNormal(glm::normalize(mdf::Vec3<double>(0.2, 0.1, 1)));
  const mdf::Material<double> m{mdf::Variant::Frame, {200, 10}, {1.0, 0.766, 0.336}};
  const auto want = mdf::specularBrdf(m, tilt, l, v);
  EXPECT_DOUBLE_EQ(rr, want.x);
  EXPECT_DOUBLE_EQ(g, want.y);
  EXPECT_DOUBLE_EQ(b, want.z);
  EXPECT_GT(rr, g);            // gold is red-yellow
  EXPECT_EQ(second, "0,0,0");  // light below the horizon: 0, not NaN
}

TEST(Eval, BadLinesAreReportedWithTheirNumbersAndNothingIsWritten) {
  const auto dir = testing_cli::scratchDir("eval-bad");
  const auto out = dir / "values.txt";
  const auto r =
      run("eval -o " + out.string(),
          "0,0,0,0\n\n# comment\n1.2,0,0,0\n0,0,nan,0\nfoo,1,2,3\n0.1,0.1,0.999999,0.1\n1,2,3\n");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("<stdin>:4: q is outside the unit disk"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("<stdin>:5: field 3 'nan' is not finite"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("<stdin>:6: field 1 'foo' is not a number"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("<stdin>:7: the tilt is outside"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("<stdin>:8: 3 fields"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Eval, BadOptionsExitTwo) {
  for (const char* args : {"eval --ex -1", "eval --ey nan", "eval --ex inf", "eval --variant blinn",
                           "eval --metal unobtainium", "eval --f0 1.5", "eval --precision half",
                           "eval /nonexistent/points.csv", "eval -o /etc/passwd/x.txt"}) {
    const auto r = run(args, "0,0,0,0\n");
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
  }
}

TEST(Eval, OutputFileIsWrittenAndJsonSummarises) {
  const auto dir = testing_cli::scratchDir("eval-json");
  const auto out = dir / "values.txt";
  const auto r = run("eval --json -o " + out.string(), "0,0,0,0\n0.1,0,0,0\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(numbersOf(testing_cli::readFile(out)).size(), 2u);
  EXPECT_NE(r.out.find("\"count\":2"), std::string::npos) << r.out;
}

}  // namespace
