// libFuzzer target: the scene loader (libscene, scene::parseScene) on TOML text. A bad
// scene must be a SceneError or ParamError (exit status 2 in the CLI); any other
// exception escapes and is reported as a crash. Files the scene names are not read.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "scene/params.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    scene::parseScene(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.toml",
                      "/nonexistent-fuzz-dir");
  } catch (const scene::SceneError&) {
  } catch (const scene::ParamError&) {
  }
  return 0;
}
