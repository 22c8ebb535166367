// For tests that signal a running mdfbake: starting it without a shell (its pid is
// mdfbake's), and waiting until its handlers are installed, so that a signal is the
// program's to handle, not the default action's.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/types.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace testing_signals {

// Waits (up to 20 s) until `pid` catches SIGTERM (SigCgt in /proc/PID/status); mdfbake
// installs its SIGINT, SIGTERM and SIGHUP handlers together.
inline bool catchesSigterm(pid_t pid) {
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

// Starts mdfbake with `args` (no shell: the pid is mdfbake's); standard output to `out`
// and standard error to `err` when given, else /dev/null. With `group`, it leads a process
// group of its own, as a shell's foreground job does.
inline pid_t spawn(const std::vector<std::string>& args, const std::filesystem::path& out = {},
                   const std::filesystem::path& err = {}, bool group = false) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (group) ::setpgid(0, 0);
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 0);
    const int o = out.empty() ? null : ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = err.empty() ? null : ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    std::vector<char*> argv{const_cast<char*>(MDFBAKE_EXE)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(MDFBAKE_EXE, argv.data());
    ::_exit(127);
  }
  return pid;
}

}  // namespace testing_signals
