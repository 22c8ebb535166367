// The moments' mipped EXR (moments_mips.h).
#include "moments_mips.h"

#include <fmt/format.h>

#include <stdexcept>

#include "oiio/mipmapped_exr.h"

namespace bake {

void writeMomentsMips(render::AtomicFile& file, const std::vector<scratch::SurfaceMap>& chain,
                      std::vector<std::pair<std::string, std::string>> attributes) {
  render::MipChainView views;
  for (const scratch::SurfaceMap& l : chain) {
    if (l.moments.size() != size_t(l.width) * l.height * 5)
      throw std::invalid_argument(
          fmt::format("moments mips: the {}x{} level has no slope moments", l.width, l.height));
    views.push_back({l.width, l.height, 5, l.moments.data()});
  }
  render::ExrOptions eo;
  eo.half = false;
  eo.channelNames = kMomentChannels;
  eo.attributes = std::move(attributes);
  eo.attributes.emplace_back("mdfbake:map", "moments");
  eo.attributes.emplace_back(
      "mdfbake:encoding",
      "LEAN slope moments of s = (n.x, n.y) / n.z, tangent space, OpenGL (y towards +v): R "
      "E[sx], G E[sy], B E[sx^2], A E[sy^2], sxy E[sx sy]; every level filtered from the one "
      "above (MATH.md section 10.5); the textures of the filtered shader include (MATH.md "
      "section 16)");
  render::writeMipmappedExr(file, views, eo);
}

}  // namespace bake
