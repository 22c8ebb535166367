// cli/eval_input.h: the streaming CSV reader gives the same points however the bytes are
// split, and keeps its errors bounded.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "eval_input.h"

namespace {

struct Read {
  std::vector<cli::EvalPoint> points;
  std::string report;
};

Read readInChunks(const std::string& text, size_t chunk, bool brdf = false) {
  Read r;
  cli::EvalReader reader("in", brdf, [&](const cli::EvalPoint& p) { r.points.push_back(p); });
  for (size_t at = 0; at < text.size(); at += chunk)
    reader.feed(text.data() + at, std::min(chunk, text.size() - at));
  reader.finish();
  r.report = reader.errorReport();
  return r;
}

TEST(EvalReader, ChunkBoundariesDoNotChangeWhatIsRead) {
  const std::string text =
      "# comment, with 1,2\n  \n 0.1 , 0.05,0.2 ,0.1\r\n\t-0.5,0.25,0,0\n"
      "0.3,0.1,1,-0.4,0.2,1,0.2,0.1,1\n0.1 2,0,0,0\n1,1,0,0\n0,0,0,0,\n0,0,0,0";
  const Read whole = readInChunks(text, text.size());
  ASSERT_EQ(whole.points.size(), 4u);
  EXPECT_EQ(whole.points[0].v[1], 0.05);
  EXPECT_EQ(whole.points[0].line, 3);
  EXPECT_EQ(whole.points[2].count, 9);
  EXPECT_EQ(whole.points[3].line, 9);  // the last line, without its newline
  EXPECT_NE(whole.report.find("3 bad input lines"), std::string::npos) << whole.report;
  EXPECT_NE(whole.report.find("in:6: field 1 '0.1 2' is not a number"), std::string::npos)
      << whole.report;
  EXPECT_NE(whole.report.find("in:7: q is outside the unit disk"), std::string::npos)
      << whole.report;
  EXPECT_NE(whole.report.find("in:8: field 5 '' is not a number"), std::string::npos)
      << whole.report;
  for (size_t chunk : {1, 2, 3, 7}) {
    const Read r = readInChunks(text, chunk);
    ASSERT_EQ(r.points.size(), whole.points.size()) << chunk;
    for (size_t k = 0; k < r.points.size(); ++k)
      for (int i = 0; i < 9; ++i) EXPECT_EQ(r.points[k].v[i], whole.points[k].v[i]) << chunk;
    EXPECT_EQ(r.report, whole.report) << chunk;
  }
}

TEST(EvalReader, ErrorsAreBoundedAndALineWithoutEndStopsTheReading) {
  std::string text;
  for (int k = 0; k < 1000; ++k) text += "x\n";
  const Read r = readInChunks(text, 4096);
  EXPECT_NE(r.report.find("1000 bad input lines"), std::string::npos);
  EXPECT_NE(r.report.find("... and 980 more"), std::string::npos);
  EXPECT_LT(r.report.size(), 2000u);

  cli::EvalReader reader("zero", false, [](const cli::EvalPoint&) {});
  const std::string zeros(1 << 16, '\0');
  size_t fed = 0;
  while (reader.feed(zeros.data(), zeros.size()) && fed < (64u << 20)) fed += zeros.size();
  EXPECT_LE(fed, cli::EvalReader::kMaxLineBytes);
  EXPECT_NE(reader.errorReport().find("reading stopped"), std::string::npos);
}

}  // namespace
