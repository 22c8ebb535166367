// The command line as a build pipeline sees it: the summary line that ends every bake, the
// "mdfbake <command>:" prefix on every line of standard error, on a pipe and on a
// pseudo-terminal, and the conventions of the command word (help, --version, unknown).
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "cli_harness.h"

namespace fs = std::filesystem;
using testing_cli::run;

namespace {

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

// A LUT and a tiny GL preview: two stages, the second with the GL's note.
const char* kScene = R"([material]
ex = 100
ey = 10
[[light]]
intensity = 2
[lut]
delta_res = 4
h_res = 8
[preview]
size = 32
techniques = "gouraud"
[outputs]
dir = "out"
lut = "lut.exr"
preview = "p.png"
)";

// The lines of `text`, split at '\n' and at '\r' (a progress bar's redraws), the terminal's
// clear-to-end-of-line removed; empty ones left out.
std::vector<std::string> lines(std::string text) {
  text = std::regex_replace(text, std::regex("\x1b\\[K"), "");
  std::vector<std::string> out;
  std::string line;
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      if (!line.empty()) out.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) out.push_back(line);
  return out;
}

void expectPrefixed(const std::string& err, const std::string& prefix) {
  for (const std::string& l : lines(err)) EXPECT_EQ(l.rfind(prefix, 0), 0u) << l << "\n" << err;
}

// Runs mdfbake with standard output and error on a pseudo-terminal; what it printed, with
// its exit status.
testing_cli::Result runOnTerminal(const std::vector<std::string>& args, const fs::path& dir) {
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  if (pid == 0) {
    if (::chdir(dir.c_str()) != 0) ::_exit(127);
    std::vector<char*> argv{const_cast<char*>(MDFBAKE_EXE)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(MDFBAKE_EXE, argv.data());
    ::_exit(127);
  }
  testing_cli::Result r;
  if (pid < 0) return r;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n > 0) {
      r.err.append(buf, size_t(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;  // EIO once the child closed the terminal
    }
  }
  ::close(master);
  int st = 0;
  ::waitpid(pid, &st, 0);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST(CliSummary, EveryBakeEndsWithOneSummaryLineOffATerminal) {
  const auto dir = testing_cli::scratchDir("summary-pipe");
  write(dir / "s.toml", kScene);
  const std::string scene = (dir / "s.toml").string();
  const auto first = run("bake " + scene);
  ASSERT_EQ(first.status, 0) << first.err;
  const auto l = lines(first.err);
  ASSERT_EQ(l.size(), 1u) << first.err;  // the summary alone: no progress off a terminal
  const std::string prefix = "mdfbake bake: " + scene + ": ";
  ASSERT_EQ(l.back().rfind(prefix, 0), 0u) << l.back();
  EXPECT_TRUE(
      std::regex_match(l.back().substr(prefix.size()),
                       std::regex("2 stages ran, 0 up to date, 0 failed, [0-9]+\\.[0-9] s")))
      << l.back();

  const auto again = run("bake " + scene);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(again.err, prefix + "no work to do\n");

  const auto quiet = run("bake -q " + scene);
  EXPECT_EQ(quiet.status, 0);
  EXPECT_EQ(quiet.err, "");
  const auto quietLong = run("bake --quiet --force " + scene);
  EXPECT_EQ(quietLong.status, 0);
  EXPECT_EQ(quietLong.err, "");

  // --progress: a line per stage, the GL's note among them, every one prefixed.
  write(dir / "s.toml", "title = \"changed\"\n" + std::string(kScene));
  const auto shown = run("bake --progress --force " + scene);
  ASSERT_EQ(shown.status, 0) << shown.err;
  expectPrefixed(shown.err, prefix);
  EXPECT_TRUE(std::regex_search(shown.err, std::regex("\\.toml: preview: (egl|osmesa): ")))
      << shown.err;
  EXPECT_NE(lines(shown.err).back().find("2 stages ran, 0 up to date, 0 failed"), std::string::npos)
      << shown.err;
}

TEST(CliSummary, AFailedStageIsCountedInTheSummary) {
  const auto dir = testing_cli::scratchDir("summary-fail");
  // The preview reads the baked LUT, which is over the image limit: the LUT's stage runs,
  // the preview's fails.
  write(dir / "s.toml", std::regex_replace(kScene, std::regex("\"gouraud\""), "\"lut-mdf\""));
  ::setenv("MDFBAKE_MAX_IMAGE_PIXELS", "10", 1);
  const auto r = run("bake " + (dir / "s.toml").string());
  ::unsetenv("MDFBAKE_MAX_IMAGE_PIXELS");
  EXPECT_EQ(r.status, 2) << r.err;
  expectPrefixed(r.err, "mdfbake bake: ");
  EXPECT_NE(r.err.find("stage preview failed"), std::string::npos) << r.err;
  EXPECT_NE(lines(r.err).back().find("s.toml: 1 stage ran, 0 up to date, 1 failed, "),
            std::string::npos)
      << r.err;
}

TEST(CliSummary, OnATerminalTheBarRedrawsCleanlyAndEveryLineIsPrefixed) {
  const auto dir = testing_cli::scratchDir("summary-pty");
  write(dir / "s.toml", kScene);
  const auto r = runOnTerminal({"bake", "s.toml"}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  expectPrefixed(r.err, "mdfbake bake: s.toml: ");
  const auto l = lines(r.err);
  ASSERT_FALSE(l.empty());
  EXPECT_NE(l.back().find("2 stages ran, 0 up to date, 0 failed, "), std::string::npos) << r.err;
  // Every redraw of a bar ends by clearing the rest of the line.
  const std::regex bar("\r[^\r\n]* s left(\x1b\\[K)?");
  int bars = 0;
  for (auto it = std::sregex_iterator(r.err.begin(), r.err.end(), bar);
       it != std::sregex_iterator(); ++it, ++bars)
    EXPECT_TRUE((*it)[1].matched) << "a redraw without \\033[K: " << it->str();
  EXPECT_GT(bars, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("preview: (egl|osmesa): "))) << r.err;

  const auto again = runOnTerminal({"bake", "s.toml"}, dir);
  EXPECT_EQ(again.status, 0);
  EXPECT_NE(again.err.find("mdfbake bake: s.toml: no work to do"), std::string::npos) << again.err;
  const auto quiet = runOnTerminal({"bake", "--quiet", "--force", "s.toml"}, dir);
  EXPECT_EQ(quiet.status, 0);
  EXPECT_EQ(quiet.err, "");
}

// Under --jobs on a terminal the children draw no bars of their own: the parent draws one
// combined line "[done/total] scene: stage: step N% | ...", every redraw cleared to the
// end of the line, with the children's lines (stage ran, notes, summaries) whole above it.
TEST(CliProgress, JobsOnATerminalShareOneCombinedLine) {
  const auto dir = testing_cli::scratchDir("progress-jobs-pty");
  for (const char* d : {"a", "b"}) {
    fs::create_directories(dir / d);
    write(dir / d / "s.toml", kScene);
  }
  const auto r = runOnTerminal({"bake", "-j", "2", "a/s.toml", "b/s.toml"}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  expectPrefixed(r.err, "mdfbake bake: ");
  EXPECT_EQ(r.err.find('\x1f'), std::string::npos) << "a progress record leaked";
  EXPECT_EQ(r.err.find(" s left"), std::string::npos) << "a child drew its own bar:\n" << r.err;
  const std::regex status("\rmdfbake bake: \\[([0-2])/2\\][^\r\n\x1b]*");
  std::set<std::string> counts;
  for (auto it = std::sregex_iterator(r.err.begin(), r.err.end(), status);
       it != std::sregex_iterator(); ++it) {
    counts.insert((*it)[1]);
    const size_t end = size_t(it->position() + it->length());
    EXPECT_EQ(r.err.compare(end, 3, "\x1b[K"), 0) << "a redraw without \\033[K: " << it->str();
    EXPECT_LT(it->length(), 81) << "wider than the terminal: " << it->str();
  }
  EXPECT_TRUE(counts.count("0") && counts.count("2")) << r.err;
  const auto l = lines(r.err);
  for (const char* scene : {"a/s.toml", "b/s.toml"}) {
    const std::string summary = std::string("mdfbake bake: ") + scene + ": 2 stages ran, 0 up to";
    EXPECT_EQ(std::count_if(l.begin(), l.end(),
                            [&](const std::string& x) { return x.rfind(summary, 0) == 0; }),
              1)
        << scene << "\n"
        << r.err;
    EXPECT_EQ(std::count_if(l.begin(), l.end(),
                            [&](const std::string& x) {
                              return x.rfind(std::string("mdfbake bake: ") + scene + ": lut ran",
                                             0) == 0;
                            }),
              1)
        << scene << "\n"
        << r.err;
  }
}

// Off a terminal the children write straight to standard error: whole lines, no records,
// no redraws, at most one line per stage (with --progress) and the summary.
TEST(CliProgress, JobsOffATerminalPrintWholeLines) {
  const auto dir = testing_cli::scratchDir("progress-jobs-pipe");
  for (const char* d : {"a", "b"}) {
    fs::create_directories(dir / d);
    write(dir / d / "s.toml", kScene);
  }
  const std::string a = (dir / "a" / "s.toml").string(), b = (dir / "b" / "s.toml").string();
  const auto r = run("bake --progress -j 2 " + a + " " + b);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\x1f'), std::string::npos) << r.err;
  expectPrefixed(r.err, "mdfbake bake: ");
  for (const std::string& scene : {a, b})
    for (const char* stage : {"lut", "preview"}) {
      const std::string ran = "mdfbake bake: " + scene + ": " + stage + " ran";
      EXPECT_EQ(r.err.find(ran), r.err.rfind(ran)) << r.err;
      EXPECT_NE(r.err.find(ran), std::string::npos) << r.err;
    }
}

// The export's writes show progress: a bar under "export: writing" on a terminal.
TEST(CliProgress, TheExportsWritesShowABar) {
  const auto dir = testing_cli::scratchDir("progress-export");
  write(dir / "s.toml",
        "[material]\nex = 100\ney = 10\n[normal_map.pits]\ncount = 20\nsize = 128\n"
        "[outputs]\nroughness_map = \"r.png\"\nexponents = \"e.exr\"\nnormal_ktx2 = "
        "\"n.ktx2\"\n");
  const auto r = runOnTerminal({"bake", "s.toml"}, dir);
  ASSERT_EQ(r.status, 0) << r.err;
  expectPrefixed(r.err, "mdfbake bake: s.toml: ");
  EXPECT_TRUE(std::regex_search(
      r.err, std::regex("\rmdfbake bake: s\\.toml: export: writing \\[[# ]+\\] +[0-9]+%")))
      << r.err;
}

TEST(CliCommands, VersionOnEverySubcommand) {
  const auto top = run("--version");
  ASSERT_EQ(top.status, 0);
  ASSERT_FALSE(top.out.empty());
  for (const char* sub :
       {"eval", "lut", "pits", "preview", "reference", "report", "export", "bake"}) {
    const auto r = run(std::string(sub) + " --version");
    EXPECT_EQ(r.status, 0) << sub << ": " << r.err;
    EXPECT_EQ(r.out, top.out) << sub;
  }
}

TEST(CliCommands, HelpAndHelpOfACommand) {
  const auto help = run("help");
  EXPECT_EQ(help.status, 0) << help.err;
  EXPECT_EQ(help.out, run("--help").out);
  const auto bake = run("help bake");
  EXPECT_EQ(bake.status, 0) << bake.err;
  EXPECT_EQ(bake.out, run("bake --help").out);
  EXPECT_NE(bake.out.find("--jobs"), std::string::npos);
  const auto bad = run("help bogus");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("unknown command 'bogus'"), std::string::npos) << bad.err;
}

TEST(CliCommands, AnUnknownCommandListsTheCommands) {
  const auto r = run("bogus");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("mdfbake: unknown command 'bogus'"), std::string::npos) << r.err;
  for (const char* sub :
       {"eval", "lut", "pits", "preview", "reference", "report", "export", "bake"})
    EXPECT_NE(r.err.find(sub), std::string::npos) << sub << " not listed: " << r.err;
  const auto none = run("");
  EXPECT_EQ(none.status, 2);
  EXPECT_NE(none.err.find("bake"), std::string::npos) << none.err;
}

TEST(CliCommands, ShortFlags) {
  const auto dir = testing_cli::scratchDir("short-flags");
  write(dir / "s.toml", kScene);
  fs::create_directories(dir / "t");
  write(dir / "t" / "t.toml", kScene);
  const auto help = run("bake --help");
  for (const char* f : {"-j,", "-q,", "-o,"})
    EXPECT_NE(help.out.find(f), std::string::npos) << f << " missing:\n" << help.out;
  // -o: the output directory of one scene; -j: scenes in parallel.
  const auto o =
      run("bake -q -o " + (dir / "elsewhere").string() + " " + (dir / "s.toml").string());
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_TRUE(fs::exists(dir / "elsewhere" / "lut.exr"));
  const auto j =
      run("bake -j 2 " + (dir / "s.toml").string() + " " + (dir / "t" / "t.toml").string());
  EXPECT_EQ(j.status, 0) << j.err;
  EXPECT_NE(j.err.find("t.toml: 2 stages ran"), std::string::npos) << j.err;
  const auto badJ = run("bake -j 0 " + (dir / "s.toml").string());
  EXPECT_EQ(badJ.status, 2);
  for (const char* sub : {"lut", "pits", "preview", "reference", "report", "export"})
    EXPECT_NE(run(std::string(sub) + " --help").out.find("-q,--quiet"), std::string::npos) << sub;
}

}  // namespace

namespace {

// Every renamed flag is refused, before anything runs, with the name that replaced it; the
// new name is one the subcommand takes.
TEST(CliRenamed, OldFlagsAreRefusedWithTheNewName) {
  struct Case {
    std::string command, args, old, now;
  };
  const Case cases[] = {
      {"preview", "--env studio", "--env", "--environment"},
      {"preview", "--env=studio", "--env", "--environment"},
      {"preview", "--env-intensity 2", "--env-intensity", "--environment-intensity"},
      {"reference", "--env-intensity 2", "--env-intensity", "--environment-intensity"},
      {"preview", "--normal-convention directx", "--normal-convention", "--convention"},
      {"preview", "--lut-res 4x8", "--lut-res", "--delta-res and --h-res"},
      {"reference", "--pits 20", "--pits", "--count"},
      {"lut", "--report --resolutions 4x8", "--resolutions", "--lut-resolutions"},
  };
  for (const Case& c : cases) {
    const auto r = run(c.command + " " + c.args + " -o /nonexistent/x.png");
    EXPECT_EQ(r.status, 2) << c.command << " " << c.args << ": " << r.err;
    EXPECT_NE(r.err.find("mdfbake " + c.command + ": " + c.old + " was "), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find(c.now), std::string::npos) << r.err;
    const std::string now = c.now.substr(0, c.now.find(' '));
    EXPECT_NE(run(c.command + " --help").out.find(now), std::string::npos)
        << c.command << " has no " << now;
  }
}

TEST(CliRenamed, TheNewNamesWork) {
  const auto dir = testing_cli::scratchDir("renamed-new");
  const auto lut = run("lut --report --json --lut-resolutions 4x8 --report-points 1000");
  EXPECT_EQ(lut.status, 0) << lut.err;
  const auto preview =
      run("preview --quiet --size 16 --techniques gouraud --environment none "
          "--environment-intensity 2 --convention directx --delta-res 4 --h-res 8 -o " +
          (dir / "p.png").string());
  EXPECT_EQ(preview.status, 0) << preview.err;
  EXPECT_TRUE(fs::exists(dir / "p.png"));
}

TEST(CliRenamed, OldRadiusKeysAreRefusedBothNamed) {
  const auto dir = testing_cli::scratchDir("renamed-radius");
  write(dir / "s.toml",
        "[normal_map.pits]\ncount = 10\nradius_min = 0.01\nradius_max = 0.03\n"
        "[outputs]\nnormal_map = \"n.png\"\n");
  const auto r = run("bake " + (dir / "s.toml").string());
  EXPECT_EQ(r.status, 2) << r.err;
  // One error a key, at its line, both naming the key to write instead.
  EXPECT_NE(r.err.find("s.toml:3: normal_map.pits.radius_min = 0.01: replaced by one key, "
                       "radius = [A, B] (here: radius = [0.01, 0.03])\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("s.toml:4: normal_map.pits.radius_max = 0.03: replaced by one key, "
                       "radius = [A, B] (here: radius = [0.01, 0.03])\n"),
            std::string::npos)
      << r.err;
  write(dir / "t.toml",
        "[normal_map.pits]\ncount = 10\nradius_max = 0.03\n[outputs]\nnormal_map = \"n.png\"\n");
  const auto one = run("bake " + (dir / "t.toml").string());
  EXPECT_EQ(one.status, 2) << one.err;
  EXPECT_NE(one.err.find("t.toml:3: normal_map.pits.radius_max = 0.03: replaced by one key"),
            std::string::npos)
      << one.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace

namespace {

// Scene and flag errors: values as the file writes them, computed numbers without binary
// noise, the names allowed, one location.
TEST(CliMessages, ValuesAsWrittenNamesAllowedAndOneLocation) {
  const auto dir = testing_cli::scratchDir("messages");
  struct Case {
    std::string file, text, says;
  };
  const Case cases[] = {
      {"q.toml", "[normal_map.pits]\ncount = \"100\"\n[outputs]\nnormal_map = \"n.png\"\n",
       "q.toml:2: normal_map.pits.count = \"100\": expected an integer"},
      {"r.toml",
       "[normal_map.pits]\nradius = [0.02, 0.03, 0.04]\n[outputs]\nnormal_map = \"n.png\"\n",
       "r.toml:2: normal_map.pits.radius = [0.02, 0.03, 0.04]: give one value, or two for a range"},
      {"t.toml", "[render]\ntechniques = [\"mdf\", \"bogus\"]\n[outputs]\npreview = \"p.png\"\n",
       "t.toml:2: render.techniques: unknown technique \"bogus\" (known: gouraud, aniso, nmap, "
       "frame, mdf, mdf-jacobian, mobius, gltf-aniso, lut-mdf, lut-warp)"},
      {"u.toml", "[preview]\ntechniques = \"mdf,bogus\"\n[outputs]\npreview = \"p.png\"\n",
       "u.toml:2: preview.techniques = \"mdf,bogus\": unknown technique 'bogus' (known: "},
  };
  for (const Case& c : cases) {
    write(dir / c.file, c.text);
    const std::string path = (dir / c.file).string();
    const auto r = run("bake " + path);
    EXPECT_EQ(r.status, 2) << c.file << ": " << r.err;
    EXPECT_NE(r.err.find("mdfbake bake: " + path.substr(0, path.size() - c.file.size()) + c.says),
              std::string::npos)
        << r.err;
    // The scene's path once a line, however it was named.
    for (const std::string& line : lines(r.err))
      EXPECT_EQ(line.find(c.file), line.rfind(c.file)) << line;
  }
  const auto pits = run("pits --radius 0.3 --stretch 3 -o " + (dir / "x.png").string());
  EXPECT_EQ(pits.status, 2);
  EXPECT_NE(pits.err.find("radius * stretch = 0.3 * 3 = 0.9; must be < 0.5"), std::string::npos)
      << pits.err;
}

}  // namespace
