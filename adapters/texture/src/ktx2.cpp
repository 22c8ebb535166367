// KTX 2.0 containers (ktx2.h). Layout (KTX 2.0 specification, section 3): an 80-byte
// header and index, the level index (24 bytes a level), the DFD, the key/value data,
// then the levels, smallest first, each at a multiple of lcm(block bytes, 4).
#include "texture/ktx2.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <numeric>
#include <set>
#include <stdexcept>

#include "files/atomic_file.h"

namespace render::ktx2 {

namespace {

void put32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(uint8_t(v >> (8 * i)));
}
void put64(std::vector<uint8_t>& b, uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(uint8_t(v >> (8 * i)));
}
void set32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + size_t(i)] = uint8_t(v >> (8 * i));
}
void set64(std::vector<uint8_t>& b, size_t at, uint64_t v) {
  for (int i = 0; i < 8; ++i) b[at + size_t(i)] = uint8_t(v >> (8 * i));
}
void padTo(std::vector<uint8_t>& b, size_t alignment) {
  while (b.size() % alignment) b.push_back(0);
}

// Khronos Data Format constants (khr_df.h).
constexpr uint8_t kModelRgbsda = 1, kModelBc4 = 131, kModelBc5 = 132;
constexpr uint8_t kPrimariesBt709 = 1, kTransferLinear = 1;
constexpr uint8_t kQualifierFloat = 0x80, kQualifierSigned = 0x40;
constexpr uint8_t kChannelAlpha = 15;

struct Sample {
  uint16_t bitOffset;
  uint8_t bitLength;  // minus 1
  uint8_t channelType;
  uint32_t lower, upper;
};

constexpr char kIdentifier[12] = {'\xAB', 'K',    'T',  'X',  ' ',    '2',
                                  '0',    '\xBB', '\r', '\n', '\x1A', '\n'};

}  // namespace

FormatInfo formatInfo(Format f) {
  switch (f) {
    case Format::R8Unorm:
      return {1, 1, 1, 1, 1};
    case Format::R8G8Unorm:
      return {1, 1, 1, 2, 2};
    case Format::R16Unorm:
      return {2, 1, 1, 2, 1};
    case Format::R16G16Unorm:
      return {2, 1, 1, 4, 2};
    case Format::R16G16B16A16Sfloat:
      return {2, 1, 1, 8, 4};
    case Format::Bc4UnormBlock:
      return {1, 4, 4, 8, 1};
    case Format::Bc5UnormBlock:
      return {1, 4, 4, 16, 2};
  }
  throw std::invalid_argument("ktx2: unknown format " + std::to_string(uint32_t(f)));
}

const char* formatName(Format f) {
  switch (f) {
    case Format::R8Unorm:
      return "VK_FORMAT_R8_UNORM";
    case Format::R8G8Unorm:
      return "VK_FORMAT_R8G8_UNORM";
    case Format::R16Unorm:
      return "VK_FORMAT_R16_UNORM";
    case Format::R16G16Unorm:
      return "VK_FORMAT_R16G16_UNORM";
    case Format::R16G16B16A16Sfloat:
      return "VK_FORMAT_R16G16B16A16_SFLOAT";
    case Format::Bc4UnormBlock:
      return "VK_FORMAT_BC4_UNORM_BLOCK";
    case Format::Bc5UnormBlock:
      return "VK_FORMAT_BC5_UNORM_BLOCK";
  }
  return "VK_FORMAT_UNDEFINED";
}

size_t levelByteLength(Format format, int width, int height) {
  const FormatInfo fi = formatInfo(format);
  const size_t bx = (size_t(width) + fi.blockWidth - 1) / fi.blockWidth;
  const size_t by = (size_t(height) + fi.blockHeight - 1) / fi.blockHeight;
  return bx * by * fi.blockBytes;
}

std::vector<uint8_t> dataFormatDescriptor(Format f) {
  const FormatInfo fi = formatInfo(f);
  uint8_t model = kModelRgbsda;
  std::vector<Sample> samples;
  switch (f) {
    case Format::R8Unorm:
    case Format::R8G8Unorm:
      for (uint8_t c = 0; c < uint8_t(fi.channels); ++c)
        samples.push_back({uint16_t(8 * c), 7, c, 0, 255});
      break;
    case Format::R16Unorm:
    case Format::R16G16Unorm:
      for (uint8_t c = 0; c < uint8_t(fi.channels); ++c)
        samples.push_back({uint16_t(16 * c), 15, c, 0, 65535});
      break;
    case Format::R16G16B16A16Sfloat:
      // Signed floats: sampleLower and sampleUpper are the floats -1 and 1.
      for (uint8_t c = 0; c < 4; ++c)
        samples.push_back(
            {uint16_t(16 * c), 15,
             uint8_t((c == 3 ? kChannelAlpha : c) | kQualifierFloat | kQualifierSigned),
             std::bit_cast<uint32_t>(-1.0f), std::bit_cast<uint32_t>(1.0f)});
      break;
    case Format::Bc4UnormBlock:
      model = kModelBc4;
      samples.push_back({0, 63, 0, 0, 0xFFFFFFFFu});  // KHR_DF_CHANNEL_BC4_DATA
      break;
    case Format::Bc5UnormBlock:
      model = kModelBc5;
      samples.push_back({0, 63, 0, 0, 0xFFFFFFFFu});   // KHR_DF_CHANNEL_BC5_RED
      samples.push_back({64, 63, 1, 0, 0xFFFFFFFFu});  // KHR_DF_CHANNEL_BC5_GREEN
      break;
  }
  const uint32_t blockSize = 24 + 16 * uint32_t(samples.size());
  std::vector<uint8_t> d;
  put32(d, 4 + blockSize);  // dfdTotalSize
  put32(d, 0);              // vendorId KHRONOS (17 bits), descriptorType BASICFORMAT (15 bits)
  put32(d, 2u | (blockSize << 16));  // versionNumber 2 (KDF 1.3), descriptorBlockSize
  d.push_back(model);
  d.push_back(kPrimariesBt709);
  d.push_back(kTransferLinear);
  d.push_back(0);  // flags: alpha straight
  d.push_back(uint8_t(fi.blockWidth - 1));
  d.push_back(uint8_t(fi.blockHeight - 1));
  d.push_back(0);
  d.push_back(0);
  d.push_back(uint8_t(fi.blockBytes));  // bytesPlane0
  for (int i = 1; i < 8; ++i) d.push_back(0);
  for (const Sample& s : samples) {
    put32(d,
          uint32_t(s.bitOffset) | (uint32_t(s.bitLength) << 16) | (uint32_t(s.channelType) << 24));
    put32(d, 0);  // samplePosition 0..3
    put32(d, s.lower);
    put32(d, s.upper);
  }
  return d;
}

std::vector<uint8_t> serialize(const Texture& t) {
  const FormatInfo fi = formatInfo(t.format);
  if (t.width < 1 || t.height < 1)
    throw std::invalid_argument("ktx2: the size " + std::to_string(t.width) + "×" +
                                std::to_string(t.height) + " must be at least 1×1");
  const size_t full = size_t(std::bit_width(unsigned(std::max(t.width, t.height))));
  if (t.levels.empty() || t.levels.size() > full)
    throw std::invalid_argument("ktx2: " + std::to_string(t.levels.size()) + " levels given; a " +
                                std::to_string(t.width) + "×" + std::to_string(t.height) +
                                " texture has 1 to " + std::to_string(full));
  for (size_t l = 0; l < t.levels.size(); ++l) {
    const int w = std::max(1, t.width >> l), h = std::max(1, t.height >> l);
    const size_t want = levelByteLength(t.format, w, h);
    if (t.levels[l].size() != want)
      throw std::invalid_argument("ktx2: level " + std::to_string(l) + " (" + std::to_string(w) +
                                  "×" + std::to_string(h) + ") holds " +
                                  std::to_string(t.levels[l].size()) + " bytes; " +
                                  formatName(t.format) + " needs " + std::to_string(want));
  }
  // Key/value data: the caller's pairs and the two KTX keys, sorted by key's bytes.
  KeyValues kv = t.keyValues;
  std::set<std::string> seen;
  for (const auto& [k, v] : kv) {
    if (k.empty() || k.find('\0') != std::string::npos)
      throw std::invalid_argument("ktx2: a key must be a non-empty string without NUL");
    if (k.compare(0, 3, "KTX") == 0 || k.compare(0, 3, "ktx") == 0)
      throw std::invalid_argument("ktx2: key '" + k +
                                  "': keys beginning with KTX or ktx are reserved");
    if (!seen.insert(k).second) throw std::invalid_argument("ktx2: key '" + k + "' given twice");
  }
  kv.emplace_back("KTXorientation", "rd");
  kv.emplace_back("KTXwriter", t.writer);
  std::sort(kv.begin(), kv.end(), [](const auto& a, const auto& b) { return a.first < b.first; });

  const uint32_t levelCount = uint32_t(t.levels.size());
  std::vector<uint8_t> b(kIdentifier, kIdentifier + 12);
  put32(b, uint32_t(t.format));
  put32(b, fi.typeSize);
  put32(b, uint32_t(t.width));
  put32(b, uint32_t(t.height));
  put32(b, 0);  // pixelDepth: 2D
  put32(b, 0);  // layerCount: not an array
  put32(b, 1);  // faceCount
  put32(b, levelCount);
  put32(b, 0);  // supercompressionScheme: none
  const size_t indexAt = b.size();
  for (int i = 0; i < 4; ++i) put32(b, 0);  // dfd and kvd offsets and lengths, set below
  put64(b, 0);                              // sgdByteOffset: none
  put64(b, 0);                              // sgdByteLength
  const size_t levelIndexAt = b.size();
  for (uint32_t l = 0; l < levelCount; ++l)
    for (int i = 0; i < 3; ++i) put64(b, 0);

  const std::vector<uint8_t> dfd = dataFormatDescriptor(t.format);
  set32(b, indexAt, uint32_t(b.size()));
  set32(b, indexAt + 4, uint32_t(dfd.size()));
  b.insert(b.end(), dfd.begin(), dfd.end());

  const size_t kvdAt = b.size();
  for (const auto& [k, v] : kv) {
    put32(b, uint32_t(k.size() + 1 + v.size() + 1));  // key and value, each NUL-terminated
    b.insert(b.end(), k.begin(), k.end());
    b.push_back(0);
    b.insert(b.end(), v.begin(), v.end());
    b.push_back(0);
    padTo(b, 4);  // valuePadding
  }
  set32(b, indexAt + 8, uint32_t(kvdAt));
  set32(b, indexAt + 12, uint32_t(b.size() - kvdAt));

  // Levels, smallest first; each at a multiple of lcm(texel block size, 4).
  const size_t alignment = std::lcm(size_t(fi.blockBytes), size_t(4));
  for (uint32_t l = levelCount; l-- > 0;) {
    padTo(b, alignment);
    const size_t at = b.size();
    b.insert(b.end(), t.levels[l].begin(), t.levels[l].end());
    const size_t e = levelIndexAt + 24 * size_t(l);
    set64(b, e, at);
    set64(b, e + 8, t.levels[l].size());
    set64(b, e + 16, t.levels[l].size());  // uncompressedByteLength: no supercompression
  }
  return b;
}

void write(AtomicFile& file, const Texture& texture) {
  const std::vector<uint8_t> bytes = serialize(texture);
  file.write(bytes.data(), bytes.size());
}

void write(const std::filesystem::path& path, const Texture& texture) {
  const std::vector<uint8_t> bytes = serialize(texture);  // before the file exists
  AtomicFile file(path);
  file.write(bytes.data(), bytes.size());
  file.commit();
}

}  // namespace render::ktx2
