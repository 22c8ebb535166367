// libFuzzer target: the scene loader (libscene) on arbitrary text. A scene either loads
// or is refused with a SceneError or ParamError; nothing else may escape, crash or hang.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    (void)scene::parseScene(text, "fuzz.toml", "/nonexistent");
  } catch (const scene::SceneError&) {
  } catch (const scene::ParamError&) {
  }
  return 0;
}
