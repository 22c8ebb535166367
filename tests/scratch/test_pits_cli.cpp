// mdfbake pits end to end: refusals (exit 2, a message, no file), formats and bit
// depths, metadata read back, byte-identical files for 1 and 2 threads, the seam of a
// written map tiled 2×2, conventions and presets.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cli_harness.h"
#include "oiio/image_io.h"

namespace {

namespace fs = std::filesystem;
using testing_cli::run;

const std::string kSmall = "pits --size 96 --count 60 --radius 0.01:0.05 --stretch 1:4 --quiet";

std::string formatOf(const fs::path& p) {
  auto in = OIIO::ImageInput::open(p.string());
  if (!in) return "unreadable";
  const std::string f = in->spec().format.c_str();
  in->close();
  return f;
}

TEST(PitsCli, InvalidInputsExit2WithAMessageAndNoFile) {
  const fs::path dir = testing_cli::scratchDir("pits-invalid");
  const std::string out = (dir / "n.png").string();
  struct Case {
    std::string args, says;
  };
  const Case cases[] = {
      {"--radius 0", "--radius 0"},
      {"--radius 0.01:0", "reversed"},
      {"--stretch 0.5", "--stretch 0.5"},
      {"--coverage 1.5", "--coverage 1.5: must be a number in [0, 1]"},
      {"--coverage 0", "--coverage 0"},
      {"--convention foo", "--convention"},
      {"--radius 0.3 --stretch 2", "half a tile (radius * stretch = 0.3 * 2 = 0.6; must be < 0.5)"},
      {"--depth 1.2", "--depth 1.2"},
      {"--depth 0", "--depth 0"},
      {"--samples 0", "--samples 0"},
      {"--samples 4x2", "--samples 4x2"},
      {"--size 0", "--size 0"},
      {"--radius abc", "not a finite number"},
      {"--radius nan", "not a finite number"},
      {"--orientation random --angle 30", "--orientation brushed"},
      {"--preset nope", "--preset"},
      {"--count 300 --ids " + (dir / "ids.png").string() + " --bits 8", "ids up to 255"},
      {"--moments " + (dir / "m.png").string(), ".exr"},
      {"--height " + (dir / "h.jpg").string(), ".png"},
      {"--height " + out, "same file"},
  };
  for (const Case& c : cases) {
    const std::string size = c.args.find("--size") == std::string::npos ? "--size 32 " : "";
    const auto r = run("pits " + size + c.args + " -o " + out);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
    EXPECT_TRUE(fs::is_empty(dir)) << c.args;
  }
  const auto none = run("pits --size 32");
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("nothing to write"), std::string::npos);
}

TEST(PitsCli, FormatsFollowTheExtensionAndBits) {
  const fs::path dir = testing_cli::scratchDir("pits-formats");
  ASSERT_EQ(run(kSmall + " -o " + (dir / "n8.png").string() + " --bits 8").status, 0);
  ASSERT_EQ(run(kSmall + " -o " + (dir / "n16.png").string()).status, 0);
  ASSERT_EQ(run(kSmall + " -o " + (dir / "n16.tif").string()).status, 0);
  ASSERT_EQ(run(kSmall + " -o " + (dir / "nh.exr").string()).status, 0);
  ASSERT_EQ(run(kSmall + " -o " + (dir / "nf.exr").string() + " --exr-type float --ids " +
                (dir / "ids.exr").string() + " --moments " + (dir / "mom.exr").string() +
                " --height " + (dir / "h.png").string() + " --mask " + (dir / "mask.tif").string())
                .status,
            0);
  EXPECT_EQ(formatOf(dir / "n8.png"), "uint8");
  EXPECT_EQ(formatOf(dir / "n16.png"), "uint16");
  EXPECT_EQ(formatOf(dir / "n16.tif"), "uint16");
  EXPECT_EQ(formatOf(dir / "nh.exr"), "half");
  EXPECT_EQ(formatOf(dir / "nf.exr"), "float");
  EXPECT_EQ(formatOf(dir / "ids.exr"), "float");
  EXPECT_EQ(formatOf(dir / "h.png"), "uint16");
  const render::FloatImage mom = render::readImage(dir / "mom.exr");
  EXPECT_EQ(mom.channels, 5);
  // Read by name (OpenEXR sorts the channels): E[sx^2] >= E[sx]^2 wherever they are.
  const auto channel = [&](const std::string& name) {
    const auto it = std::find(mom.channelNames.begin(), mom.channelNames.end(), name);
    EXPECT_NE(it, mom.channelNames.end()) << name;
    return size_t(it - mom.channelNames.begin());
  };
  const size_t sx = channel("slope.x"), sxx = channel("slope.xx");
  for (size_t t = 0; t < size_t(96 * 96); ++t)
    ASSERT_GE(mom.pixels[5 * t + sxx] * 1.002f + 1e-3f,
              mom.pixels[5 * t + sx] * mom.pixels[5 * t + sx])
        << t;  // half
  // Half, float and 16-bit files hold the same map within their precision.
  const auto f = render::readImage(dir / "nf.exr"), h = render::readImage(dir / "nh.exr"),
             p = render::readImage(dir / "n16.png"), t = render::readImage(dir / "n16.tif");
  ASSERT_EQ(f.pixels.size(), size_t(96 * 96 * 3));
  for (size_t k = 0; k < f.pixels.size(); ++k) {
    ASSERT_NEAR(h.pixels[k], f.pixels[k], 5e-4);
    ASSERT_NEAR(p.pixels[k], f.pixels[k], 1.0 / 65535);
    ASSERT_EQ(t.pixels[k], p.pixels[k]);
  }
  // The ids are exact integers; 0 exactly where the mask is 0.
  const auto ids = render::readImage(dir / "ids.exr"), mask = render::readImage(dir / "mask.tif");
  int carved = 0;
  for (size_t k = 0; k < ids.pixels.size(); ++k) {
    ASSERT_EQ(ids.pixels[k], std::round(ids.pixels[k]));
    ASSERT_EQ(ids.pixels[k] == 0, mask.pixels[k] == 0) << k;
    carved += ids.pixels[k] != 0;
  }
  EXPECT_GT(carved, 500);
}

TEST(PitsCli, MetadataReadsBack) {
  const fs::path dir = testing_cli::scratchDir("pits-metadata");
  const std::string args =
      "pits --size 64 --count 25 --radius 0.02:0.04 --radius-dist log-uniform --stretch 2 "
      "--angle 30 --jitter 5 --seed 77 --convention directx --quiet";
  for (const std::string name : {"n.png", "n.exr", "n.tif"}) {
    ASSERT_EQ(run(args + " -o " + (dir / name).string()).status, 0) << name;
    const render::FloatImage image = render::readImage(dir / name);
    const auto& a = image.attributes;
    // TIFF keeps ImageDescription only: the recipe that rebuilds the file.
    ASSERT_TRUE(a.count("ImageDescription")) << name;
    const std::string recipe = a.at("ImageDescription");
    for (const char* part :
         {"--seed 77", "--convention directx", "--radius 0.02:0.04", "--radius-dist log-uniform",
          "--stretch 2", "--orientation brushed", "--angle=30", "--jitter=-5:5", "--count 25"})
      EXPECT_NE(recipe.find(part), std::string::npos) << name << ": " << recipe;
    if (name == "n.tif") continue;
    EXPECT_EQ(a.at("mdfbake:seed"), "77") << name;
    EXPECT_EQ(a.at("mdfbake:convention"), "directx") << name;
    EXPECT_EQ(a.at("mdfbake:radius"), "0.02:0.04") << name;
    EXPECT_EQ(a.at("mdfbake:count"), "25") << name;
    EXPECT_EQ(a.at("mdfbake:orientation"), "brushed") << name;
    EXPECT_EQ(a.at("mdfbake:samples"), "4x4") << name;
    EXPECT_EQ(a.at("mdfbake:map"), "normal") << name;
    EXPECT_NE(a.at("mdfbake:encoding").find("DirectX"), std::string::npos) << name;
  }
  // The recipe rebuilds the file byte for byte.
  const render::FloatImage first = render::readImage(dir / "n.png");
  const std::string recipe = first.attributes.at("ImageDescription");
  ASSERT_EQ(recipe.rfind("mdfbake pits ", 0), 0u);
  ASSERT_EQ(run(recipe.substr(8) + " --quiet -o " + (dir / "again.png").string()).status, 0);
  EXPECT_EQ(testing_cli::readFile(dir / "again.png"), testing_cli::readFile(dir / "n.png"));
}

TEST(PitsCli, ByteIdenticalWithOneAndTwoThreads) {
  const fs::path dir = testing_cli::scratchDir("pits-threads");
  const std::string args =
      "pits --size 200x150 --count 800 --radius 0.002:0.03 --stretch 1:8 --samples 3 --seed 5 "
      "--quiet";
  for (const char* threads : {"1", "2"}) {
    const fs::path d = dir / threads;
    const auto r =
        run(args + " --threads " + threads + " -o " + (d / "n.png").string() + " --height " +
            (d / "h.exr").string() + " --ids " + (d / "i.exr").string() + " --moments " +
            (d / "m.exr").string() + " --mask " + (d / "k.tif").string());
    ASSERT_EQ(r.status, 0) << r.err;
  }
  for (const char* f : {"n.png", "h.exr", "i.exr", "m.exr", "k.tif"}) {
    const std::string a = testing_cli::readFile(dir / "1" / f),
                      b = testing_cli::readFile(dir / "2" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_TRUE(a == b) << f << " differs between 1 and 2 threads";
  }
  // Blue noise (CGAL) as well.
  for (const char* threads : {"1", "2"})
    ASSERT_EQ(run(args + " --placement blue-noise --threads " + threads + " -o " +
                  (dir / threads / "b.png").string())
                  .status,
              0);
  EXPECT_EQ(testing_cli::readFile(dir / "1" / "b.png"), testing_cli::readFile(dir / "2" / "b.png"));
}

// A written map tiled 2×2: the normal step across the seams is no larger, statistically,
// than between neighbouring interior columns (rows).
TEST(PitsCli, WrittenMapTiledTwoByTwoHasNoSeam) {
  const fs::path dir = testing_cli::scratchDir("pits-seam");
  ASSERT_EQ(
      run("pits --preset fig4-scratches --size 256 --quiet -o " + (dir / "n.png").string()).status,
      0);
  const render::FloatImage m = render::readImage(dir / "n.png");
  const int w = m.width, h = m.height, W = 2 * w, H = 2 * h;
  std::vector<float> tiled(size_t(W) * H * 3);
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i)
      for (int k = 0; k < 3; ++k)
        tiled[3 * size_t(j * W + i) + size_t(k)] =
            m.pixels[3 * size_t((j % h) * w + i % w) + size_t(k)];
  auto stepAcrossColumns = [&](int c) {  // mean |Δn| between columns c and c + 1
    double s = 0;
    for (int j = 0; j < H; ++j)
      for (int k = 0; k < 3; ++k)
        s += std::abs(tiled[3 * size_t(j * W + c + 1) + size_t(k)] -
                      tiled[3 * size_t(j * W + c) + size_t(k)]);
    return s / H;
  };
  auto stepAcrossRows = [&](int r) {
    double s = 0;
    for (int i = 0; i < W; ++i)
      for (int k = 0; k < 3; ++k)
        s += std::abs(tiled[3 * size_t((r + 1) * W + i) + size_t(k)] -
                      tiled[3 * size_t(r * W + i) + size_t(k)]);
    return s / W;
  };
  auto score = [&](auto&& step, int n, int seam) {
    double sum = 0, sum2 = 0;
    int count = 0;
    for (int c = 0; c + 1 < n; ++c) {
      if (c == seam) continue;
      const double s = step(c);
      sum += s;
      sum2 += s * s;
      ++count;
    }
    const double mean = sum / count, sd = std::sqrt(sum2 / count - mean * mean);
    return (step(seam) - mean) / sd;
  };
  const double zu = score(stepAcrossColumns, W, w - 1), zv = score(stepAcrossRows, H, h - 1);
  RecordProperty("seam_z_u", std::to_string(zu));
  RecordProperty("seam_z_v", std::to_string(zv));
  EXPECT_LT(zu, 3) << "u seam z-score";
  EXPECT_LT(zv, 3) << "v seam z-score";
}

TEST(PitsCli, DirectXFlipsGreenOnly) {
  const fs::path dir = testing_cli::scratchDir("pits-convention");
  ASSERT_EQ(run(kSmall + " -o " + (dir / "gl.png").string()).status, 0);
  ASSERT_EQ(run(kSmall + " --convention directx -o " + (dir / "dx.png").string()).status, 0);
  const auto gl = render::readImage(dir / "gl.png"), dx = render::readImage(dir / "dx.png");
  for (size_t t = 0; t < gl.pixels.size() / 3; ++t) {
    EXPECT_EQ(gl.pixels[3 * t], dx.pixels[3 * t]);
    EXPECT_NEAR(gl.pixels[3 * t + 1], 1 - dx.pixels[3 * t + 1], 1.5 / 65535);
    EXPECT_EQ(gl.pixels[3 * t + 2], dx.pixels[3 * t + 2]);
  }
}

TEST(PitsCli, PresetsRunAndBrushedScratchesRunAlongU) {
  const fs::path dir = testing_cli::scratchDir("pits-presets");
  for (const char* p : {"fig4-pits", "fig4-scratches", "fig4-brushed", "fig9c", "fig9d"}) {
    const auto r = run(std::string("pits --size 128 --json --preset ") + p + " -o " +
                       (dir / p).string() + ".exr");
    ASSERT_EQ(r.status, 0) << p << ": " << r.err;
    EXPECT_NE(r.out.find("\"command\":\"pits\""), std::string::npos) << r.out;
    EXPECT_NE(r.out.find((dir / p).string() + ".exr"), std::string::npos) << r.out;
  }
  // Scratches along u (the tangent) tilt the normal across them, towards ±v.
  auto tilt = [&](const char* p) {
    const auto m = render::readImage(dir / (std::string(p) + ".exr"));
    double ax = 0, ay = 0;
    for (size_t t = 0; t < m.pixels.size() / 3; ++t) {
      ax += std::abs(2 * m.pixels[3 * t] - 1);
      ay += std::abs(2 * m.pixels[3 * t + 1] - 1);
    }
    return ay / ax;
  };
  EXPECT_GT(tilt("fig4-brushed"), 5);
  EXPECT_GT(tilt("fig9d"), 3);
  EXPECT_NEAR(tilt("fig4-scratches"), 1, 0.3);
}

TEST(PitsCli, CoverageAndAMillionPits) {
  const fs::path dir = testing_cli::scratchDir("pits-coverage");
  const auto r = run("pits --size 128 --coverage 0.4 --radius 0.01:0.03 --json -o " +
                     (dir / "c.png").string());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto at = r.out.find("\"coverage\":");
  ASSERT_NE(at, std::string::npos);
  EXPECT_GE(std::stod(r.out.substr(at + 11)), 0.4);
  const auto big =
      run("pits --size 256 --samples 2 --count 1000000 --radius 1e-5:3e-4 --quiet -o " +
          (dir / "m.exr").string() + " --ids " + (dir / "i.exr").string());
  ASSERT_EQ(big.status, 0) << big.err;
  const auto m = render::readImage(dir / "m.exr");
  for (float v : m.pixels) ASSERT_TRUE(std::isfinite(v) && v >= 0 && v <= 1);
}

}  // namespace
