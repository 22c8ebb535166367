// Runs the built mdfbake as a user would and captures what it prints.
#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace testing_cli {

struct Result {
  int status = -1;  // exit status
  std::string out, err;
};

inline std::string readFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes `text` to `p`, creating its directories.
inline void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// Every regular file under `dir` (hidden ones included: a temporary is one), by its path
// relative to `dir`, with its bytes.
inline std::map<std::string, std::string> filesUnder(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out[e.path().lexically_relative(dir).string()] = readFile(e.path());
  return out;
}

// `p` as one shell word (single quotes, a quote inside escaped).
inline std::string shellQuote(const std::filesystem::path& p) {
  std::string s = "'";
  for (char c : p.string()) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return s + "'";
}

// Runs `mdfbake <args>` through the shell (args are shell words), feeding `input` on stdin.
inline Result run(const std::string& args, const std::string& input = "") {
  static int counter = 0;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("mdfbake-cli-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto in = dir / ("in" + std::to_string(counter));
  const auto out = dir / ("out" + std::to_string(counter));
  const auto err = dir / ("err" + std::to_string(counter));
  ++counter;
  std::ofstream(in) << input;
  const std::string cmd = std::string(MDFBAKE_EXE) + " " + args + " <" + in.string() + " >" +
                          out.string() + " 2>" + err.string();
  const int raw = std::system(cmd.c_str());
  Result r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = readFile(out);
  r.err = readFile(err);
  return r;
}

// A fresh empty directory for one test.
inline std::filesystem::path scratchDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("mdfbake-test-" + std::to_string(::getpid()) + "-" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace testing_cli
