// OpenImageIO's side of mipmapped_exr.h (oiio_backend.h): the tiled mip-mapped OpenEXR
// encoder, writing through the file layer.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "image_output.h"
#include "oiio_backend.h"

namespace render::oiio {

namespace OIIO = OIIO_NAMESPACE;

void writeMipmappedExr(AtomicFile& file, const MipChainView& levels, const ExrOptions& o) {
  const std::filesystem::path& path = file.path();
  const int nc = levels[0].channels;  // checked by render::writeMipmappedExr
  // The plugin is chosen by the destination's name; its bytes go through the file layer.
  // The proxy outlives the encoder, whose destructor still writes (OpenEXR's tile table).
  detail::AtomicFileProxy proxy(file);
  auto out = OIIO::ImageOutput::create(path.string());
  if (!out || !out->supports("tiles") || !out->supports("mipmap") || !out->supports("ioproxy"))
    throw std::runtime_error("writeMipmappedExr: " + path.string() +
                             ": OpenImageIO cannot write tiled mip-mapped files of this type");
  // On an error the encoder is dropped at once, its last bytes discarded (the file is
  // abandoned); the error is the proxy's (the OS error) or the encoder's.
  auto fail = [&] {
    try {
      detail::throwOutputError(path, proxy, *out);
    } catch (...) {
      proxy.discardFromNow();
      out.reset();
      throw;
    }
  };
  OIIO::ImageSpec spec(levels[0].width, levels[0].height, nc,
                       o.half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  spec.tile_width = spec.tile_height = o.tileSize;
  spec.tile_depth = 1;
  if (!o.channelNames.empty()) spec.channelnames = o.channelNames;
  spec.attribute("compression", o.compression);
  spec.attribute("openexr:levelmode", 1);     // MIPMAP_LEVELS
  spec.attribute("openexr:roundingmode", 0);  // ROUND_DOWN: max(1, side >> l)
  spec.attribute("textureformat", "Plain Texture");
  spec.attribute("wrapmodes", "periodic,periodic");
  // OpenImageIO stamps the time unless the spec has one: outputs stay byte-identical.
  spec.attribute("DateTime", "");
  for (const auto& [k, v] : o.attributes) spec.attribute(k, v);
  if (!out->set_ioproxy(&proxy)) fail();
  for (size_t l = 0; l < levels.size(); ++l) {
    const ImageView& level = levels[l];
    OIIO::ImageSpec ls = spec;
    ls.width = ls.full_width = level.width;
    ls.height = ls.full_height = level.height;
    const auto mode = l == 0 ? OIIO::ImageOutput::Create : OIIO::ImageOutput::AppendMIPLevel;
    if (!out->open(proxy.filename(), ls, mode)) fail();
    // One row of tiles a call, stopping at the first error. OpenEXR's TiledOutputFile
    // keeps a tile buffer locked when a write of it throws, so the next writeTiles call
    // waits for it forever; ImageOutput::write_image would make that call after a failed
    // one (a full disk hung there).
    const auto rowBytes = OIIO::stride_t(sizeof(float)) * level.width * nc;
    for (int y = 0; y < level.height; y += o.tileSize) {
      const int yEnd = std::min(level.height, y + o.tileSize);
      if (!out->write_tiles(0, level.width, y, yEnd, 0, 1, OIIO::TypeDesc::FLOAT,
                            level.pixels + size_t(y) * size_t(level.width) * size_t(nc),
                            OIIO::AutoStride, rowBytes) ||
          proxy.failed())
        fail();
    }
  }
  if (!out->close()) fail();
  out.reset();
  proxy.rethrowIfFailed();
}

}  // namespace render::oiio
