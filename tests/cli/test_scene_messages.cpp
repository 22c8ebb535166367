// A scene file's errors and warnings as mdfbake bake prints them: every error of the file
// at once, each line "mdfbake bake: file:line: key ...", the same as objects under --json,
// and the warnings of a scene that renders black or misses its geometry (exit status 0).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_harness.h"

namespace fs = std::filesystem;
using testing_cli::run;
using testing_cli::shellQuote;
using testing_cli::writeFile;

namespace {

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

const char* kThreeErrors =
    "[render]\n"
    "size = 3\n"
    "[normal_map.pits]\n"
    "count = \"100\"\n"
    "radius = [0.02, 0.03, 0.04]\n"
    "[outputs]\n"
    "normal_map = \"n.png\"\n";

TEST(CliSceneErrors, EveryErrorOfTheFileOnItsOwnPrefixedLine) {
  const fs::path dir = testing_cli::scratchDir("scene-errors");
  writeFile(dir / "s.toml", kThreeErrors);
  const std::string scene = (dir / "s.toml").string();
  const auto r = run("bake " + shellQuote(scene));
  EXPECT_EQ(r.status, 2) << r.err;
  const std::vector<std::string> lines = linesOf(r.err);
  ASSERT_EQ(lines.size(), 3u) << r.err;
  EXPECT_EQ(lines[0], "mdfbake bake: " + scene + ":2: render.size = 3: must be in [8, 8192]");
  EXPECT_EQ(lines[1], "mdfbake bake: " + scene +
                          ":4: normal_map.pits.count = \"100\": expected an integer in [0, "
                          "10000000]");
  EXPECT_EQ(lines[2], "mdfbake bake: " + scene +
                          ":5: normal_map.pits.radius = [0.02, 0.03, 0.04]: give one value, or "
                          "two for a range (lo:hi; in a scene, [lo, hi])");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// The stages' own tables ([preview], [export], ...) are read by their stages' tables, and
// their errors come out with the rest of the file's, in line order.
TEST(CliSceneErrors, TheStagesTablesErrorsComeWithTheRest) {
  const fs::path dir = testing_cli::scratchDir("scene-errors-stages");
  writeFile(dir / "s.toml",
            "[normal_map.pits]\n"
            "count = -1\n"
            "[preview]\n"
            "gl = \"vulkan\"\n"
            "size = 9000\n"
            "[export]\n"
            "normal_format = \"bc7\"\n"
            "[outputs]\n"
            "preview = \"p.png\"\n");
  const std::string scene = (dir / "s.toml").string();
  const auto r = run("bake " + shellQuote(scene));
  EXPECT_EQ(r.status, 2) << r.err;
  const std::vector<std::string> lines = linesOf(r.err);
  ASSERT_EQ(lines.size(), 4u) << r.err;
  const char* expected[] = {":2: normal_map.pits.count = -1", ":4: preview.gl = \"vulkan\"",
                            ":5: preview.size = 9000", ":7: export.normal_format = \"bc7\""};
  for (size_t k = 0; k < 4; ++k)
    EXPECT_EQ(lines[k].rfind("mdfbake bake: " + scene + expected[k], 0), 0u) << lines[k];
  EXPECT_NE(lines[1].find("auto, osmesa, egl"), std::string::npos) << lines[1];
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(CliSceneErrors, JsonGivesEachErrorAsAnObject) {
  const fs::path dir = testing_cli::scratchDir("scene-errors-json");
  writeFile(dir / "s.toml", kThreeErrors);
  const std::string scene = (dir / "s.toml").string();
  const auto r = run("bake --json " + shellQuote(scene));
  EXPECT_EQ(r.status, 2) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j.at("ok").get<bool>());
  EXPECT_EQ(j.at("errorCount").get<int>(), 3);
  const nlohmann::json& errors = j.at("errors");
  ASSERT_EQ(errors.size(), 3u) << r.out;
  const int lines[] = {2, 4, 5};
  const char* keys[] = {"render.size", "normal_map.pits.count", "normal_map.pits.radius"};
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(errors[k].at("file").get<std::string>(), scene);
    EXPECT_EQ(errors[k].at("line").get<int>(), lines[k]);
    EXPECT_EQ(errors[k].at("key").get<std::string>(), keys[k]);
    // The message begins with the key and says what is allowed.
    const std::string message = errors[k].at("message").get<std::string>();
    EXPECT_EQ(message.rfind(keys[k], 0), 0u) << message;
  }
  EXPECT_NE(errors[0].at("message").get<std::string>().find("must be in [8, 8192]"),
            std::string::npos);
}

TEST(CliSceneErrors, TwentyFiveErrorsShowTwentyAndSayHowManyMore) {
  const fs::path dir = testing_cli::scratchDir("scene-errors-many");
  std::string text = "[material]\n";
  for (int k = 0; k < 25; ++k) text += "ex" + std::to_string(k) + " = 1\n";
  writeFile(dir / "s.toml", text + "[outputs]\nlut = \"l.exr\"\n");
  const std::string scene = (dir / "s.toml").string();
  const auto r = run("bake " + shellQuote(scene));
  EXPECT_EQ(r.status, 2);
  const std::vector<std::string> lines = linesOf(r.err);
  ASSERT_EQ(lines.size(), 21u) << r.err;
  for (size_t k = 0; k < 20; ++k)
    EXPECT_EQ(lines[k].rfind("mdfbake bake: " + scene + ":" + std::to_string(k + 2) +
                                 ": unknown key 'material.ex" + std::to_string(k) + "'",
                             0),
              0u)
        << lines[k];
  EXPECT_EQ(lines[20], "mdfbake bake: " + scene + ": 5 more errors (25 in all)");
  const auto json = run("bake --json " + shellQuote(scene));
  const nlohmann::json j = nlohmann::json::parse(json.out);
  EXPECT_EQ(j.at("errors").size(), 20u);
  EXPECT_EQ(j.at("errorCount").get<int>(), 25);
}

// The warnings go to standard error with the prefix and leave the exit status 0; --json
// lists them. A dry run reads the scene as a bake does and renders nothing.
TEST(CliSceneWarnings, ADarkSceneAndAMissedGeometryAreWarnedAGoodSceneIsNot) {
  const fs::path dir = testing_cli::scratchDir("scene-warnings");
  const std::string outputs = "[outputs]\npreview = \"p.png\"\n";
  writeFile(dir / "dark.toml", "[material]\nex = 100\n" + outputs);
  writeFile(
      dir / "away.toml",
      "[[light]]\nintensity = 2\n[camera]\nposition = [0, 0, 5]\ntarget = [0, 0, 9]\n" + outputs);
  writeFile(dir / "good.toml",
            "[[light]]\nintensity = 2\n[camera]\nposition = [0, 0, 5]\n" + outputs);
  const std::string dark = (dir / "dark.toml").string(), away = (dir / "away.toml").string();
  const auto d = run("bake --dry-run " + shellQuote(dark));
  EXPECT_EQ(d.status, 0) << d.err;
  EXPECT_NE(d.err.find("mdfbake bake: " + dark + ": warning: light: the scene lights nothing"),
            std::string::npos)
      << d.err;
  const auto a = run("bake --dry-run " + shellQuote(away));
  EXPECT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.err.find("mdfbake bake: " + away +
                       ":5: warning: camera.target: the camera sees nothing of the geometry"),
            std::string::npos)
      << a.err;
  EXPECT_EQ(a.err.find("lights nothing"), std::string::npos) << a.err;
  const auto j = run("bake --dry-run --json " + shellQuote(away));
  const nlohmann::json w = nlohmann::json::parse(j.out).at("warnings");
  ASSERT_EQ(w.size(), 1u) << j.out;
  EXPECT_EQ(w[0].at("line").get<int>(), 5);
  EXPECT_EQ(w[0].at("key").get<std::string>(), "camera.target");
  const auto g = run("bake --dry-run " + shellQuote(dir / "good.toml"));
  EXPECT_EQ(g.status, 0) << g.err;
  EXPECT_EQ(g.err.find(": warning: "), std::string::npos) << g.err;
  // --quiet silences the notes and the summary, not a warning.
  const auto q = run("bake --dry-run --quiet " + shellQuote(dark));
  ASSERT_EQ(q.err.find('\n'), q.err.size() - 1) << q.err;
  EXPECT_NE(q.err.find(": warning: light:"), std::string::npos) << q.err;
}

}  // namespace
