// mdfbake reference end to end: what it writes, determinism across --threads, and bad
// input refused with exit status 2 and nothing written.
#include <gtest/gtest.h>

#include <filesystem>

#include "../cli/cli_harness.h"
#include "oiio/image_io.h"

namespace {

TEST(CliReference, WritesRadianceAndVarianceDeterministically) {
  const auto dir = testing_cli::scratchDir("reference");
  const auto one = dir / "one.exr", two = dir / "two.exr";
  const std::string common = " --size 24 --spp 4 --count 20 --radius 0.08 --quiet --seed 3";
  const auto r1 = testing_cli::run("reference -o " + one.string() + common + " --threads 1 --json");
  ASSERT_EQ(r1.status, 0) << r1.err;
  EXPECT_NE(r1.out.find("\"command\":\"reference\""), std::string::npos) << r1.out;
  EXPECT_NE(r1.out.find("\"raysPerSecond\":"), std::string::npos) << r1.out;
  const auto r2 = testing_cli::run("reference -o " + two.string() + common + " --threads 2");
  ASSERT_EQ(r2.status, 0) << r2.err;
  EXPECT_TRUE(r2.out.empty());

  const render::FloatImage a = render::readImage(one), b = render::readImage(two);
  const render::FloatImage va = render::readImage(dir / "one.variance.exr");
  EXPECT_EQ(a.width, 24);
  EXPECT_EQ(a.height, 24);
  EXPECT_EQ(a.channels, 3);
  EXPECT_EQ(va.channels, 3);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_EQ(a.attributes.at("mdfbake:spp"), "4");
  EXPECT_EQ(a.attributes.at("mdfbake:seed"), "3");
  EXPECT_EQ(a.attributes.at("mdfbake:cells"), "100");  // ceil(8 / 0.08)
  double sum = 0, var = 0;
  for (float p : a.pixels) sum += p;
  for (float p : va.pixels) var += p;
  EXPECT_GT(sum, 0);
  EXPECT_GT(var, 0);
}

TEST(CliReference, BadInputIsExitTwoAndWritesNothing) {
  const auto dir = testing_cli::scratchDir("reference-bad");
  const auto out = dir / "x.exr";
  for (const std::string args : {" --spp 0", " --radius 0.7", " --ex nan"}) {
    const auto r = testing_cli::run("reference -o " + out.string() + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << args;
  }
  const auto png =
      testing_cli::run("reference -o " + (dir / "x.png").string() + " --size 4 --spp 1");
  EXPECT_EQ(png.status, 2);
  EXPECT_NE(png.err.find(".exr"), std::string::npos) << png.err;
  const auto env = testing_cli::run("reference -o " + out.string() + " --environment " +
                                    (dir / "none.exr").string());
  EXPECT_EQ(env.status, 2);
  EXPECT_NE(env.err.find("--environment"), std::string::npos) << env.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace
