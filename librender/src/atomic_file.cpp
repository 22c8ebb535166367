#include "render/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace render {

namespace fs = std::filesystem;

namespace {

std::atomic<bool (*)()> gInterruptCheck{nullptr};

fs::path temporaryBeside(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  fs::path tmp = path;
  tmp.replace_filename("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) + "-" +
                       std::to_string(counter++) + path.extension().string());
  return tmp;
}

}  // namespace

void writeAtomically(const fs::path& path, const std::function<void(const fs::path&)>& write) {
  const fs::path tmp = temporaryBeside(path);
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
  try {
    write(tmp);
    if (auto check = gInterruptCheck.load(); check && check())
      throw std::runtime_error(path.string() + ": interrupted; the previous file is kept");
    fs::rename(tmp, path);
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void setInterruptCheck(bool (*check)()) { gInterruptCheck.store(check); }

void writeTextAtomically(const fs::path& path, const std::string& text) {
  writeAtomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  });
}

void checkWritable(const fs::path& path) {
  std::error_code ec;
  // Missing directories are created when writing; the nearest existing one must be a
  // writable directory.
  fs::path dir = fs::absolute(path, ec).parent_path();
  while (!dir.empty() && !fs::exists(dir, ec) && dir != dir.parent_path()) dir = dir.parent_path();
  if (!fs::is_directory(dir, ec))
    throw std::runtime_error(path.string() + ": " + dir.string() + " is not a directory");
  if (path.filename().empty() || fs::is_directory(path, ec))
    throw std::runtime_error(path.string() + ": is a directory");
  if (::access(dir.c_str(), W_OK) != 0)
    throw std::runtime_error(path.string() + ": directory " + dir.string() + " is not writable");
}

}  // namespace render
