// Faults as an unlucky user meets them (docs/robustness.md). A full disk at a write point
// of a stage with several files keeps every earlier file of the stage byte for byte and
// leaves no temporary (render::setWriteFaultForTesting). Signals at random points of a
// small bake leave each stage's earlier set or its new set whole, no temporary, a manifest
// that describes the files on disk, and exit 128 + the signal. Two bakes into one
// directory never mix their outputs. The children of bake --jobs die with their parent
// and are interrupted with it.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "../cli/cli_harness.h"
#include "../io/signal_harness.h"
#include "bake/lut.h"
#include "bake/pits.h"
#include "bake/plan.h"
#include "bake/preview.h"
#include "bake/reference.h"
#include "files/atomic_file.h"
#include "scene/scene.h"

namespace fs = std::filesystem;
using testing_cli::filesUnder;
using testing_cli::readFile;
using testing_cli::shellQuote;
using testing_cli::writeFile;
using testing_signals::catchesSigterm;
using testing_signals::spawn;

namespace {

using Files = std::map<std::string, std::string>;  // relative path -> bytes

std::vector<std::string> namesOf(const Files& f) {
  std::vector<std::string> n;
  for (const auto& [name, bytes] : f) n.push_back(name);
  return n;
}

// --- A full disk at the write points of one stage -------------------------------------

// run(dir, version) writes one stage's set into dir: version 0 the earlier set, 1 another.
// The version-1 run is failed at write point k (ENOSPC) for `spread` points across the
// run and every point of its end (the renames of the commit and the last links);
// each try must throw naming the full disk and leave the directory as it was.
// Then version 1 runs whole and every file of the set is the new one.
void expectEveryFaultKeepsTheSet(const std::string& name,
                                 const std::function<void(const fs::path&, int)>& run, long spread,
                                 const std::set<std::string>& timed = {}) {
  const fs::path root = testing_cli::scratchDir("faults-" + name);
  const fs::path dir = root / "set", fresh = root / "fresh";
  run(dir, 0);
  const Files before = filesUnder(dir);
  ASSERT_GE(before.size(), 1u);

  run(fresh, 0);  // the same files in place, so that the count includes the backup links
  render::setWriteFaultForTesting(0);
  run(fresh, 1);
  const long points = render::writePointsForTesting();
  const Files after = filesUnder(fresh);
  ASSERT_EQ(namesOf(after), namesOf(before));
  for (const auto& [file, bytes] : before)
    EXPECT_NE(after.at(file), bytes) << name << ": " << file << " is the same in both versions";

  std::set<long> tries;
  const long tail = long(before.size()) + 2;  // the renames and the last links
  for (long k = std::max(1L, points - tail); k <= points; ++k) tries.insert(k);
  for (long i = 0; i < spread && points > 1; ++i) tries.insert(1 + i * (points - 1) / spread);
  for (long k : tries) {
    render::setWriteFaultForTesting(k, ENOSPC);
    std::string error;
    try {
      run(dir, 1);
    } catch (const std::exception& e) {
      error = e.what();
    }
    render::setWriteFaultForTesting(0);
    EXPECT_NE(error.find(std::strerror(ENOSPC)), std::string::npos)
        << name << ": write point " << k << " of " << points << ": " << error;
    const Files now = filesUnder(dir);
    EXPECT_EQ(namesOf(now), namesOf(before)) << name << ": point " << k << " of " << points;
    for (const auto& [file, bytes] : before)
      EXPECT_TRUE(now.count(file) && now.at(file) == bytes)
          << name << ": " << file << " changed by a fault at point " << k << " of " << points;
    if (::testing::Test::HasFailure()) return;  // one point's report is enough
  }
  run(dir, 1);
  const Files whole = filesUnder(dir);
  ASSERT_EQ(namesOf(whole), namesOf(after));
  for (const auto& [file, bytes] : after) {
    if (timed.count(file)) continue;
    EXPECT_TRUE(whole.at(file) == bytes) << name << ": " << file;
  }
}

TEST(StageFaults, AFullDiskInThePitsStageKeepsItsEarlierMaps) {
  expectEveryFaultKeepsTheSet(
      "pits",
      [](const fs::path& dir, int version) {
        scene::PitsParams p;
        p.size = {64, 64};
        p.count = 30;
        p.radius = scene::ParamRange::fixed(0.08);
        p.samples = 1;
        p.seed = uint64_t(3 + version);
        bake::PitsRequest r;
        r.pits = scene::resolvePits(p, {"size", "count", "radius", "samples", "seed"});
        r.normalMap = dir / "n.png";
        r.height = dir / "h.exr";
        r.ids = dir / "ids.png";
        r.moments = dir / "m.exr";
        bake::runPits(r, bake::Progress::none());
      },
      40);
}

TEST(StageFaults, AFullDiskInTheLutStageKeepsTheEarlierTable) {
  expectEveryFaultKeepsTheSet(
      "lut",
      [](const fs::path& dir, int version) {
        bake::LutRequest r;
        r.params.deltaRes = 2;
        r.params.hRes = 8;
        r.params.ex = 50 + 50 * version;
        r.output = dir / "lut.exr";
        bake::runLut(r, bake::Progress::none());
      },
      20);
}

TEST(StageFaults, AFullDiskInThePreviewStageKeepsItsEarlierImagesSheetAndCostTable) {
  expectEveryFaultKeepsTheSet("preview",
                              [](const fs::path& dir, int version) {
                                bake::PreviewRequest r;
                                r.scene = scene::builtinScene("fig10");
                                r.scene.ex = 100 + 100 * version;
                                r.scene.variations.clear();
                                r.params.size = 24;
                                r.params.techniques = "mdf,aniso";
                                r.params.frames = 2;
                                r.params.warmup = 0;
                                r.sheet = dir / "sheet.png";
                                r.costTable = dir / "cost.json";
                                bake::runPreview(r, bake::Progress::none());
                              },
                              4, {"cost.json"});
}

#ifdef MDF_HAVE_EMBREE
TEST(StageFaults, AFullDiskInTheReferenceStageKeepsTheEarlierPair) {
  expectEveryFaultKeepsTheSet(
      "reference",
      [](const fs::path& dir, int version) {
        bake::ReferenceRequest r;
        r.scene = scene::parseScene(
            "[geometry]\nshape = \"plane\"\n[camera]\nposition = [0, 0, 2.6]\n[normal_map]\n"
            "tiling = 1\n[normal_map.pits]\ncount = 10\nradius = 0.1\nsize = 32\nseed = 3\n",
            "plane.toml", dir);
        r.params.size = 16;
        r.params.spp = 2;
        r.params.seed = uint64_t(1 + version);
        r.output = dir / "ref.exr";
        bake::runReference(r, bake::Progress::none());
      },
      12);
}
#endif

// An interrupt found at a set's commit throws the stage's Interrupted, not a failure (so
// that the plan keeps the stage's earlier record); nothing is renamed.
bool gStop = false;
bool stopNow() {
  return gStop;
}

TEST(StageFaults, AnInterruptAtTheCommitIsInterruptedAndKeepsTheSet) {
  const fs::path dir = testing_cli::scratchDir("faults-commit-interrupt");
  scene::PitsParams p;
  p.size = {32, 32};
  p.count = 10;
  p.samples = 1;
  bake::PitsRequest r;
  r.pits = scene::resolvePits(p, {"size", "count", "samples", "seed"});
  r.normalMap = dir / "n.png";
  r.height = dir / "h.exr";
  bake::runPits(r, bake::Progress::none());
  const Files before = filesUnder(dir);
  p.seed = 99;
  r.pits = scene::resolvePits(p, {"size", "count", "samples", "seed"});
  // The stage's own progress never says stop: only the file layer's check does.
  render::setInterruptCheck(&stopNow);
  gStop = true;
  EXPECT_THROW(bake::runPits(r, bake::Progress::none()), bake::Interrupted);
  gStop = false;
  render::setInterruptCheck(nullptr);
  EXPECT_EQ(filesUnder(dir), before);
}

// --- mdfbake bake as a process ---------------------------------------------------------

// A small scene whose stages write sets of several files: pits (3 maps), two tables and
// a reference (radiance and variance). `version` changes the pits' seed and the lobe, so
// that every stage but the warp table bakes other bytes. No preview: its GL context is
// the slowest part of a bake this small (StageFaults covers its set).
std::string smallScene(int version) {
  return "[render]\nsize = 24\n[geometry]\nshape = \"plane\"\n[camera]\nposition = [0, 0, 2.6]\n"
         "[material]\nex = " +
         std::to_string(100 + 50 * version) +
         "\ney = 10\n[[light]]\ndirection = [0, 0.5, 1]\nintensity = 2\n"
         "[normal_map]\ntiling = 2\n[normal_map.pits]\ncount = 40\nradius = 0.05\nsize = 128\n"
         "samples = 2\nseed = " +
         std::to_string(3 + version) +
         "\n[lut]\ndelta_res = 4\nh_res = 8\n[reference]\nsize = 16\nspp = 2\n"
         "[outputs]\nnormal_map = \"n.png\"\nheight_map = \"h.exr\"\nmoments = \"m.exr\"\n"
         "lut = \"lut.exr\"\nlut_warp = \"warp.exr\"\nreference = \"ref.exr\"\n";
}

// The exit status of a process that ended (128 + the signal when killed), or -1 when it
// has not ended after `seconds`.
int waitExit(pid_t pid, double seconds = 60) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (r < 0) return -2;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return -1;
}

// The files of each stage, as a finished bake's manifest lists them.
std::map<std::string, std::vector<std::string>> stageFiles(const fs::path& dir) {
  std::map<std::string, std::vector<std::string>> out;
  const nlohmann::json manifest = nlohmann::json::parse(readFile(dir / "manifest.json"));
  for (const auto& o : manifest["outputs"])
    out[o["stage"].get<std::string>()].push_back(o["path"].get<std::string>());
  return out;
}

// Two finished bakes of smallScene(0) and smallScene(1) under root, and the scene files.
struct Versions {
  fs::path root, scene[2], done[2];
  Files files[2];
  std::map<std::string, std::vector<std::string>> stages;
};

Versions bakeBoth(const std::string& name) {
  Versions v;
  v.root = testing_cli::scratchDir(name);
  for (int k = 0; k < 2; ++k) {
    v.scene[k] = v.root / ("v" + std::to_string(k) + ".toml");
    writeFile(v.scene[k], smallScene(k));
    v.done[k] = v.root / ("done" + std::to_string(k));
    const auto r = testing_cli::run("bake --quiet " + shellQuote(v.scene[k]) + " --out-dir " +
                                    shellQuote(v.done[k]));
    EXPECT_EQ(r.status, 0) << r.err;
    v.files[k] = filesUnder(v.done[k]);
  }
  v.stages = stageFiles(v.done[1]);
  return v;
}

// What an interrupted or refused bake may leave in `dir`: the files of the finished bakes
// and nothing else (no temporary); each stage's files all of one version; a manifest
// whose hashes are the files'; a state that says a stage is up to date for version
// `next` exactly when its files are that version's (next < 0: the normal map's version).
void expectWholeSets(const Versions& v, const fs::path& dir, int next, const std::string& what) {
  const Files now = filesUnder(dir);
  if (next < 0) next = now.count("n.png") && now.at("n.png") == v.files[1].at("n.png") ? 1 : 0;
  EXPECT_EQ(namesOf(now), namesOf(v.files[0])) << what;
  std::map<std::string, bool> isNext;
  for (const auto& [stage, files] : v.stages) {
    int same[2] = {0, 0};
    for (const std::string& f : files)
      for (int k = 0; k < 2; ++k) same[k] += now.count(f) && now.at(f) == v.files[k].at(f);
    const int n = int(files.size());
    EXPECT_TRUE(same[0] == n || same[1] == n)
        << what << ": stage " << stage << " has " << same[0] << " files of one version and "
        << same[1] << " of the other, of " << n;
    isNext[stage] = same[next] == n;
  }
  if (!now.count("manifest.json")) return;
  const nlohmann::json manifest = nlohmann::json::parse(now.at("manifest.json"));
  for (const auto& o : manifest["outputs"]) {
    const std::string path = o["path"];
    EXPECT_TRUE(now.count(path) &&
                bake::hashBytes(now.at(path)) == o["xxh3_128"].get<std::string>())
        << what << ": the manifest's hash of " << path << " is not the file's";
  }
  const auto plan = testing_cli::run("bake --dry-run --json " + shellQuote(v.scene[next]) +
                                     " --out-dir " + shellQuote(dir));
  ASSERT_EQ(plan.status, 0) << plan.err;
  const nlohmann::json planned = nlohmann::json::parse(plan.out);
  for (const auto& s : planned["plan"]) {
    const std::string id = s["stage"];
    if (!isNext.count(id)) continue;
    EXPECT_EQ(s["run"].get<bool>(), !isNext[id])
        << what << ": stage " << id << " would " << (s["run"].get<bool>() ? "" : "not ")
        << "run: " << s["why"];
  }
}

void copyTree(const fs::path& from, const fs::path& to) {
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
}

// SIGINT, SIGTERM and SIGHUP at random points of a bake over an earlier one (8 tries,
// seeded): every stage keeps its earlier set or has its new one whole, no temporary is
// left, the manifest and the state describe the files, and the status is 128 + signal.
TEST(BakeFaults, SignalsAtRandomPointsLeaveWholeSets) {
  const Versions v = bakeBoth("faults-signals");
  ASSERT_FALSE(HasFailure());
  // How long the second version takes over the first once its handlers are installed:
  // the signals fall inside that.
  const fs::path timing = v.root / "timing";
  copyTree(v.done[0], timing);
  const pid_t once = spawn({"bake", "--quiet", v.scene[1].string(), "--out-dir", timing.string()});
  ASSERT_TRUE(catchesSigterm(once));
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(waitExit(once), 0);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::mt19937 rng(13);
  std::uniform_real_distribution<double> at(0.0, 0.9 * seconds);
  const int signals[] = {SIGINT, SIGTERM, SIGHUP};
  int interrupted = 0;
  for (int k = 0; k < 8; ++k) {
    const int sig = signals[k % 3];
    const fs::path dir = v.root / ("try" + std::to_string(k));
    copyTree(v.done[0], dir);
    const pid_t pid = spawn({"bake", "--quiet", v.scene[1].string(), "--out-dir", dir.string()});
    ASSERT_TRUE(catchesSigterm(pid));
    const double delay = at(rng);
    std::this_thread::sleep_for(std::chrono::duration<double>(delay));
    ::kill(pid, sig);
    const int status = waitExit(pid);
    const std::string what = "try " + std::to_string(k) + ", signal " + std::to_string(sig) +
                             " after " + std::to_string(delay) + " s";
    EXPECT_TRUE(status == 128 + sig || status == 0) << what << ": status " << status;
    interrupted += status == 128 + sig;
    expectWholeSets(v, dir, 1, what);
    if (HasFailure()) return;
  }
  EXPECT_GT(interrupted, 0) << "every bake finished before its signal";
}

// Two bakes of different scenes into one directory at once, three times, the second
// started a little later each time: each exits 0, or 1 naming the other as the holder of
// the lock; the directory holds whole sets of one scene or the other, never a mix.
TEST(BakeFaults, TwoBakesIntoOneDirectoryNeverMix) {
  const Versions v = bakeBoth("faults-concurrent");
  ASSERT_FALSE(HasFailure());
  for (int k = 0; k < 3; ++k) {
    const fs::path dir = v.root / ("both" + std::to_string(k));
    copyTree(v.done[0], dir);
    fs::remove(dir / ".mdfbake/state.json");  // both versions have everything to bake
    const fs::path err[2] = {v.root / "err0", v.root / "err1"};
    const pid_t a =
        spawn({"bake", "--quiet", v.scene[1].string(), "--out-dir", dir.string()}, {}, err[0]);
    std::this_thread::sleep_for(std::chrono::milliseconds(40 * k));
    const pid_t b =
        spawn({"bake", "--quiet", v.scene[0].string(), "--out-dir", dir.string()}, {}, err[1]);
    const int status[2] = {waitExit(a), waitExit(b)};
    const pid_t pids[2] = {a, b};
    int refused = -1;
    for (int i = 0; i < 2; ++i) {
      EXPECT_TRUE(status[i] == 0 || status[i] == 1) << "try " << k << ": status " << status[i];
      if (status[i] != 1) continue;
      refused = i;
      const std::string text = readFile(err[i]);
      EXPECT_NE(text.find("another bake is writing into"), std::string::npos) << text;
      EXPECT_NE(text.find("process " + std::to_string(pids[1 - i])), std::string::npos) << text;
    }
    EXPECT_NE(status[0] + status[1], 2) << "try " << k << ": both refused";
    // The bake that ran (a bakes version 1, b version 0), or the later of the two.
    expectWholeSets(v, dir, refused < 0 ? -1 : refused == 0 ? 0 : 1, "try " + std::to_string(k));
    if (HasFailure()) return;
  }
}

// The pids of the children of `parent` (its threads' children lists).
std::vector<pid_t> childrenOf(pid_t parent) {
  std::vector<pid_t> out;
  std::error_code ec;
  for (const auto& t : fs::directory_iterator("/proc/" + std::to_string(parent) + "/task", ec)) {
    std::ifstream in(t.path() / "children");
    for (pid_t p; in >> p;) out.push_back(p);
  }
  return out;
}

// Two scenes slow enough to be running when the parent is signalled: a table of many
// texels (about 15 s on a 2-core machine) in 150 MB.
std::vector<std::string> slowScenes(const fs::path& root) {
  std::vector<std::string> out;
  for (int k = 0; k < 2; ++k) {
    const fs::path s = root / ("slow" + std::to_string(k) + ".toml");
    writeFile(s, "[material]\nex = " + std::to_string(100 + k) +
                     "\ney = 10\n[lut]\ndelta_res = 24\nh_res = 256\n[outputs]\ndir = \"out" +
                     std::to_string(k) + "\"\nlut = \"lut.exr\"\n");
    out.push_back(s.string());
  }
  return out;
}

// Waits until `parent` has `n` children that catch SIGTERM; returns them.
std::vector<pid_t> runningChildren(pid_t parent, size_t n) {
  for (int k = 0; k < 10000; ++k) {
    std::vector<pid_t> c = childrenOf(parent);
    if (c.size() == n) {
      for (pid_t p : c)
        if (!catchesSigterm(p)) return {};
      return c;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return {};
}

bool anyTemporary(const fs::path& dir) {
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp") != std::string::npos || n.find(".old") != std::string::npos) return true;
  }
  return false;
}

// SIGKILL of bake --jobs 2: its children get the parent-death signal (SIGTERM), stop
// their stage and exit 143 with nothing written. This test process is their subreaper,
// so that it sees how they end.
TEST(BakeFaults, JobsChildrenDieWithTheirParent) {
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  const fs::path root = testing_cli::scratchDir("faults-jobs-kill");
  const std::vector<std::string> scenes = slowScenes(root);
  const pid_t parent = spawn({"bake", "--quiet", "--jobs", "2", scenes[0], scenes[1]});
  const std::vector<pid_t> children = runningChildren(parent, 2);
  ASSERT_EQ(children.size(), 2u) << "the children did not start";
  ::kill(parent, SIGKILL);
  EXPECT_EQ(waitExit(parent), 128 + SIGKILL);
  for (pid_t c : children) EXPECT_EQ(waitExit(c), 128 + SIGTERM) << "child " << c;
  for (int k = 0; k < 2; ++k) {
    EXPECT_FALSE(fs::exists(root / ("out" + std::to_string(k)) / "lut.exr"));
    EXPECT_FALSE(anyTemporary(root / ("out" + std::to_string(k))));
  }
}

// SIGINT to the process group of bake --jobs 2, as Ctrl-C on a terminal sends it: the
// parent passes it on once, each child's stage is interrupted (its JSON line says so;
// a child sent it twice would end at once, without one), nothing is written, and the
// parent exits 130 after its children.
TEST(BakeFaults, JobsChildrenAreInterruptedWithTheirParent) {
  const fs::path root = testing_cli::scratchDir("faults-jobs-int");
  const std::vector<std::string> scenes = slowScenes(root);
  const fs::path out = root / "out.jsonl", err = root / "err.txt";
  const pid_t parent =
      spawn({"bake", "--json", "--jobs", "2", scenes[0], scenes[1]}, out, err, true);
  const std::vector<pid_t> children = runningChildren(parent, 2);
  ASSERT_EQ(children.size(), 2u) << "the children did not start";
  ::kill(-parent, SIGINT);
  EXPECT_EQ(waitExit(parent), 130) << readFile(err);
  for (pid_t c : children) EXPECT_NE(::kill(c, 0), 0) << "child " << c << " outlived the parent";
  std::istringstream lines(readFile(out));
  int n = 0;
  for (std::string line; std::getline(lines, line); ++n) {
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_FALSE(j["ok"].get<bool>()) << line;
    bool stopped = false;
    for (const auto& s : j["stages"]) stopped = stopped || s["why"] == "interrupted";
    EXPECT_TRUE(stopped) << line;
  }
  EXPECT_EQ(n, 2) << readFile(err);
  for (int k = 0; k < 2; ++k) {
    EXPECT_FALSE(fs::exists(root / ("out" + std::to_string(k)) / "lut.exr"));
    EXPECT_FALSE(anyTemporary(root / ("out" + std::to_string(k))));
  }
}

// What a SIGKILLed bake leaves (its temporaries, the links of a commit it was in) is
// removed by the next bake of the same outputs, by exact name and only when its process
// is gone; a user's file with such words in its name stays.
TEST(BakeFaults, AKilledBakesLeftoversAreRemovedByTheirNames) {
  const fs::path root = testing_cli::scratchDir("faults-leftovers");
  writeFile(root / "s.toml",
            "[normal_map.pits]\ncount = 10\nsize = 32\nsamples = 1\n[outputs]\nnormal_map = "
            "\"n.png\"\n");
  const std::string dead = "999999999";  // above pid_max: no such process
  const std::string live = std::to_string(::getpid());
  const std::vector<std::string> left = {".n.tmp" + dead + "-0.png", ".n.old" + dead + "-3.png",
                                         ".n.tmp" + live + "-0.png", "n.old notes.png",
                                         ".n.tmp.png"};
  for (const std::string& name : left) writeFile(root / "out" / name, "left");
  const auto r = testing_cli::run("bake --quiet " + shellQuote(root / "s.toml"));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> names = namesOf(filesUnder(root / "out"));
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()),
            (std::set<std::string>{".mdfbake/state.json", ".mdfbake/lock", ".mdfbake/log.json",
                                   ".n.tmp" + live + "-0.png", ".n.tmp.png", "manifest.json",
                                   "n.old notes.png", "n.png"}));
}

}  // namespace
