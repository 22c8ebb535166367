// Bad inputs as the program meets them: an output that is one of the bake's inputs, the
// bake's own files behind a link, inputs whose contents are bad, special files where a
// scene is expected, environment knobs, signals in every command, lists and angles out of
// their domain. Each ends in exit 2 (128 + the signal for signals) with nothing written.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "../cli/cli_harness.h"
#include "oiio/image_io.h"
#include "signal_harness.h"

namespace fs = std::filesystem;
using testing_cli::readFile;
using testing_cli::run;

using testing_cli::shellQuote;
using testing_cli::writeFile;

namespace {

// A small scene of pits (32²) with `tables` and the [outputs] keys `outputs`.
std::string scene(const std::string& tables, const std::string& outputs) {
  return "[render]\nsize = 32\ntechniques = [\"mdf\"]\n[geometry]\nshape = \"plane\"\n"
         "[normal_map.pits]\ncount = 6\nradius = [0.05, 0.08]\nsize = 32\n" +
         tables + "[outputs]\ndir = \"out\"\n" + outputs;
}

// A 16x8 lat-long environment, grey but for one NaN pixel when `nan`.
void environment(const fs::path& p, bool nan) {
  render::FloatImage im;
  im.width = 16;
  im.height = 8;
  im.channels = 3;
  im.pixels.assign(16 * 8 * 3, 0.5f);
  if (nan) im.pixels[(3 * 16 + 5) * 3 + 1] = std::nanf("");
  render::writeImage(p, im);
}

}  // namespace

// An output named like any file the scene reads is refused before anything is written,
// naming both keys, whether or not a stage of this bake reads the file, and also where
// the output is a hard link to the input under another name.
TEST(InputFaults, AnOutputThatIsAnInputIsRefusedNamingBothKeys) {
  const fs::path dir = testing_cli::scratchDir("inputs-overwrite");
  ASSERT_EQ(
      run("lut --quiet --delta-res 2 --h-res 8 -o " + shellQuote(dir / "out/table.exr")).status, 0);
  const std::string table = readFile(dir / "out/table.exr");
  struct Case {
    std::string tables, outputs, expect;
  };
  const std::vector<Case> cases = {
      {"[lut]\nmdf_file = \"out/table.exr\"\n", "lut = \"table.exr\"\n", "outputs.lut names"},
      {"[lut]\nmdf_file = \"out/table.exr\"\n", "normal_map = \"table.exr\"\n",
       "outputs.normal_map names"},
      {"[environment]\nfile = \"out/table.exr\"\n", "lut = \"table.exr\"\n", "environment.file"},
  };
  for (const Case& c : cases) {
    writeFile(dir / "s.toml", scene(c.tables, c.outputs));
    const auto r = run("bake " + shellQuote(dir / "s.toml"));
    EXPECT_EQ(r.status, 2) << c.outputs << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << r.err;
    EXPECT_EQ(readFile(dir / "out/table.exr"), table) << "the input was overwritten";
    EXPECT_FALSE(fs::exists(dir / "out/manifest.json"));
  }
  // A hard link: another name, the same file.
  fs::create_hard_link(dir / "out/table.exr", dir / "out/linked.exr");
  writeFile(dir / "s.toml",
            scene("[lut]\nmdf_file = \"out/table.exr\"\n", "lut = \"linked.exr\"\n"));
  const auto r = run("bake " + shellQuote(dir / "s.toml"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("s.toml:11: lut.mdf_file names as an input"), std::string::npos) << r.err;
  EXPECT_EQ(readFile(dir / "out/table.exr"), table);
}

// The lock, state, manifest and depfile are never opened through a symbolic link (a link
// to a file outside the output directory would truncate it), nor anything but a
// regular file.
TEST(InputFaults, TheBakesOwnFilesAreNeverFollowedThroughALink) {
  const fs::path dir = testing_cli::scratchDir("inputs-links");
  writeFile(dir / "outside/precious.txt", "precious");
  writeFile(dir / "s.toml", scene("", "normal_map = \"n.png\"\n"));
  for (const std::string name : {".mdfbake/lock", ".mdfbake/state.json", "manifest.json", "s.d"}) {
    fs::remove_all(dir / "out");
    fs::create_directories(dir / "out/.mdfbake");
    fs::create_symlink(dir / "outside/precious.txt", dir / "out" / name);
    const auto r =
        run("bake --depfile " + shellQuote(dir / "out/s.d") + " " + shellQuote(dir / "s.toml"));
    EXPECT_EQ(r.status, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find("is a symbolic link, not a regular file"), std::string::npos) << r.err;
    EXPECT_EQ(readFile(dir / "outside/precious.txt"), "precious") << name;
    EXPECT_FALSE(fs::exists(dir / "out/n.png")) << name;
  }
  // The folder itself as a link to a directory outside: refused, nothing written there.
  fs::remove_all(dir / "out");
  fs::create_directories(dir / "out");
  fs::create_directories(dir / "elsewhere");
  fs::create_directory_symlink(dir / "elsewhere", dir / "out/.mdfbake");
  const auto linked = run("bake " + shellQuote(dir / "s.toml"));
  EXPECT_EQ(linked.status, 2) << linked.err;
  EXPECT_TRUE(fs::is_empty(dir / "elsewhere"));
  fs::remove_all(dir / "out");
  fs::create_directories(dir / "out/.mdfbake/lock");
  const auto r = run("bake " + shellQuote(dir / "s.toml"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("is a directory, not a regular file"), std::string::npos) << r.err;
}

// What an input holds (a bad pixel of the environment, a table baked for other exponents)
// is found before the first stage writes: the pits stage, which runs first, wrote nothing.
TEST(InputFaults, AnInputsContentsAreCheckedBeforeTheFirstWrite) {
  const fs::path dir = testing_cli::scratchDir("inputs-early");
  environment(dir / "env.exr", true);
  writeFile(dir / "s.toml", scene("[environment]\nfile = \"env.exr\"\n",
                                  "normal_map = \"n.png\"\npreview = \"p.png\"\n"));
  auto r = run("bake " + shellQuote(dir / "s.toml"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("environment.file"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out/n.png"));

  writeFile(dir / "nan.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 nan\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  writeFile(dir / "s.toml",
            "[render]\nsize = 32\ntechniques = [\"mdf\"]\n[geometry]\n"
            "mesh = \"nan.obj\"\n[normal_map.pits]\ncount = 6\nradius = [0.05, 0.08]\n"
            "size = 32\n[outputs]\ndir = \"out\"\nnormal_map = \"n.png\"\n"
            "preview = \"p.png\"\n");
  r = run("bake " + shellQuote(dir / "s.toml"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("geometry.mesh"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out/n.png"));

  ASSERT_EQ(
      run("lut --quiet --ex 50 --ey 5 --delta-res 2 --h-res 8 -o " + shellQuote(dir / "t.exr"))
          .status,
      0);
  writeFile(dir / "s.toml",
            "[render]\nsize = 32\ntechniques = [\"lut-mdf\"]\n[geometry]\n"
            "shape = \"plane\"\n[normal_map.pits]\ncount = 6\nradius = [0.05, 0.08]\n"
            "size = 32\n[lut]\nmdf_file = \"t.exr\"\n[outputs]\ndir = \"out\"\n"
            "normal_map = \"n.png\"\npreview = \"p.png\"\n");
  r = run("bake " + shellQuote(dir / "s.toml"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("s.toml:11: lut.mdf_file"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("bake the table again"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out/n.png"));
}

// A FIFO, a directory, a device and a file far larger than any scene are refused as scene
// files at once by every command that reads one (none waits for a writer).
TEST(InputFaults, SpecialFilesAsTheSceneAreRefusedWithoutBlocking) {
  const fs::path dir = testing_cli::scratchDir("inputs-special");
  ASSERT_EQ(::mkfifo((dir / "fifo.toml").c_str(), 0644), 0);
  fs::create_directories(dir / "dir.toml");
  fs::create_symlink("/dev/zero", dir / "zero.toml");
  writeFile(dir / "big.toml", std::string(2 << 20, '\0'));
  for (const std::string f : {"fifo.toml", "dir.toml", "zero.toml", "big.toml"})
    for (const std::string& cmd : {std::string("bake"), "preview -o " + shellQuote(dir / "p.png"),
                                   "reference -o " + shellQuote(dir / "r.exr")}) {
      const auto s = run(cmd + " " + shellQuote(dir / f));
      EXPECT_EQ(s.status, 2) << cmd << " " << f << ": " << s.err;
      EXPECT_NE(s.err.find("cannot read the scene file"), std::string::npos) << s.err;
    }
  EXPECT_FALSE(fs::exists(dir / "p.png"));
  EXPECT_FALSE(fs::exists(dir / "r.exr"));
  // A FIFO as geometry.mesh: refused as such, not waited on.
  ASSERT_EQ(::mkfifo((dir / "m.obj").c_str(), 0644), 0);
  writeFile(dir / "s.toml", "[render]\nsize = 16\n[geometry]\nmesh = \"m.obj\"\n");
  const auto m = run("preview -o " + shellQuote(dir / "p.png") + " " + shellQuote(dir / "s.toml"));
  EXPECT_EQ(m.status, 2) << m.err;
  EXPECT_NE(m.err.find("is not a regular file"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(dir / "p.png"));
}

// The environment's knobs are flags by another name: a value that does not parse, zero,
// a negative or an overflowing one is exit 2 naming the variable.
TEST(InputFaults, EnvironmentKnobsAreParsedLikeFlags) {
  const fs::path dir = testing_cli::scratchDir("inputs-knobs");
  for (const std::string v : {"MDFBAKE_MAX_IMAGE_PIXELS=garbage", "MDFBAKE_MAX_IMAGE_PIXELS=0",
                              "MDFBAKE_MAX_IMAGE_PIXELS=-1", "MDFBAKE_MAX_IMAGE_PIXELS=1e99",
                              "MDFBAKE_MAX_IMAGE_PIXELS=99999999999999999999",
                              "MDFBAKE_MAX_IMAGE_CHANNELS=0", "MDFBAKE_MAX_MESH_BYTES=12k"}) {
    const std::string name = v.substr(0, v.find('=')), value = v.substr(v.find('=') + 1);
    ::setenv(name.c_str(), value.c_str(), 1);
    const auto r = run("lut --quiet -o " + shellQuote(dir / "t.exr"));
    ::unsetenv(name.c_str());
    EXPECT_EQ(r.status, 2) << v << ": " << r.err;
    EXPECT_NE(r.err.find("environment variable " + name), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "t.exr")) << v;
  }
  ::setenv("MDFBAKE_MAX_IMAGE_PIXELS", "4096x4096", 1);
  const auto ok = run("lut --quiet -o " + shellQuote(dir / "t.exr"));
  ::unsetenv("MDFBAKE_MAX_IMAGE_PIXELS");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

// SIGTERM and SIGHUP end preview and report with 128 + the signal, and the report's
// reference cache gets nothing new from an interrupted report.
TEST(InputFaults, SigtermAndSighupGiveTheirStatusInPreviewAndReport) {
  const fs::path dir = testing_cli::scratchDir("inputs-signals");
  for (const int sig : {SIGTERM, SIGHUP})
    for (const std::string cmd : {"preview", "report"}) {
      const fs::path out = dir / (cmd + std::to_string(sig));
      std::vector<std::string> args = {cmd, "--quiet", "--size", "64"};
      if (cmd == "preview")
        args.insert(args.end(), {"--frames", "100000", "-o", (out / "p.png").string()});
      if (cmd == "report") args.insert(args.end(), {"--spp", "1048576", "-o", out.string()});
      fs::create_directories(out);
      const pid_t pid = testing_signals::spawn(args);
      ASSERT_TRUE(testing_signals::catchesSigterm(pid)) << cmd;
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      ::kill(pid, sig);
      int raw = 0;
      ASSERT_EQ(::waitpid(pid, &raw, 0), pid);
      ASSERT_TRUE(WIFEXITED(raw)) << cmd;
      EXPECT_EQ(WEXITSTATUS(raw), 128 + sig) << cmd << " " << sig;
      std::string wrote;  // files; an empty folder made up front holds nothing
      for (const auto& e : fs::recursive_directory_iterator(out))
        if (!e.is_directory()) wrote += " " + e.path().string();
      EXPECT_EQ(wrote, "") << cmd << " " << sig;
    }
}

// A comma list with an empty item, and an angle no direction has, are refused as such.
TEST(InputFaults, EmptyListItemsAndAbsurdAnglesAreRefused) {
  const fs::path dir = testing_cli::scratchDir("inputs-text");
  for (const std::string b : {"1,,2", "1,2,", ",1"}) {
    const auto r = run("report --budgets " + b + " -o " + shellQuote(dir / "r"));
    EXPECT_EQ(r.status, 2) << b << ": " << r.err;
    EXPECT_NE(r.err.find("an empty item"), std::string::npos) << r.err;
  }
  const auto a = run("pits --angle 1e308 -o " + shellQuote(dir / "p.png"));
  EXPECT_EQ(a.status, 2) << a.err;
  EXPECT_NE(a.err.find("an angle must be in [-3600, 3600] degrees"), std::string::npos) << a.err;
  EXPECT_FALSE(fs::exists(dir / "p.png"));
  EXPECT_FALSE(fs::exists(dir / "r"));
}

// A file named like a temporary of the output whose digits are no pid (too many) is left
// alone by the clean-up of a killed bake's temporaries, and the bake goes on.
TEST(InputFaults, ATemporaryNameWithoutAPidIsLeftAlone) {
  const fs::path dir = testing_cli::scratchDir("inputs-tmpname");
  writeFile(dir / "s.toml", scene("", "normal_map = \"n.png\"\n"));
  const fs::path odd = dir / "out/.n.tmp99999999999999999999-1.png";
  writeFile(odd, "not ours");
  const auto r = run("bake --quiet " + shellQuote(dir / "s.toml"));
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out/n.png"));
  EXPECT_EQ(readFile(odd), "not ours");
}

// A reference the user names that is missing, a FIFO or truncated is bad input; one of
// other parameters is traced anew (its own test in tests/stages).
TEST(InputFaults, AGivenReferenceThatCannotBeReadIsBadInput) {
  const fs::path dir = testing_cli::scratchDir("inputs-reference");
  ASSERT_EQ(run("reference --quiet --size 16 --spp 1 -o " + shellQuote(dir / "r.exr")).status, 0);
  const std::string bytes = readFile(dir / "r.exr");
  writeFile(dir / "cut.exr", bytes.substr(0, bytes.size() / 2));
  fs::copy_file(dir / "r.variance.exr", dir / "cut.variance.exr");
  ASSERT_EQ(::mkfifo((dir / "fifo.exr").c_str(), 0644), 0);
  for (const std::string given : {"missing.exr", "fifo.exr", "cut.exr"}) {
    const auto r = run("report --quiet --size 16 --spp 1 --reference " + shellQuote(dir / given) +
                       " -o " + shellQuote(dir / "report"));
    EXPECT_EQ(r.status, 2) << given << ": " << r.err;
    EXPECT_NE(r.err.find("--reference"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "report/report.md")) << given;
  }
}

// A report interrupted after its reference was traced leaves no reference behind: the
// references go into place with the report's files, or not at all.
TEST(InputFaults, AnInterruptedReportAddsNothingToItsReferenceCache) {
  const fs::path dir = testing_cli::scratchDir("inputs-report-cache");
  const pid_t pid = testing_signals::spawn({"report", "--quiet", "--size", "32", "--spp", "2",
                                            "--frames", "100000", "-o", dir.string()});
  // The traced reference's temporary, ".reference-<hash>.tmp<pid>-<n>.exr", marks the end of
  // the trace; the frames of the rows take far longer.
  bool traced = false;
  for (int k = 0; k < 60000 && !traced; ++k) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().filename().string().rfind(".reference-", 0) == 0) traced = true;
    if (!traced) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(traced) << "no reference was traced";
  ::kill(pid, SIGTERM);
  int raw = 0;
  ASSERT_EQ(::waitpid(pid, &raw, 0), pid);
  ASSERT_TRUE(WIFEXITED(raw));
  EXPECT_EQ(WEXITSTATUS(raw), 128 + SIGTERM);
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_TRUE(e.is_directory()) << e.path() << " left by an interrupted report";
}

// Tables whose memory the machine does not have are refused up front, with the estimate,
// by every command that bakes them; a side over the layout's limit is refused as such.
TEST(InputFaults, LutResolutionsAreCheckedAgainstMemoryInEveryCommand) {
  const fs::path dir = testing_cli::scratchDir("inputs-lut-memory");
  for (const std::string& cmd :
       {"preview --delta-res 512 --h-res 1024 -o " + shellQuote(dir / "p.png"),
        "report --lut-resolutions 512x1024 -o " + shellQuote(dir / "r")}) {
    const auto r = run(cmd);
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("pixels a side; at most 32768"), std::string::npos) << r.err;
  }
  // 32 x 1024: 32768 a side, allowed by the layout, about 32 GiB with the GL's copies.
  for (const std::string& cmd :
       {"preview --delta-res 32 --h-res 1024 -o " + shellQuote(dir / "p.png"),
        "report --lut-resolutions 32x1024 -o " + shellQuote(dir / "r")}) {
    const auto r = run(cmd);
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("needs about"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "p.png"));
  EXPECT_FALSE(fs::exists(dir / "r/report.md"));
}

// Maps a GL cannot hold (a real 1 x 65536 map, over llvmpipe's 16384) and headers of
// maps no machine can hold are input errors naming the file.
TEST(InputFaults, MapsOverTheLimitsAreInputErrorsNamingTheFile) {
  const fs::path dir = testing_cli::scratchDir("inputs-map-limits");
  render::FloatImage thin;
  thin.width = 1;
  thin.height = 65536;
  thin.channels = 3;
  thin.pixels.assign(65536 * 3, 0.5f);
  render::writeImage(dir / "thin.png", thin);
  // A PNG signature and an IHDR chunk of 100000 x 100000 (its CRC included), nothing more.
  const unsigned char bomb[] = {0x89, 'P',  'N', 'G', '\r', '\n', 0x1a, '\n', 0,    0,    0,
                                13,   'I',  'H', 'D', 'R',  0,    1,    0x86, 0xa0, 0,    1,
                                0x86, 0xa0, 8,   2,   0,    0,    0,    0x27, 0x30, 0x9c, 0x9f};
  writeFile(dir / "bomb.png", std::string(reinterpret_cast<const char*>(bomb), sizeof bomb));
  for (const std::string map : {"thin.png", "bomb.png"}) {
    const auto r = run("preview --size 16 --techniques nmap --normal-map " + shellQuote(dir / map) +
                       " -o " + shellQuote(dir / "p.png"));
    EXPECT_EQ(r.status, 2) << map << ": " << r.err;
    EXPECT_NE(r.err.find(map), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "p.png"));
  }
}
