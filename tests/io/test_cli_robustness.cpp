// mdfbake as a process: a signal mid-write leaves the earlier file and no temporary and
// exits 128 + the signal; standard output's errors are errors; eval streams its input in
// bounded memory, reports read errors, and quotes a huge field cut short.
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

namespace fs = std::filesystem;
using testing_cli::run;

namespace {

struct Child {
  pid_t pid = -1;
};

// Starts mdfbake with `args`, its standard streams on /dev/null.
Child spawn(const std::vector<std::string>& args) {
  Child c;
  c.pid = ::fork();
  if (c.pid == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 0);
    ::dup2(null, 1);
    ::dup2(null, 2);
    std::vector<char*> argv{const_cast<char*>(MDFBAKE_EXE)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(MDFBAKE_EXE, argv.data());
    ::_exit(127);
  }
  return c;
}

// Waits until the child catches SIGTERM (its handler is installed: SigCgt in /proc).
bool catchesSigterm(pid_t pid) {
  for (int k = 0; k < 20000; ++k) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(in, line);)
      if (line.rfind("SigCgt:", 0) == 0 &&
          (std::stoull(line.substr(7), nullptr, 16) >> (SIGTERM - 1)) & 1)
        return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return false;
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

}  // namespace
