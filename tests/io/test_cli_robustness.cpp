// mdfbake as a process: a signal mid-write leaves the earlier file and no temporary and
// exits 128 + the signal; standard output's errors are errors; eval streams its input in
// bounded memory, reports read errors, and quotes a huge field cut short; inputs that
// cannot work (a LUT too large for memory, a degenerate camera, --metal with --f0, a LUT
// of another material) are bad input before anything is written.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "../cli/cli_harness.h"
#include "signal_harness.h"

namespace fs = std::filesystem;
using testing_cli::run;
using testing_signals::catchesSigterm;

namespace {

struct Child {
  pid_t pid = -1;
};

// Starts mdfbake with `args`, its standard streams on /dev/null.
Child spawn(const std::vector<std::string>& args) {
  return {testing_signals::spawn(args)};
}

bool hasTemporary(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) return true;
  return false;
}

// pits --size 4096 writes a normal map of 4096^2 (tens of MB): killed once its temporary
// exists, it must leave the earlier file byte-identical, no temporary, and exit 128 + sig.
TEST(Signals, AKilledWriteLeavesTheEarlierFileAndNoTemporary) {
  for (int sig : {SIGTERM, SIGHUP, SIGINT}) {
    const fs::path dir = testing_cli::scratchDir("signal-" + std::to_string(sig));
    { std::ofstream(dir / "n.exr", std::ios::binary) << "the earlier file"; }
    const Child c =
        spawn({"pits", "--size", "4096", "--exr-type", "float", "-o", (dir / "n.exr").string()});
    const auto start = std::chrono::steady_clock::now();
    bool sawTemporary = false;
    while (std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
      if ((sawTemporary = hasTemporary(dir))) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ASSERT_TRUE(sawTemporary) << "no temporary appeared";
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // mid-write
    ::kill(c.pid, sig);
    int status = 0;
    ASSERT_EQ(::waitpid(c.pid, &status, 0), c.pid);
    ASSERT_TRUE(WIFEXITED(status)) << "signal " << sig << ": killed by " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
    EXPECT_EQ(testing_cli::readFile(dir / "n.exr"), "the earlier file") << "signal " << sig;
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"n.exr"}) << "signal " << sig;
  }
}

// Work that does not poll the flag (here: eval blocked opening a FIFO nobody writes) is
// ended 3 s after the signal, with the same exit status; a second signal ends it at once.
TEST(Signals, WorkThatDoesNotStopIsEndedAfterTheGraceTime) {
  const fs::path dir = testing_cli::scratchDir("signal-grace");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  for (bool twice : {false, true}) {
    const Child c = spawn({"eval", (dir / "fifo").string()});
    ASSERT_TRUE(catchesSigterm(c.pid));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // blocked in open()
    const auto start = std::chrono::steady_clock::now();
    ::kill(c.pid, SIGTERM);
    if (twice) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      ::kill(c.pid, SIGTERM);
    }
    int status = 0;
    ASSERT_EQ(::waitpid(c.pid, &status, 0), c.pid);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(WIFEXITED(status)) << "twice " << twice << ": killed by " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 143) << "twice " << twice;
    if (twice)
      EXPECT_LT(seconds, 2.5);  // not the grace time
    else
      EXPECT_GT(seconds, 2.5);  // the grace time, not at once
  }
}

TEST(StandardOutput, AFullOrClosedStandardOutputIsAnError) {
  for (const std::string& args : {std::string("eval"), std::string("--help"),
                                  std::string("eval --help"), std::string("eval --json")}) {
    const std::string cmd =
        std::string(MDFBAKE_EXE) + " " + args + " </dev/null >/dev/full 2>/dev/null";
    std::string input = "0.1,0.05,0.2,0.1\n";
    const fs::path in = testing_cli::scratchDir("stdout-full") / "in.csv";
    std::ofstream(in) << input;
    const int raw = std::system((std::string(MDFBAKE_EXE) + " " + args + " <" + in.string() +
                                 " >/dev/full 2>" + in.string() + ".err")
                                    .c_str());
    ASSERT_TRUE(WIFEXITED(raw)) << args;
    EXPECT_EQ(WEXITSTATUS(raw), 1) << args;
    EXPECT_NE(testing_cli::readFile(in.string() + ".err").find("standard output"),
              std::string::npos)
        << args;
  }
  const auto ok = run("eval", "0.1,0.05,0.2,0.1\n");
  EXPECT_EQ(ok.status, 0);
}

TEST(EvalInput, ADirectoryIsBadInputAndAReadErrorIsAFailure) {
  const fs::path dir = testing_cli::scratchDir("eval-dir");
  auto r = run("eval " + dir.string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("directory"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
  // A directory on standard input.
  const int raw = std::system(
      (std::string(MDFBAKE_EXE) + " eval <" + dir.string() + " >/dev/null 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(raw), 2);
  // Reading /proc/self/mem from offset 0 fails with EIO: an error, not the end of input.
  r = run("eval /proc/self/mem");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("cannot read"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST(EvalInput, AHugeFieldIsQuotedCutShort) {
  const std::string big(100000, '7');
  auto r = run("eval", "0.1,0.05,0.2,0.1\n0.1," + big + "x,0.2,0.1\n");
  EXPECT_EQ(r.status, 2);
  EXPECT_LT(r.err.size(), 1000u) << r.err.substr(0, 200);
  EXPECT_NE(r.err.find("<stdin>:2: field 2 '" + std::string(60, '7') + "...' (100001 characters)"),
            std::string::npos)
      << r.err.substr(0, 300);
  EXPECT_EQ(r.out, "");
  // A line of more than 1 MiB stops the reading (an endless one, as from /dev/zero, too).
  r = run("eval", "0.1," + std::string(10 << 20, '7') + ",0.2,0.1\n");
  EXPECT_EQ(r.status, 2);
  EXPECT_LT(r.err.size(), 1000u) << r.err.substr(0, 200);
  EXPECT_NE(r.err.find("<stdin>:1: longer than 1048576 bytes"), std::string::npos)
      << r.err.substr(0, 300);
  r = run("eval /dev/zero");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/dev/zero:1: longer than"), std::string::npos) << r.err.substr(0, 300);
}

// Peak resident memory of `eval` on n lines, in KiB.
long evalPeakKiB(const fs::path& dir, long n) {
  const fs::path in = dir / ("in-" + std::to_string(n) + ".csv");
  {
    std::ofstream f(in);
    for (long k = 0; k < n; ++k) f << "0.1," << double(k % 1000) * 1e-4 << ",0.2,0.1\n";
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(in.c_str(), O_RDONLY);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(fd, 0);
    ::dup2(null, 1);
    // Under AddressSanitizer freed blocks wait in a quarantine (256 MB) before reuse, so
    // the peak would grow with what was ever allocated, not with what is live.
    const char* asan = std::getenv("ASAN_OPTIONS");
    const std::string options = std::string(asan ? asan : "") + ":quarantine_size_mb=0";
    ::setenv("ASAN_OPTIONS", options.c_str(), 1);
    ::execl(MDFBAKE_EXE, MDFBAKE_EXE, "eval", "--json", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  rusage usage{};
  ::wait4(pid, &status, 0, &usage);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << n << " lines";
  return usage.ru_maxrss;
}

TEST(EvalInput, MemoryDoesNotGrowWithTheInput) {
  const fs::path dir = testing_cli::scratchDir("eval-memory");
  const long small = evalPeakKiB(dir, 20000), large = evalPeakKiB(dir, 1000000);
  // 178 bytes a line would be 170 MB more for the large input; allow 16 MB of noise.
  EXPECT_LT(large - small, 16 * 1024)
      << small << " KiB for 20000 lines, " << large << " KiB for 1e6";
}

TEST(EvalInput, ValuesAreTheSameStreamedThroughTheSpoolFile) {
  // More than the 1 MiB kept in memory: the values go through the spool file.
  std::string input;
  for (int k = 0; k < 60000; ++k)
    input += "0.1," + std::to_string((k % 1000) * 1e-4) + ",0.2,0.1\n";
  const auto a = run("eval", input);
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_EQ(std::count(a.out.begin(), a.out.end(), '\n'), 60000);
  const fs::path dir = testing_cli::scratchDir("eval-spool");
  const auto b = run("eval --json -o " + (dir / "v.txt").string(), input);
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(testing_cli::readFile(dir / "v.txt"), a.out);
  std::string joined = a.out;
  std::replace(joined.begin(), joined.end(), '\n', ',');
  joined.pop_back();
  EXPECT_NE(b.out.find("\"values\":[" + joined + "]}"), std::string::npos);
  EXPECT_NE(b.out.find("\"count\":60000"), std::string::npos);
}

// lut's memory estimate (scene::ResolvedLut::bytes) is checked before anything is
// allocated: --delta-res 1 --h-res 32768 needs tens of GiB (the table and the disk points
// and unit vectors of its one tile) and is refused with the estimate and the limit.
TEST(Inputs, ALutTooLargeForTheMachineIsRefusedBeforeAllocating) {
  const double physical = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE));
  if (physical > 90.0 * (1 << 30)) GTEST_SKIP() << "this machine would have room for it";
  const fs::path dir = testing_cli::scratchDir("lut-memory");
  const auto r = run("lut --delta-res 1 --h-res 32768 -o " + (dir / "l.exr").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--delta-res 1 --h-res 32768: needs about"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("more than half of this machine's"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "l.exr"));
}

// The estimate against the measured peak of a table whose one tile dominates, as in the
// refused one: not below it, and not more than twice it.
TEST(Inputs, TheLutMemoryEstimateCoversTheMeasuredPeak) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's shadow and quarantine are not the program's memory";
#endif
  const fs::path dir = testing_cli::scratchDir("lut-peak");
  long peakKiB[2] = {0, 0};
  const int hRes[2] = {8, 4096};
  for (int k = 0; k < 2; ++k) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      const int null = ::open("/dev/null", O_RDWR);
      ::dup2(null, 1);
      ::dup2(null, 2);
      const std::string h = std::to_string(hRes[k]), out = (dir / "l.exr").string();
      ::execl(MDFBAKE_EXE, MDFBAKE_EXE, "lut", "--delta-res", "1", "--h-res", h.c_str(), "-o",
              out.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    int status = 0;
    rusage usage{};
    ::wait4(pid, &status, 0, &usage);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << hRes[k];
    peakKiB[k] = usage.ru_maxrss;
  }
  // The program's own memory (libraries, threads, and the image module loaded to write
  // the file, adapters/oiio/src/oiio_backend.h) is the peak of the tiny table; the large one
  // peaks while it tabulates, before that module is loaded.
  const double measured = double(peakKiB[1] - peakKiB[0]) * 1024;
  const double estimate = 4096.0 * 4096 * (4 + 40);  // scene::resolveLut's bytes
  EXPECT_GE(estimate, measured) << peakKiB[0] << " KiB, " << peakKiB[1] << " KiB";
  EXPECT_LE(estimate, 2 * measured) << peakKiB[0] << " KiB, " << peakKiB[1] << " KiB";
}

// A camera that cannot see: position = target, or up along the view, is bad input naming
// the keys, before anything is drawn.
TEST(Inputs, ADegenerateCameraIsRefusedNamingTheKeys) {
  const fs::path dir = testing_cli::scratchDir("camera");
  const struct {
    std::string camera, keys;
  } cases[] = {{"position = [1, 2, 3]\ntarget = [1, 2, 3]\n", "camera.position = camera.target"},
               {"position = [0, 5, 0]\n", "camera.up = [0, 1, 0] is parallel"},
               {"position = [0, 0, 3]\nup = [0, 0, -1]\n", "camera.up = [0, 0, -1] is parallel"},
               {"up = [0, 0, 0]\n", "camera.up = [0, 0, 0]"}};
  for (const auto& c : cases) {
    std::ofstream(dir / "s.toml") << "[camera]\n" << c.camera;
    const auto r = run("preview " + (dir / "s.toml").string() + " --size 16 --frames 0 -o " +
                       (dir / "p.png").string());
    EXPECT_EQ(r.status, 2) << c.camera << r.err;
    EXPECT_NE(r.err.find(c.keys), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("s.toml:1:"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "p.png"));
  }
}

// --metal and --f0 both set F0: giving both is bad input naming both.
TEST(Inputs, MetalWithF0IsRefused) {
  const fs::path dir = testing_cli::scratchDir("metal-f0");
  for (const std::string sub : {"preview", "reference"}) {
    const auto r = run(sub + " --metal gold --f0 0.5 --size 16 -o " + (dir / "x.exr").string());
    EXPECT_EQ(r.status, 2) << sub << ": " << r.err;
    EXPECT_NE(r.err.find("--metal gold and --f0 0.5: both set F0"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x.exr"));
  }
  const auto eval = run("eval --brdf --metal gold --f0 0.5", "0,0,1,0,0,1,0,0,1\n");
  EXPECT_EQ(eval.status, 2) << eval.err;
}

// A scene that reads an mdf table (lut.mdf_file) is checked against its header: a table
// baked for another lobe or variant is bad input naming both materials.
TEST(Inputs, ALutBakedForAnotherMaterialIsRefused) {
  const fs::path dir = testing_cli::scratchDir("lut-material");
  const auto baked =
      run("lut --ex 100 --ey 10 --delta-res 2 --h-res 8 -o " + (dir / "l.exr").string());
  ASSERT_EQ(baked.status, 0) << baked.err;
  const auto scene = [&](const std::string& material) {
    std::ofstream(dir / "s.toml") << "[render]\ntechniques = [\"lut-mdf\"]\n[material]\n"
                                  << material << "[lut]\nmdf_file = \"l.exr\"\n";
    return run("preview " + (dir / "s.toml").string() + " --size 16 --frames 0 -o " +
               (dir / "p.png").string());
  };
  const auto other = scene("ex = 50\ney = 10\n");
  EXPECT_EQ(other.status, 2) << other.err;
  EXPECT_NE(other.err.find("baked for variant mdf, ex 100, ey 10"), std::string::npos) << other.err;
  EXPECT_NE(other.err.find("the scene's material is variant mdf, ex 50, ey 10"), std::string::npos)
      << other.err;
  EXPECT_FALSE(fs::exists(dir / "p.png"));
  // Variations of other lobes cannot share the one table.
  const auto varied = scene(
      "ex = 100\ney = 10\n[[variation]]\nex = 100\ney = 10\n[[variation]]\nex = 50\ney = 10\n");
  EXPECT_EQ(varied.status, 2) << varied.err;
  EXPECT_NE(varied.err.find("[[variation]] tables ask for other lobes"), std::string::npos)
      << varied.err;
  EXPECT_FALSE(fs::exists(dir / "p.png"));
  const auto same = scene("ex = 100\ney = 10\n");
  EXPECT_EQ(same.status, 0) << same.err;
  EXPECT_TRUE(fs::exists(dir / "p.png"));
}

}  // namespace
