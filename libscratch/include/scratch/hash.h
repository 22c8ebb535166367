// SplitMix64's finaliser (Steele, Lea and Flood 2014): a well-mixed 64-bit value of an
// index, the seed of a texel's own random stream, so that what a texel draws does not
// depend on the thread that draws it.
#pragma once

#include <cstdint>

namespace scratch {

constexpr uint64_t splitMix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

}  // namespace scratch
