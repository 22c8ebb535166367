// The bake plan in process, after ninja's build_test.cc: a virtual file system and a
// fake runner, so that "touch this input, these stages rerun" takes microseconds.
#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

#include "bake/plan.h"
#include "meshio/mesh_file.h"
#include "scene/scene.h"

namespace bake {
namespace {

// Files in memory; every write advances a clock, so a rewritten file has a new mtime.
class VirtualFileSystem final : public FileSystem {
 public:
  std::optional<FileStat> stat(const fs::path& p) const override {
    const auto it = files.find(p.generic_string());
    if (it == files.end()) return std::nullopt;
    return FileStat{it->second.text.size(), it->second.mtime};
  }
  std::string hash(const fs::path& p) const override {
    ++hashes;
    const auto it = files.find(p.generic_string());
    if (it == files.end()) throw std::runtime_error(p.string() + ": no such file");
    return hashBytes(it->second.text);
  }
  std::optional<std::string> read(const fs::path& p) const override {
    const auto it = files.find(p.generic_string());
    if (it == files.end()) return std::nullopt;
    return it->second.text;
  }
  void write(const fs::path& p, const std::string& text) override {
    files[p.generic_string()] = {text, ++clock};
  }
  void touch(const std::string& p) { files.at(p).mtime = ++clock; }
  void remove(const std::string& p) { files.erase(p); }

  struct File {
    std::string text;
    int64_t mtime = 0;
  };
  std::map<std::string, File> files;
  int64_t clock = 0;
  mutable int hashes = 0;
};

// Runs a stage by writing each output as its id, parameters and the inputs' contents;
// records which stages ran. `failing` stages throw, `interruptAt` throws Interrupted.
class FakeRunner final : public Runner {
 public:
  explicit FakeRunner(VirtualFileSystem& fs) : fs_(fs) {}
  StageResult run(const Stage& s, Progress&) override {
    ran.push_back(s.id);
    if (failing.count(s.id)) throw std::runtime_error(s.id + " failed");
    if (refusing.count(s.id)) throw InputError(s.id + " refused its input");
    if (s.id == interruptAt) throw Interrupted();
    std::string text = s.id + "|" + s.params;
    for (const auto& in : s.inputs) text += '|' + fs_.read(in).value_or("?");
    StageResult r;
    for (const auto& o : s.outputs) {
      fs_.write(o, text + "|" + o.generic_string());
      r.wrote.push_back(o);
    }
    return r;
  }
  std::vector<std::string> ran;
  std::set<std::string> failing, refusing;
  std::string interruptAt;

 private:
  VirtualFileSystem& fs_;
};

// pits -> normal.png -> preview; lut -> lut.exr -> preview; the scene's env map is an
// external input of the preview.
struct Fixture {
  VirtualFileSystem fs;
  std::string pitsParams = "count=300", lutParams = "h_res=64", previewParams = "size=512";

  Fixture() { fs.write("../env.exr", "sky"); }

  Plan plan() {
    Plan p(fs, ".mdfbake/state.json");
    p.add({"preview", previewParams, {"normal.png", "lut.exr", "../env.exr"}, {"preview.png"}, {}});
    p.add({"pits", pitsParams, {}, {"normal.png"}, {}});
    p.add({"lut", lutParams, {}, {"lut.exr"}, {}});
    return p;
  }
  std::vector<std::string> bake(bool force = false) {
    Plan p = plan();
    FakeRunner runner(fs);
    p.execute(runner, force, [](const Stage&) -> Progress& { return Progress::none(); });
    return runner.ran;
  }
  using Ran = std::vector<std::string>;
};

TEST(Plan, OrdersStagesAfterTheStagesTheyRead) {
  Fixture f;
  Plan p = f.plan();
  std::vector<std::string> ids;
  for (const Stage* s : p.order()) ids.push_back(s->id);
  EXPECT_EQ(ids, (Fixture::Ran{"pits", "lut", "preview"}));
}

TEST(Plan, FirstBakeRunsEverythingSecondNothing) {
  Fixture f;
  EXPECT_EQ(f.bake(), (Fixture::Ran{"pits", "lut", "preview"}));
  EXPECT_EQ(f.bake(), Fixture::Ran{});
  EXPECT_EQ(f.bake(true), (Fixture::Ran{"pits", "lut", "preview"}));
}

TEST(Plan, ChangedParametersRerunTheStageAndWhatReadsIt) {
  Fixture f;
  f.bake();
  f.pitsParams = "count=301";
  EXPECT_EQ(f.bake(), (Fixture::Ran{"pits", "preview"}));
  f.lutParams = "h_res=32";
  EXPECT_EQ(f.bake(), (Fixture::Ran{"lut", "preview"}));
  f.previewParams = "size=256";
  EXPECT_EQ(f.bake(), Fixture::Ran{"preview"});
  EXPECT_EQ(f.bake(), Fixture::Ran{});
}

TEST(Plan, ChangedExternalInputRerunsItsReaders) {
  Fixture f;
  f.bake();
  f.fs.write("../env.exr", "another sky");
  EXPECT_EQ(f.bake(), Fixture::Ran{"preview"});
}

TEST(Plan, TouchedButUnchangedFilesRunNothingAndAreHashedOnce) {
  Fixture f;
  f.bake();
  f.fs.touch("../env.exr");
  f.fs.touch("normal.png");
  EXPECT_EQ(f.bake(), Fixture::Ran{});
  const int hashes = f.fs.hashes;
  EXPECT_EQ(f.bake(), Fixture::Ran{});
  EXPECT_EQ(f.fs.hashes, hashes) << "an unchanged stat must reuse the recorded hash";
}

TEST(Plan, DeletedOrEditedOutputsAreRebuilt) {
  Fixture f;
  f.bake();
  f.fs.remove("lut.exr");
  EXPECT_EQ(f.bake(), (Fixture::Ran{"lut"}));
  f.fs.write("normal.png", "hand-edited");
  EXPECT_EQ(f.bake(), (Fixture::Ran{"pits"}));
  EXPECT_EQ(f.bake(), Fixture::Ran{});
}

TEST(Plan, DecideSaysWhyWithoutRunning) {
  Fixture f;
  f.bake();
  f.pitsParams = "count=1";
  Plan p = f.plan();
  const auto d = p.decide(false);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].first->id, "pits");
  EXPECT_TRUE(d[0].second.run);
  EXPECT_FALSE(d[1].second.run) << d[1].second.why;
  EXPECT_TRUE(d[2].second.run) << "the preview reads what pits rewrites";
  EXPECT_NE(d[2].second.why.find("'pits' changed before it"), std::string::npos) << d[2].second.why;
  EXPECT_EQ(f.bake(), (Fixture::Ran{"pits", "preview"})) << "decide() ran or recorded nothing";
}

TEST(Plan, CorruptStateRebakesWithANote) {
  for (const std::string& junk :
       std::vector<std::string>{"", "{", "null", "{\"format\":\"mdfbake-state\",\"version\":1}",
                                "{\"format\":\"mdfbake-state\",\"version\":1,\"stages\":{\"pits\":{"
                                "\"key\":3}},\"inputs\":{}}",
                                std::string("\0\xff\xfe", 3)}) {
    Fixture f;
    f.bake();
    f.fs.write(".mdfbake/state.json", junk);
    Plan p = f.plan();
    ASSERT_EQ(p.notes().size(), 1u) << junk;
    EXPECT_NE(p.notes()[0].find(".mdfbake/state.json"), std::string::npos);
    EXPECT_EQ(f.bake(), (Fixture::Ran{"pits", "lut", "preview"})) << junk;
    EXPECT_EQ(f.bake(), Fixture::Ran{}) << "the state is whole again";
  }
}

TEST(Plan, FailedStageSkipsItsReadersAndRunsAgainNextTime) {
  Fixture f;
  Plan p = f.plan();
  FakeRunner runner(f.fs);
  runner.failing = {"pits"};
  const auto reports =
      p.execute(runner, false, [](const Stage&) -> Progress& { return Progress::none(); });
  EXPECT_EQ(runner.ran, (Fixture::Ran{"pits", "lut"}));
  ASSERT_EQ(reports.size(), 3u);
  EXPECT_FALSE(reports[0].ok);
  EXPECT_EQ(reports[0].error, "pits failed");
  EXPECT_TRUE(reports[1].ok);
  EXPECT_FALSE(reports[2].ok);
  EXPECT_NE(reports[2].decision.why.find("'pits' failed"), std::string::npos);
  EXPECT_EQ(f.bake(), (Fixture::Ran{"pits", "preview"}));
}

// What a failed stage threw is kept, so that the bake tells bad input (exit 2) from a
// runtime failure (exit 1) as the stage's own command does; bad input is that of any
// layer (a scene value, a mesh file).
TEST(Plan, AFailedStageKeepsWhatItThrew) {
  Fixture f;
  Plan p = f.plan();
  FakeRunner runner(f.fs);
  runner.failing = {"pits"};
  runner.refusing = {"lut"};
  const auto reports =
      p.execute(runner, false, [](const Stage&) -> Progress& { return Progress::none(); });
  ASSERT_EQ(reports.size(), 3u);
  EXPECT_EQ(reports[0].id, "pits");
  EXPECT_TRUE(reports[0].failure);
  EXPECT_FALSE(isInputError(reports[0].failure));
  EXPECT_EQ(reports[1].error, "lut refused its input");
  EXPECT_TRUE(isInputError(reports[1].failure));
  EXPECT_FALSE(reports[2].ok);
  EXPECT_FALSE(reports[2].failure) << "not run: it threw nothing";
  EXPECT_FALSE(isInputError(reports[2].failure));
  EXPECT_TRUE(isInputError(render::MeshFileError("m.obj: line 2: v \"nan\"")));
  EXPECT_TRUE(isInputError(scene::SceneError("s.toml:5: geometry.mesh")));
  EXPECT_FALSE(isInputError(std::runtime_error("disk full")));
}

TEST(Plan, InterruptKeepsTheWorkDoneAndRunsNothingAfter) {
  Fixture f;
  Plan p = f.plan();
  FakeRunner runner(f.fs);
  runner.interruptAt = "lut";
  const auto reports =
      p.execute(runner, false, [](const Stage&) -> Progress& { return Progress::none(); });
  EXPECT_EQ(runner.ran, (Fixture::Ran{"pits", "lut"}));
  EXPECT_TRUE(reports[1].interrupted);
  EXPECT_TRUE(reports[2].interrupted);
  EXPECT_FALSE(f.fs.files.count("preview.png"));
  EXPECT_EQ(f.bake(), (Fixture::Ran{"lut", "preview"})) << "pits was recorded";
}

TEST(Plan, StageThatDoesNotWriteADeclaredOutputFails) {
  VirtualFileSystem fs;
  Plan p(fs, "state.json");
  p.add({"a", "", {}, {"a.png"}, {}});
  class Lazy final : public Runner {
    StageResult run(const Stage&, Progress&) override { return {}; }
  } lazy;
  const auto r = p.execute(lazy, false, [](const Stage&) -> Progress& { return Progress::none(); });
  EXPECT_FALSE(r[0].ok);
  EXPECT_NE(r[0].error.find("a.png"), std::string::npos) << r[0].error;
}

TEST(Plan, RejectsCyclesDuplicatesAndSharedOutputs) {
  VirtualFileSystem fs;
  Plan p(fs, "state.json");
  p.add({"a", "", {"b.out"}, {"a.out"}, {}});
  p.add({"b", "", {"a.out"}, {"b.out"}, {}});
  try {
    p.order();
    FAIL() << "a cycle was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("a -> b -> a"), std::string::npos) << e.what();
  }
  EXPECT_THROW(p.add({"a", "", {}, {"c.out"}, {}}), std::invalid_argument);
  EXPECT_THROW(p.add({"c", "", {}, {"a.out"}, {}}), std::invalid_argument);
  EXPECT_THROW(p.add({"d", "", {}, {"d.out", "d.out"}, {}}), std::invalid_argument);
}

TEST(Plan, MissingExternalInputIsNamed) {
  Fixture f;
  f.fs.remove("../env.exr");
  Plan p = f.plan();
  try {
    p.decide(false);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("env.exr"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bake
