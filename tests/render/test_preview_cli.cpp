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
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "oiio/image_io.h"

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
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["command"], "preview");
  EXPECT_EQ(j["frames"], 4);
  EXPECT_TRUE(fs::exists(dir / "s_aniso_c.png"));  // three variations of figure 3
  // --frames 4: two rounds of two frames. Each row carries its rounds; ms per frame is
  // their median and the cost the median of the per-round ratios to Gouraud (for two
  // rounds, the means), not the ratio of the medians.
  auto rowOf = [&](const std::string& technique) {
    for (const auto& row : j["timing"])
      if (row["technique"] == technique) return row;
    ADD_FAILURE() << technique << " not timed: " << r.output;
    return nlohmann::json();
  };
  const auto g = rowOf("gouraud"), a = rowOf("aniso");
  EXPECT_EQ(g["cost"].get<double>(), 1.0);
  ASSERT_EQ(a["roundsMs"].size(), 2u);
  ASSERT_EQ(g["roundsMs"].size(), 2u);
  const double a1 = a["roundsMs"][0], a2 = a["roundsMs"][1];
  const double g1 = g["roundsMs"][0], g2 = g["roundsMs"][1];
  EXPECT_NEAR(a["msPerFrame"].get<double>(), 0.5 * (a1 + a2), 1e-9);
  EXPECT_NEAR(a["cost"].get<double>(), 0.5 * (a1 / g1 + a2 / g2), 1e-9);
  fs::remove_all(dir);
}

// Without a cost table asked for (no --frames, no --json) the timing loop does not run.
TEST(PreviewCli, NoCostTableNoTiming) {
  const fs::path dir = tempDir("notiming");
  const CliRun r = run(fmt::format("preview --scene fig10 --size 32 --techniques mdf -o {}",
                                   (dir / "s.png").string()));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("Cost relative to Gouraud"), std::string::npos) << r.output;
  const CliRun timed = run(
      fmt::format("preview --scene fig10 --size 32 --techniques mdf --frames 2 --warmup 0 -o {}",
                  (dir / "t.png").string()));
  ASSERT_EQ(timed.status, 0) << timed.output;
  EXPECT_NE(timed.output.find("Cost relative to Gouraud"), std::string::npos) << timed.output;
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

// [outputs] shader: the include of the scene's one technique, or of [shader] technique;
// a scene with several techniques and no [shader] technique is an error (exit 2) naming
// the key, with nothing written.
TEST(ShaderOutput, WritesTheIncludeOfTheScenesTechnique) {
  const fs::path dir = tempDir("shader_output");
  auto writeScene = [&](const std::string& name, const std::string& extra) {
    std::ofstream(dir / name) << "[render]\n"
                              << extra << "[material]\nex = 120\ney = 30\n"
                              << "[outputs]\ndir = \"out\"\nshader = \"material.glsl\"\n";
    return dir / name;
  };
  const CliRun one = run(fmt::format(
      "bake --quiet {}", writeScene("one.toml", "techniques = [\"gltf-aniso\"]\n").string()));
  ASSERT_EQ(one.status, 0) << one.output;
  std::ifstream in(dir / "out/material.glsl");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("technique gltf-aniso"), std::string::npos) << text;
  EXPECT_NE(text.find("const vec2 uLobe = vec2(120.0, 30.0);"), std::string::npos) << text;
  EXPECT_NE(text.find("ggxAnisoD("), std::string::npos);

  const fs::path several = writeScene("several.toml", "techniques = [\"mdf\", \"frame\"]\n");
  fs::remove_all(dir / "out");
  const CliRun ambiguous = run(fmt::format("bake --quiet {}", several.string()));
  EXPECT_EQ(ambiguous.status, 2) << ambiguous.output;
  EXPECT_NE(ambiguous.output.find("shader.technique"), std::string::npos) << ambiguous.output;
  EXPECT_FALSE(fs::exists(dir / "out/material.glsl"));

  std::ofstream(several, std::ios::app) << "[shader]\ntechnique = \"frame\"\n";
  const CliRun chosen = run(fmt::format("bake --quiet {}", several.string()));
  ASSERT_EQ(chosen.status, 0) << chosen.output;
  std::ifstream in2(dir / "out/material.glsl");
  const std::string frame((std::istreambuf_iterator<char>(in2)), std::istreambuf_iterator<char>());
  EXPECT_NE(frame.find("technique frame"), std::string::npos);
  EXPECT_EQ(frame.find("ggxAnisoD("), std::string::npos);
}

}  // namespace
