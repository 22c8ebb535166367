// Tiled, mip-mapped OpenEXR of a chain of float maps, encoded by OpenImageIO as maketx
// writes it, and the image views that the texture containers (texture/texture_export.h)
// share. Images are row-major, row 0 at the top (OpenEXR's first scanline).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace render {

class AtomicFile;

// A float image that the caller owns: `channels` floats a texel.
struct ImageView {
  int width = 0, height = 0, channels = 0;
  const float* pixels = nullptr;
};

// Level l of a chain is max(1, side >> l) a side; level 0 is the base.
using MipChainView = std::vector<ImageView>;

// Throws std::invalid_argument, naming `what`, for an image with no texel.
void checkImageView(const ImageView& image, const char* what);

// Throws std::invalid_argument, naming `what`, unless `levels` is a chain as above: not
// empty, no empty image, every level's size the base's halved and its channel count the
// base's.
void checkMipChain(const MipChainView& levels, const char* what);

struct ExrOptions {
  int tileSize = 64;                      // square tiles, maketx's default
  bool half = true;                       // half floats (false: 32-bit floats)
  std::string compression = "zip";        // an OpenEXR compression name OpenImageIO knows
  std::vector<std::string> channelNames;  // empty: R, G, B, A or Y by channel count
  // Extra string attributes (e.g. "mdfbake:params"). The file also gets
  // textureformat = "Plain Texture" and wrapmodes = "periodic,periodic", as maketx
  // writes for a periodic tile.
  std::vector<std::pair<std::string, std::string>> attributes;
};

// A tiled OpenEXR with every level of `levels` as its MIP levels (round-down level
// sizes), encoded by OpenImageIO into `file` (render/atomic_file.h: every write checked;
// e.g. a member of an OutputSet), not committed. Throws std::invalid_argument for a chain
// whose sizes or channel counts disagree, std::runtime_error naming the path for a write
// that fails.
void writeMipmappedExr(AtomicFile& file, const MipChainView& levels,
                       const ExrOptions& options = {});

// The same into `path`, committed (a failure leaves the previous file or none).
void writeMipmappedExr(const std::filesystem::path& path, const MipChainView& levels,
                       const ExrOptions& options = {});

}  // namespace render
