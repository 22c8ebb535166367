// Where a bake writes: the output directory is named explicitly ([outputs] dir, or -o /
// --out-dir) and may be anywhere, a build tree beside the sources included; what the
// scene implies (its [outputs] paths, the files a stage writes beside one) stays inside
// it unless --allow-outside.
#include <gtest/gtest.h>

#include <string>

#include "cli_harness.h"

namespace fs = std::filesystem;
using testing_cli::run;
using testing_cli::shellQuote;
using testing_cli::writeFile;

namespace {

std::string scene(const std::string& dir, const std::string& lut = "lut.exr") {
  return "[lut]\ndelta_res = 4\nh_res = 8\n[outputs]\n" +
         (dir.empty() ? std::string() : "dir = \"" + dir + "\"\n") + "lut = \"" + lut + "\"\n";
}

TEST(CliOutDir, AClimbingOrAbsoluteDirIsABuildTree) {
  const auto root = testing_cli::scratchDir("outdir-explicit");
  // dir = "../build/a": out of the scene's directory, into a build tree beside it.
  writeFile(root / "src" / "climb.toml", scene("../build/a"));
  const auto climb = run("bake -q " + shellQuote(root / "src" / "climb.toml"));
  EXPECT_EQ(climb.status, 0) << climb.err;
  EXPECT_TRUE(fs::is_regular_file(root / "build" / "a" / "lut.exr"));
  EXPECT_TRUE(fs::is_regular_file(root / "build" / "a" / "manifest.json"));
  // An absolute dir.
  writeFile(root / "src" / "abs.toml", scene((root / "build" / "b").string()));
  const auto abs = run("bake -q " + shellQuote(root / "src" / "abs.toml"));
  EXPECT_EQ(abs.status, 0) << abs.err;
  EXPECT_TRUE(fs::is_regular_file(root / "build" / "b" / "lut.exr"));
  EXPECT_FALSE(fs::exists(root / "src" / "out"));
}

TEST(CliOutDir, TheFlagReplacesTheScenesDirWhereverEitherPoints) {
  const auto root = testing_cli::scratchDir("outdir-flag");
  // A scene whose dir points somewhere else: -o wins, and dir is neither used nor blamed.
  writeFile(root / "withdir.toml", scene((root / "unused").string()));
  for (const fs::path& target :
       {root / "inside" / "path", root.parent_path() / (root.filename().string() + "-beside")}) {
    fs::remove_all(target);
    const auto r =
        run("bake --out-dir " + shellQuote(target) + " " + shellQuote(root / "withdir.toml"));
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.err.find("outputs.dir"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_regular_file(target / "lut.exr")) << target;
  }
  fs::remove_all(root.parent_path() / (root.filename().string() + "-beside"));
  EXPECT_FALSE(fs::exists(root / "unused"));
  // A relative -o is relative to the working directory, not to the scene.
  const auto rel = run("bake -q -o " + shellQuote(root / "rel") + "/../rel2 " +
                       shellQuote(root / "withdir.toml"));
  EXPECT_EQ(rel.status, 0) << rel.err;
  EXPECT_TRUE(fs::is_regular_file(root / "rel2" / "lut.exr"));
}

TEST(CliOutDir, WhatTheSceneImpliesStaysInsideTheOutputDirectory) {
  const auto root = testing_cli::scratchDir("outdir-contained");
  writeFile(root / "s.toml", scene("../build", "../escape.exr"));
  for (const std::string& flags : {std::string(), "-o " + shellQuote(root / "o")}) {
    const auto r = run("bake " + flags + " " + shellQuote(root / "s.toml"));
    EXPECT_EQ(r.status, 2) << flags;
    EXPECT_NE(r.err.find("s.toml:6: outputs.lut = \"../escape.exr\" is outside the output "
                         "directory"),
              std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("--allow-outside permits it"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(root.parent_path() / "escape.exr"));
  EXPECT_FALSE(fs::exists(root / "escape.exr"));
  // --allow-outside, still accepted, lets the output path leave the directory.
  const auto allowed = run("bake -q --allow-outside -o " + shellQuote(root / "o") + " " +
                           shellQuote(root / "s.toml"));
  EXPECT_EQ(allowed.status, 0) << allowed.err;
  EXPECT_TRUE(fs::is_regular_file(root / "escape.exr"));
  EXPECT_NE(run("bake --help").out.find("--allow-outside"), std::string::npos);
}

}  // namespace
