// Shared by the export tests: a periodic brushed map with its moments and mip chain, and
// views of the chain for the texture encoders.
#pragma once

#include <vector>

#include "scratch/mips.h"
#include "scratch_maps.h"
#include "texture/texture_export.h"

namespace export_test {

inline render::MipChainView normalViews(const std::vector<scratch::SurfaceMap>& levels) {
  render::MipChainView v;
  for (const auto& l : levels) v.push_back({l.width, l.height, 3, l.normal.data()});
  return v;
}

}  // namespace export_test
