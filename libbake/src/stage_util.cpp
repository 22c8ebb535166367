#include "stage_util.h"

#include <fmt/format.h>
#include <unistd.h>

#include "render/atomic_file.h"

namespace bake {

std::string num(double v) {
  return fmt::format("{}", v);
}

void checkMemory(const std::string& what, double bytes) {
  const double physical = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE));
  if (bytes > 0.5 * physical)
    throw InputError(
        fmt::format("{}: needs about {:.1f} GiB, more than half of this machine's {:.1f} GiB", what,
                    bytes / (1 << 30), physical / (1 << 30)));
}

void checkOutputPath(const std::string& what, const fs::path& path) {
  try {
    render::checkWritable(path);
  } catch (const std::runtime_error& e) {
    throw InputError(what + " " + e.what());
  }
}

std::string sceneLabel(const Scene& s) {
  const fs::path p(s.name);
  return p.has_extension() ? p.filename().string() : s.name;
}

void advance(Progress& progress, double fraction) {
  if (!progress.update(fraction)) throw Interrupted();
}

}  // namespace bake
