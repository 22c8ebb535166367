// KTX 2.0 (Khronos, "KTX File Format Specification", version 2.0) containers: header,
// level index, a basic Data Format Descriptor (Khronos Data Format Specification 1.3,
// section 5) and key/value data, the levels stored smallest first, no supercompression.
// Written by the project because Debian 12 packages no libktx; it covers the few formats
// mdfbake writes, and tests read the files back with an independent parser (ktx-parse).
//
// The container only: the caller gives each level's bytes already encoded
// (texture_export.h encodes normals and scalar maps, BC4/BC5 through libsquish).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace render {
class AtomicFile;
}

namespace render::ktx2 {

// The VkFormat values of the formats written.
enum class Format : uint32_t {
  R8Unorm = 9,
  R8G8Unorm = 16,
  R16Unorm = 70,
  R16G16Unorm = 77,
  R16G16B16A16Sfloat = 97,
  Bc4UnormBlock = 139,
  Bc5UnormBlock = 141,
};

struct FormatInfo {
  uint32_t typeSize;                 // the header's typeSize: 1 for blocks and bytes, 2 for 16 bits
  uint32_t blockWidth, blockHeight;  // texels of a block (1×1 uncompressed, 4×4 BC)
  uint32_t blockBytes;               // bytes of a block (of a texel, uncompressed)
  int channels;                      // decoded channels
};
FormatInfo formatInfo(Format format);

// The name of the format as Vulkan spells it (VK_FORMAT_BC5_UNORM_BLOCK ...).
const char* formatName(Format format);

// Bytes of one level of width × height texels (whole blocks for BC formats).
size_t levelByteLength(Format format, int width, int height);

using KeyValues = std::vector<std::pair<std::string, std::string>>;

struct Texture {
  Format format = Format::R8G8Unorm;
  int width = 0, height = 0;
  // Level 0 is the base, level l is max(1, side >> l) a side; each holds
  // levelByteLength() bytes, rows top to bottom (KTXorientation "rd").
  std::vector<std::vector<uint8_t>> levels;
  // Written as the value of KTXwriter.
  std::string writer = "mdfbake";
  // The caller's pairs (e.g. the generation parameters), written as NUL-terminated
  // UTF-8 strings beside KTXorientation and KTXwriter, all sorted by key as the
  // specification requires. Keys are not empty, hold no NUL, are unique and do not begin
  // with "KTX" or "ktx" (reserved).
  KeyValues keyValues;
};

// The Data Format Descriptor of a format: dfdTotalSize and one basic descriptor block.
std::vector<uint8_t> dataFormatDescriptor(Format format);

// The file's bytes. Throws std::invalid_argument naming what is wrong: a size below 1,
// a level count above the full chain's or of 0, a level of the wrong byte length, a key
// that breaks the rules above.
std::vector<uint8_t> serialize(const Texture& texture);

// serialize() appended to `file` (render/atomic_file.h; e.g. a member of an OutputSet),
// not committed. Throws as serialize() or AtomicFile::write.
void write(AtomicFile& file, const Texture& texture);

// serialize() written to `path` through an AtomicFile and committed (a failure leaves the
// previous file or none). Throws as serialize(), or std::runtime_error naming the path.
void write(const std::filesystem::path& path, const Texture& texture);

}  // namespace render::ktx2
