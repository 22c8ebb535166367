// oiio_backend.h's table, loaded on the first call from the module mdfbake-oiio.so,
// found beside the program (the build tree) or in its installed place (MDF_MODULE_DIR,
// relative to the program's directory).
#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "oiio_backend.h"

#ifndef MDF_MODULE_DIR
#define MDF_MODULE_DIR "../lib/mdfbake"
#endif

namespace render::oiio {

namespace {

std::filesystem::path programDirectory() {
  std::vector<char> buf(PATH_MAX + 1);
  const ssize_t n = ::readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return {};
  return std::filesystem::path(std::string(buf.data(), size_t(n))).parent_path();
}

const Backend* load() {
  const std::filesystem::path dir = programDirectory();
  std::string tried;
  for (const std::filesystem::path& p :
       {dir / "mdfbake-oiio.so", (dir / MDF_MODULE_DIR / "mdfbake-oiio.so").lexically_normal()}) {
    std::error_code ec;
    if (!std::filesystem::exists(p, ec)) {
      tried += (tried.empty() ? "" : ", ") + p.string();
      continue;
    }
    // RTLD_NOW: a symbol the program lacks is an error here, not at some later call.
    void* module = ::dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!module)
      throw std::runtime_error(std::string("cannot load the image module: ") + ::dlerror());
    using Entry = const Backend* (*)();
    auto entry = reinterpret_cast<Entry>(::dlsym(module, "mdfbake_oiio_backend"));
    if (!entry) throw std::runtime_error(p.string() + ": not mdfbake's image module");
    const Backend* table = entry();
    if (!table || table->abi != kAbi)
      throw std::runtime_error(p.string() + ": an image module of another mdfbake build");
    return table;
  }
  throw std::runtime_error("cannot find mdfbake's image module (OpenImageIO); looked for " + tried);
}

}  // namespace

const Backend& backend() {
  static std::once_flag once;
  static const Backend* table = nullptr;
  std::call_once(once, [] { table = load(); });
  return *table;
}

}  // namespace render::oiio
