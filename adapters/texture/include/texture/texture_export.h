// Engine-ready texture files from mip chains of float maps: KTX2 (ktx2.h) with normals
// in RG8, RG16, RGBA16F or BC5 and scalar maps in R8, R16 or BC4 (BC4/BC5 through
// libsquish); tiled, mip-mapped OpenEXR is oiio/mipmapped_exr.h's. The chains come from libscratch
// (mips.h, MATH.md section 10.5); nothing is filtered here.
//
// Conventions: images are row-major, row 0 at the top (KTXorientation "rd"; OpenEXR's
// first scanline). Normals are unit tangent-space vectors, x along +u, y along +v
// (OpenGL green; `directXGreen` negates y), z >= 0.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "oiio/mipmapped_exr.h"
#include "texture/ktx2.h"

namespace render {

enum class NormalEncoding {
  Rg8,      // R8G8_UNORM: (n.xy + 1) / 2; z = sqrt(1 - x² - y²) in the shader
  Rg16,     // R16G16_UNORM: the same in 16 bits
  Rgba16f,  // R16G16B16A16_SFLOAT: (n.x, n.y, n.z, 1)
  Bc5,      // BC5_UNORM_BLOCK: Rg8's channels, two BC4 blocks per 4×4 texels
};
enum class ScalarEncoding {
  R8,   // R8_UNORM
  R16,  // R16_UNORM
  Bc4,  // BC4_UNORM_BLOCK
};

ktx2::Format ktx2Format(NormalEncoding encoding);
ktx2::Format ktx2Format(ScalarEncoding encoding);

// One level's bytes: the first three channels of `normals` (unit; not renormalised here).
// Unorm channels round to nearest; BC5 compresses those 8-bit values with libsquish, then
// refits the blocks it fits worst against the unrounded values (block rows in parallel,
// TBB; the bytes do not depend on the thread count). Throws std::invalid_argument for
// fewer than 3 channels or an empty image.
std::vector<uint8_t> encodeNormals(const ImageView& normals, NormalEncoding encoding,
                                   bool directXGreen = false);

// One level's bytes of channel `channel` of `image`, its values clamped to [0, 1] (NaN
// as 0). Throws std::invalid_argument for a channel out of range or an empty image.
std::vector<uint8_t> encodeScalar(const ImageView& image, int channel, ScalarEncoding encoding);

// A KTX2 texture of a whole chain (ktx2::write writes it). The chain's sizes must halve
// as above (std::invalid_argument otherwise); keyValues as ktx2::Texture's.
ktx2::Texture normalTexture(const MipChainView& levels, NormalEncoding encoding,
                            const ktx2::KeyValues& keyValues = {}, bool directXGreen = false);
ktx2::Texture scalarTexture(const MipChainView& levels, int channel, ScalarEncoding encoding,
                            const ktx2::KeyValues& keyValues = {});

}  // namespace render
