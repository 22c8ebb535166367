// libscene in process: a scene file's errors reported together with their lines, the
// warnings of a scene that lights nothing or whose camera misses the geometry, the pits
// table's typed ranges and the place each key keeps, and the man page's key lists against
// the tables they are read with.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scene/lut_params.h"
#include "scene/pits_params.h"
#include "scene/scene.h"

namespace {

scene::SceneError errorOf(const std::string& text) {
  try {
    scene::parseScene(text, "s.toml", ".");
  } catch (const scene::SceneError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return scene::SceneError("no error");
}

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

TEST(SceneErrors, AFilesErrorsAreReportedTogetherEachAtItsLine) {
  const scene::SceneError e = errorOf(
      "[render]\n"
      "size = 3\n"  // 2: out of range
      "[normal_map.pits]\n"
      "count = \"100\"\n"             // 4: a string where an integer is
      "orientation = \"sideways\"\n"  // 5: not a name of the list
      "[outputs]\n"
      "normal_map = \"n.png\"\n");
  ASSERT_EQ(e.diagnostics.size(), 3u) << e.what();
  EXPECT_EQ(e.total, 3u);
  const std::vector<std::string> lines = linesOf(e.what());
  ASSERT_EQ(lines.size(), 3u) << e.what();
  EXPECT_EQ(lines[0], "s.toml:2: render.size = 3: must be in [8, 8192]");
  EXPECT_EQ(lines[1],
            "s.toml:4: normal_map.pits.count = \"100\": expected an integer in [0, "
            "10000000]");
  EXPECT_EQ(lines[2],
            "s.toml:5: normal_map.pits.orientation = \"sideways\": must be one of "
            "random, brushed");
  const int expectLine[] = {2, 4, 5};
  const char* expectKey[] = {"render.size", "normal_map.pits.count", "normal_map.pits.orientation"};
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(e.diagnostics[k].loc.file, "s.toml");
    EXPECT_EQ(e.diagnostics[k].loc.line, expectLine[k]);
    EXPECT_EQ(e.diagnostics[k].loc.key, expectKey[k]);
    EXPECT_EQ(e.diagnostics[k].str(), lines[k]);
  }
}

TEST(SceneErrors, TwentyAreShownAndTheRestCounted) {
  std::string text = "[material]\n";
  for (int k = 0; k < 25; ++k) text += "colour" + std::to_string(k) + " = 1\n";
  const scene::SceneError e = errorOf(text);
  EXPECT_EQ(e.total, 25u);
  ASSERT_EQ(e.diagnostics.size(), scene::kMaxSceneErrors);
  const std::vector<std::string> lines = linesOf(e.what());
  ASSERT_EQ(lines.size(), 21u) << e.what();
  EXPECT_EQ(lines[0].rfind("s.toml:2: unknown key 'material.colour0'", 0), 0u) << lines[0];
  EXPECT_EQ(lines[19].rfind("s.toml:21: unknown key 'material.colour19'", 0), 0u) << lines[19];
  EXPECT_EQ(lines[20], "s.toml: 5 more errors (25 in all)");
}

TEST(SceneErrors, RulesBetweenKeysAreCheckedOnceEveryKeyPassed) {
  // Each key alone is fine; together the pit does not fit: the message is at radius' line.
  const scene::SceneError fit =
      errorOf("[normal_map.pits]\ncount = 5\nstretch = 2\nradius = 0.3\n");
  ASSERT_EQ(fit.diagnostics.size(), 1u) << fit.what();
  EXPECT_EQ(std::string(fit.what()),
            "s.toml:4: normal_map.pits.radius = 0.3: a pit must fit in half a tile (radius * "
            "stretch = 0.3 * 2 = 0.6; must be < 0.5)");
  // A key already wrong: the rule between keys is not checked on top of it.
  const scene::SceneError both =
      errorOf("[normal_map.pits]\nradius = 0.3\nstretch = 2\nsamples = 99\n");
  ASSERT_EQ(both.diagnostics.size(), 1u) << both.what();
  EXPECT_EQ(both.diagnostics[0].loc.key, "normal_map.pits.samples");
}

TEST(SceneErrors, TheOldRadiusKeysEachNameTheKeyToWrite) {
  const scene::SceneError e =
      errorOf("[normal_map.pits]\nradius_min = 0.01\nradius_max = 0.03\ncount = -1\n");
  const std::vector<std::string> lines = linesOf(e.what());
  ASSERT_EQ(lines.size(), 3u) << e.what();
  EXPECT_EQ(lines[0],
            "s.toml:2: normal_map.pits.radius_min = 0.01: replaced by one key, radius = "
            "[A, B] (here: radius = [0.01, 0.03])");
  EXPECT_EQ(lines[1],
            "s.toml:3: normal_map.pits.radius_max = 0.03: replaced by one key, radius = "
            "[A, B] (here: radius = [0.01, 0.03])");
  EXPECT_EQ(lines[2].rfind("s.toml:4: normal_map.pits.count = -1: must be an integer", 0), 0u);
}

TEST(SceneParams, RangesAreTypedAndEachKeyKeepsItsPlace) {
  const scene::Scene s = scene::parseScene(
      "[normal_map.pits]\ncount = 5\nradius = [0.01, 0.04]\ndepth = 0.5\njitter = 3\n", "s.toml",
      ".");
  ASSERT_TRUE(s.pits);
  EXPECT_EQ(s.pits->params.radius, (scene::ParamRange{0.01, 0.04, false}));
  EXPECT_EQ(s.pits->params.depth, scene::ParamRange::fixed(0.5));
  EXPECT_EQ(s.pits->where.at("radius").line, 3);
  EXPECT_EQ(s.pits->where.at("radius").str(), "s.toml:3: normal_map.pits.radius");
  // Resolved once, when read: jitter alone selects brushed, a single J is [-J, J].
  EXPECT_EQ(s.pits->resolved.params.orientation, "brushed");
  EXPECT_EQ(s.pits->resolved.radiusText, "0.01:0.04");
  EXPECT_EQ(s.pits->resolved.jitterText, "-3:3");
  EXPECT_DOUBLE_EQ(s.pits->resolved.distribution.radius.hi, 0.04);
  // The content key's text of a range is what the flag takes.
  const auto& table = scene::pitsTable();
  scene::PitsParams fromFlag;
  table.setText(fromFlag, *table.find("radius"), "0.01:0.04");
  EXPECT_EQ(fromFlag.radius, s.pits->params.radius);
  EXPECT_NE(table.key(s.pits->params).find("radius=0.01:0.04\n"), std::string::npos);
  // Each rule once, one wording, from a file or a flag.
  for (const char* bad : {"0.04:0.01", "[0.04, 0.01]"}) {
    scene::PitsParams p;
    const std::string text = bad;
    try {
      if (text[0] == '[')
        scene::parseScene("[normal_map.pits]\nradius = " + text + "\n", "s.toml", ".");
      else
        table.setText(p, *table.find("radius"), text);
      ADD_FAILURE() << bad;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("the range is reversed (give lo:hi)"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW(table.setText(fromFlag, *table.find("jitter"), "-2"), scene::ParamError);
  EXPECT_NO_THROW(table.setText(fromFlag, *table.find("jitter"), "-2:3"));
}

TEST(SceneWarnings, ASceneThatLightsNothingIsWarnedAtTheKeyToChange) {
  const std::string outputs = "[outputs]\npreview = \"p.png\"\n";
  const auto warnings = [&](const std::string& text) {
    return scene::sceneWarnings(scene::parseScene(text + outputs, "s.toml", "."));
  };
  const auto none = warnings("");
  ASSERT_EQ(none.size(), 1u);
  EXPECT_EQ(none[0].loc.key, "light");
  EXPECT_NE(none[0].message.find("lights nothing"), std::string::npos) << none[0].message;
  const auto dark = warnings("[environment]\nprocedural = \"studio\"\nintensity = 0\n");
  ASSERT_EQ(dark.size(), 1u);
  EXPECT_EQ(dark[0].str().rfind("s.toml:3: environment.intensity: the scene lights nothing", 0), 0u)
      << dark[0].str();
  EXPECT_EQ(warnings("[[light]]\nintensity = 0\n").size(), 1u);
  EXPECT_TRUE(warnings("[[light]]\nintensity = 1\n").empty());
  EXPECT_TRUE(warnings("[environment]\nprocedural = \"studio\"\n").empty());
  // Nothing is rendered: nothing to warn of.
  EXPECT_TRUE(scene::sceneWarnings(scene::parseScene("[outputs]\nlut = \"l.exr\"\n", "s.toml", "."))
                  .empty());
}

TEST(SceneWarnings, ACameraThatSeesNoneOfTheGeometryIsWarned) {
  const std::string lit = "[[light]]\nintensity = 1\n[outputs]\npreview = \"p.png\"\n";
  const auto warnings = [&](const std::string& camera) {
    return scene::sceneWarnings(scene::parseScene(camera + lit, "s.toml", "."));
  };
  // Looking away from the unit sphere at the origin.
  const auto away = warnings("[camera]\nposition = [0, 0, 5]\ntarget = [0, 0, 10]\n");
  ASSERT_EQ(away.size(), 1u);
  EXPECT_EQ(away[0].str().rfind("s.toml:3: camera.target: the camera sees nothing", 0), 0u)
      << away[0].str();
  // Aside by more than the field of view plus the sphere's angular radius.
  EXPECT_EQ(warnings("[camera]\nposition = [0, 0, 5]\ntarget = [5, 0, 5]\n").size(), 1u);
  // At the edge of the view (the sphere partly in it), inside the sphere, and looking at it.
  EXPECT_TRUE(warnings("[camera]\nposition = [0, 0, 5]\ntarget = [1.9, 0, 0]\n").empty());
  EXPECT_TRUE(warnings("[camera]\nposition = [0, 0, 0.5]\ntarget = [0, 0, 10]\n").empty());
  EXPECT_TRUE(warnings("[camera]\nposition = [0, 0, 5]\n").empty());
  EXPECT_EQ(warnings("[camera]\nposition = [0, 0, 5]\ntarget = [5, 0, 0]\n").size(), 1u);
  // A large torus fills a view that misses the unit sphere.
  EXPECT_TRUE(warnings("[geometry]\nshape = \"torus\"\nradius = 3\n[camera]\nposition = [0, 0, "
                       "5]\ntarget = [5, 0, 0]\n")
                  .empty());
}

TEST(SceneWarnings, TheBuiltInScenesHaveNone) {
  for (const std::string& name : scene::builtinSceneNames()) {
    const auto w = scene::sceneWarnings(scene::builtinScene(name));
    EXPECT_TRUE(w.empty()) << name << ": " << (w.empty() ? "" : w[0].str());
  }
}

// The man page's list of the keys of [normal_map.pits] and [lut] (SCENE FILES) is the
// tables' list.
std::vector<std::string> manKeys(const std::string& man, const std::string& table,
                                 const std::string& after, char end) {
  const size_t section = man.find(".SH SCENE FILES");
  const size_t at = man.find(".B " + table + "\n", section);
  EXPECT_NE(at, std::string::npos) << table;
  const size_t from = man.find(after, at);
  EXPECT_NE(from, std::string::npos) << table;
  std::string list =
      man.substr(from + after.size(), man.find(end, from + after.size()) - (from + after.size()));
  std::vector<std::string> keys;
  std::string key;
  for (char c : list + ",") {
    if (c == ',') {
      if (!key.empty()) keys.push_back(key);
      key.clear();
    } else if (c != ' ' && c != '\n') {
      key += c;
    }
  }
  return keys;
}

TEST(SceneParams, TheManPageListsTheKeysOfTheTables) {
  std::ifstream in(std::string(MDF_SOURCE_DIR) + "/man/mdfbake.1");
  std::stringstream text;
  text << in.rdbuf();
  const std::string man = text.str();
  std::vector<std::string> pits;
  for (const auto& p : scene::pitsTable().params()) pits.push_back(p.info.name);
  EXPECT_EQ(manKeys(man, "[normal_map.pits]", ".BR \"mdfbake pits\" :\n", ';'), pits);
  std::vector<std::string> lut;
  for (const auto& p : scene::lutTable().params())
    if (scene::lutKeyElsewhere(p.info.name).empty()) lut.push_back(p.info.name);
  EXPECT_EQ(manKeys(man, "[lut]", "\n", '('), lut);
}

}  // namespace

namespace {

// render.filter: one string for all, or an array parallel to render.techniques.
TEST(SceneParams, RenderFilterIsOneOrOnePerTechnique) {
  const scene::Scene one = scene::parseScene("[render]\nfilter = \"moments\"\n", "s.toml", ".");
  EXPECT_EQ(one.filters, std::vector<std::string>{"moments"});
  const scene::Scene list = scene::parseScene(
      "[render]\ntechniques = [\"nmap\", \"frame\"]\nfilter = [\"none\", \"moments\"]\n", "s.toml",
      ".");
  EXPECT_EQ(list.filters, (std::vector<std::string>{"none", "moments"}));
  const std::string unknown = errorOf("[render]\nfilter = \"lean\"\n").what();
  EXPECT_NE(unknown.find("s.toml:2: render.filter: unknown filter \"lean\" (known: none, moments)"),
            std::string::npos)
      << unknown;
  const std::string count =
      errorOf("[render]\ntechniques = [\"nmap\"]\nfilter = [\"none\", \"moments\"]\n").what();
  EXPECT_NE(count.find("s.toml:3: render.filter: 2 filters for 1 techniques"), std::string::npos)
      << count;
}

}  // namespace
