#include "bake/stage.h"

#include <fmt/format.h>
#include <unistd.h>

#include "files/atomic_file.h"
#include "scene/params.h"

namespace bake {

namespace {
class NoProgress final : public Progress {
 public:
  void step(std::string_view) override {}
  bool update(double) override { return true; }
  void note(std::string_view) override {}
};
}  // namespace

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

bool isInputError(const std::exception& e) {
  // InputError covers scene::SceneError and render::MeshFileError.
  return dynamic_cast<const InputError*>(&e) || dynamic_cast<const scene::ParamError*>(&e);
}

bool isInputError(const std::exception_ptr& e) {
  if (!e) return false;
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return isInputError(x);
  } catch (...) {
    return false;
  }
}

Progress& Progress::none() {
  static NoProgress p;
  return p;
}

}  // namespace bake
