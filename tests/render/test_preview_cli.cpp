// mdfbake preview end to end: golden images with tolerances (the default scene and
// Kang 2010's figure 10), strict scene files, usage errors and --json.
//
// Goldens: tests/render/golden/<scene>_<technique>.png, tone-mapped sRGB at 128². A
// render passes when at most kFailShare of its pixels differ from the golden by more
// than kFailThreshold (any channel, in [0, 1]) and none by more than kHardFail (the
// OpenImageIO test-suite rule: failpercent, failthresh, hardfail). Goldens are never
// compared bitwise: llvmpipe versions and CPUs round differently.
// MDF_UPDATE_GOLDEN=1 rewrites them from the current build (then review and commit).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "render/image_io.h"

namespace fs = std::filesystem;

namespace {

constexpr double kFailThreshold = 0.04;
constexpr double kFailShare = 0.01;
constexpr double kHardFail = 0.5;

struct CliRun {
  int status;
  std::string output;  // stdout and stderr together
};

// `env`: extra VAR=value assignments for the program's environment.
CliRun run(const std::string& args, const std::string& env = "") {
  // The leak checker of an ASan build of mdfbake gets Mesa's suppressions (tests/lsan.supp).
  const std::string cmd = fmt::format("LSAN_OPTIONS=suppressions={} {} \"{}\" {} 2>&1",
                                      MDF_LSAN_SUPPRESSIONS, env, MDFBAKE_EXE, args);
  CliRun r{0, ""};
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path tempDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / fmt::format("mdfbake_preview_test_{}_{}", name, ::getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void compareWithGolden(const fs::path& image, const std::string& goldenName) {
  const fs::path golden = fs::path(MDF_SOURCE_DIR) / "tests/render/golden" / goldenName;
  if (std::getenv("MDF_UPDATE_GOLDEN")) {
    fs::create_directories(golden.parent_path());
    fs::copy_file(image, golden, fs::copy_options::overwrite_existing);
    std::printf("[golden] updated %s\n", golden.c_str());
    return;
  }
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing (MDF_UPDATE_GOLDEN=1 makes it)";
  const render::FloatImage a = render::readImage(image), b = render::readImage(golden);
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.channels, b.channels);
  long failing = 0;
  double worst = 0;
  const size_t pixels = size_t(a.width) * a.height;
  for (size_t p = 0; p < pixels; ++p) {
    double d = 0;
    for (int c = 0; c < a.channels; ++c)
      d = std::max(d,
                   double(std::abs(a.pixels[p * a.channels + c] - b.pixels[p * b.channels + c])));
    worst = std::max(worst, d);
    failing += d > kFailThreshold;
  }
  const double share = double(failing) / double(pixels);
  std::printf("[golden] %s: %.3f%% of pixels differ by more than %.2f, worst %.3f\n",
              goldenName.c_str(), 100 * share, kFailThreshold, worst);
  EXPECT_LE(share, kFailShare) << goldenName;
  EXPECT_LE(worst, kHardFail) << goldenName;
}

TEST(PreviewGolden, DefaultScene) {
  const fs::path dir = tempDir("golden_default");
  const CliRun r =
      run(fmt::format("preview --scene default --size 128 --frames 0 --quiet "
                      "--techniques aniso,nmap,mdf,mdf-jacobian,mobius -o {}",
                      (dir / "sheet.png").string()));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* t : {"aniso", "nmap", "mdf", "mdf-jacobian", "mobius"})
    compareWithGolden(dir / fmt::format("sheet_{}.png", t), fmt::format("default_{}.png", t));
  EXPECT_TRUE(fs::exists(dir / "sheet.png"));
  EXPECT_TRUE(fs::exists(dir / "sheet_mdf.exr"));
  fs::remove_all(dir);
}

TEST(PreviewGolden, Figure10) {
  const fs::path dir = tempDir("golden_fig10");
  const CliRun r = run(fmt::format("preview --scene fig10 --size 128 --frames 0 --quiet -o {}",
                                   (dir / "sheet.png").string()));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* t : {"nmap", "mdf"})
    compareWithGolden(dir / fmt::format("sheet_{}.png", t), fmt::format("fig10_{}.png", t));
  fs::remove_all(dir);
}

TEST(PreviewCli, UnknownSceneKeyIsAnErrorWithItsLine) {
  const fs::path dir = tempDir("badkey");
  {
    std::ofstream f(dir / "bad.toml");
    f << "[material]\nex = 100\ncolour = \"red\"\n";
  }
  const CliRun r = run(fmt::format("preview {} --frames 0 -o {}", (dir / "bad.toml").string(),
                                   (dir / "s.png").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("bad.toml:3: unknown key 'material.colour'"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "s.png"));
  fs::remove_all(dir);
}

TEST(PreviewCli, OutOfRangeAndUnknownTechniqueAreUsageErrors) {
  const fs::path dir = tempDir("usage");
  {
    std::ofstream f(dir / "range.toml");
    f << "[geometry]\nshape = \"cube\"\n";
  }
  CliRun r = run(fmt::format("preview {} --frames 0 -o {}", (dir / "range.toml").string(),
                             (dir / "s.png").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("range.toml:2: geometry.shape = \"cube\""), std::string::npos)
      << r.output;
  r = run(fmt::format("preview --techniques mdf,phong --frames 0 -o {}", (dir / "s.png").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("unknown technique 'phong'"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(PreviewCli, JsonHasTheCostTableWithGouraudAsOne) {
  const fs::path dir = tempDir("json");
  const CliRun r = run(fmt::format(
      "preview --scene fig3 --size 32 --frames 4 --warmup 1 --json --techniques aniso -o {}",
      (dir / "s.png").string()));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("\"command\":\"preview\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("{\"technique\":\"gouraud\""), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"cost\":1.0000"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "s_aniso_c.png"));  // three variations of figure 3
  // --frames 4: two rounds of two frames. Each row carries its rounds; ms per frame is
  // their median and the cost the median of the per-round ratios to Gouraud (for two
  // rounds, the means), not the ratio of the medians.
  auto rowOf = [&](const std::string& technique) {
    const std::regex re("\\{\"technique\":\"" + technique +
                        "\",\"msPerFrame\":([0-9.]+),\"fps\":[0-9.]+,\"cost\":([0-9.]+),"
                        "\"roundsMs\":\\[([0-9.]+),([0-9.]+)\\]\\}");
    std::smatch m;
    EXPECT_TRUE(std::regex_search(r.output, m, re)) << technique << ": " << r.output;
    std::array<double, 4> v{};
    for (size_t k = 0; k < 4 && m.size() == 5; ++k) v[k] = std::stod(m[k + 1].str());
    return v;  // msPerFrame, cost, round 1, round 2
  };
  const auto g = rowOf("gouraud"), a = rowOf("aniso");
  EXPECT_NEAR(a[0], 0.5 * (a[2] + a[3]), 2e-4);
  const double cost = 0.5 * (a[2] / g[2] + a[3] / g[3]);
  EXPECT_NEAR(a[1], cost, 0.01 * cost);  // the printed rounds have 4 decimals of ms
  fs::remove_all(dir);
}

// No context: the message names the backend, why it failed and what to try, and the exit
// status is 1 (a runtime failure). EGL is starved of its vendor library (glvnd then
// offers no platform), OSMesa of OpenGL 4.5 (Mesa's version override).
TEST(PreviewCli, NoContextNamesTheBackendWhyAndWhatToTry) {
  const fs::path dir = tempDir("nocontext");
  const std::string out = (dir / "s.png").string();
  const std::string noEgl = "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json";
  const std::string noOsmesa = "MESA_GL_VERSION_OVERRIDE=3.3";
  CliRun r = run(fmt::format("preview --gl egl --size 16 --frames 0 -o {}", out), noEgl);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("egl: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("try --gl osmesa"), std::string::npos) << r.output;
  r = run(fmt::format("preview --gl osmesa --size 16 --frames 0 -o {}", out), noOsmesa);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("osmesa: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("4.5 core"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("try --gl egl"), std::string::npos) << r.output;
  r = run(fmt::format("preview --gl auto --size 16 --frames 0 -o {}", out), noEgl + " " + noOsmesa);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("egl: "), std::string::npos)
      << "auto reports both failures: " << r.output;
  EXPECT_NE(r.output.find("osmesa: "), std::string::npos)
      << "auto reports both failures: " << r.output;
  EXPECT_FALSE(fs::exists(dir / "s.png"));
  fs::remove_all(dir);
}

// default and fig10 render in the golden tests, fig3 in the --json one.
TEST(PreviewCli, EveryOtherBuiltInSceneRenders) {
  const fs::path dir = tempDir("builtins");
  for (const char* s : {"fig5", "fig11", "fig12", "fig13"}) {
    const CliRun r =
        run(fmt::format("preview --scene {} --size 24 --frames 0 --quiet --techniques mdf -o {}", s,
                        (dir / fmt::format("{}.png", s)).string()));
    EXPECT_EQ(r.status, 0) << s << ": " << r.output;
    EXPECT_TRUE(fs::exists(dir / fmt::format("{}_mdf.exr", s)) ||
                fs::exists(dir / fmt::format("{}_mdf_a.exr", s)))
        << s;
  }
  fs::remove_all(dir);
}

}  // namespace
