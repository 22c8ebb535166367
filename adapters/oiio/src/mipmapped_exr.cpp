// The checks of oiio/mipmapped_exr.h; OpenImageIO encodes (mipmapped_exr_oiio.cpp).
#include "oiio/mipmapped_exr.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "files/atomic_file.h"
#include "oiio_backend.h"

namespace render {

void checkImageView(const ImageView& im, const char* what) {
  if (im.width < 1 || im.height < 1 || im.channels < 1 || !im.pixels)
    throw std::invalid_argument(std::string(what) + ": an empty image");
}

void checkMipChain(const MipChainView& levels, const char* what) {
  if (levels.empty()) throw std::invalid_argument(std::string(what) + ": no levels");
  for (size_t l = 0; l < levels.size(); ++l) {
    checkImageView(levels[l], what);
    const int w = std::max(1, levels[0].width >> l), h = std::max(1, levels[0].height >> l);
    if (levels[l].width != w || levels[l].height != h || levels[l].channels != levels[0].channels)
      throw std::invalid_argument(
          std::string(what) + ": level " + std::to_string(l) + " is " +
          std::to_string(levels[l].width) + "×" + std::to_string(levels[l].height) + "×" +
          std::to_string(levels[l].channels) + "; it must be " + std::to_string(w) + "×" +
          std::to_string(h) + "×" + std::to_string(levels[0].channels));
  }
}

void writeMipmappedExr(AtomicFile& file, const MipChainView& levels, const ExrOptions& o) {
  checkMipChain(levels, "writeMipmappedExr");
  const int nc = levels[0].channels;
  if (!o.channelNames.empty() && int(o.channelNames.size()) != nc)
    throw std::invalid_argument("writeMipmappedExr: " + std::to_string(o.channelNames.size()) +
                                " channel names for " + std::to_string(nc) + " channels");
  if (o.tileSize < 1) throw std::invalid_argument("writeMipmappedExr: the tile size must be >= 1");
  oiio::backend().writeMipmappedExr(file, levels, o);
}

void writeMipmappedExr(const std::filesystem::path& path, const MipChainView& levels,
                       const ExrOptions& o) {
  checkMipChain(levels, "writeMipmappedExr");  // before the file exists
  AtomicFile file(path);
  writeMipmappedExr(file, levels, o);
  file.commit();
}

}  // namespace render
