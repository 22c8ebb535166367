// libFuzzer target: readImage's decoder (oiio/image_io.h), through which mdfbake
// reads normal maps, environment maps and LUTs, on bytes of the format MDF_FUZZ_FORMAT
// (the extension the name gives; OpenImageIO falls back to the other formats).
// Limits are set low so that a claimed size is refused, never allocated.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "oiio/image_io.h"

namespace {
const bool kLimitsSet = [] {
  render::ReadLimits l;
  l.maxPixels = 1 << 16;
  l.maxSide = 1 << 12;
  l.maxValues = 1 << 18;
  render::setReadLimits(l);
  return true;
}();
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)kLimitsSet;
  try {
    const render::FloatImage im = render::readImageFromMemory(data, size, "fuzz." MDF_FUZZ_FORMAT);
    if (im.pixels.size() != size_t(im.width) * size_t(im.height) * size_t(im.channels))
      __builtin_trap();
  } catch (const std::runtime_error&) {
    // a refused or broken file: the expected outcome for most inputs
  }
  return 0;
}
