// OpenImageIO's side of image_io.h (oiio_backend.h): decoding with its checks, encoding
// through the file layer, the read limits, colour maps.
#include <OpenEXR/ImfHeader.h>
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>

#include "files/atomic_file.h"
#include "files/input_file.h"
#include "image_output.h"
#include "oiio_backend.h"

namespace render {

namespace OIIO = OIIO_NAMESPACE;
namespace fs = std::filesystem;

namespace detail {

OIIO::TypeDesc toTypeDesc(PixelType t) {
  switch (t) {
    case PixelType::Float:
      return OIIO::TypeDesc::FLOAT;
    case PixelType::Half:
      return OIIO::TypeDesc::HALF;
    case PixelType::UInt8:
      return OIIO::TypeDesc::UINT8;
    case PixelType::UInt16:
      return OIIO::TypeDesc::UINT16;
  }
  return OIIO::TypeDesc::FLOAT;
}

AtomicFileProxy::AtomicFileProxy(AtomicFile& file)
    : IOProxy(file.temporary().string(), Write), file_(file) {}

size_t AtomicFileProxy::write(const void* buf, size_t size) {
  const size_t n = pwrite(buf, size, m_pos);
  m_pos += int64_t(n);
  return n;
}

size_t AtomicFileProxy::pwrite(const void* buf, size_t size, int64_t offset) {
  if (discard_) return size;
  if (failed()) return 0;
  try {
    file_.writeAt(buf, size, uint64_t(offset));
    return size;
  } catch (...) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = std::current_exception();
    return 0;
  }
}

bool AtomicFileProxy::failed() const {
  std::lock_guard lock(mutex_);
  return bool(error_);
}

void AtomicFileProxy::rethrowIfFailed() const {
  std::lock_guard lock(mutex_);
  if (error_) std::rethrow_exception(error_);
}

std::unique_ptr<OIIO::ImageOutput> openOutput(const fs::path& path, AtomicFileProxy& proxy,
                                              int width, int height, int channels,
                                              const std::vector<std::string>& channelNames,
                                              const std::map<std::string, std::string>& attributes,
                                              const WriteOptions& options) {
  // The plugin is chosen by the final name.
  auto out = OIIO::ImageOutput::create(path.string());
  if (!out) throw std::runtime_error(path.string() + ": " + OIIO::geterror());
  if (!out->supports("ioproxy"))
    throw std::runtime_error(path.string() + ": the " + out->format_name() +
                             " writer cannot write through mdfbake's file layer; use .exr, "
                             ".png or .tif");
  OIIO::ImageSpec spec(width, height, channels, toTypeDesc(options.type));
  if (!channelNames.empty()) spec.channelnames = channelNames;
  spec.attribute("compression", options.compression);
  if (options.pngLevel > 0) spec.attribute("png:compressionLevel", options.pngLevel);
  // OpenImageIO stamps the current time (EXR capDate, TIFF DateTime) unless the spec
  // has one; an empty one keeps outputs byte-identical from run to run.
  spec.attribute("DateTime", "");
  for (const auto& [key, value] : attributes) spec.attribute(key, value);
  // A fourth channel that is data, not coverage (a packed mask map's smoothness): the
  // writer keeps it as given instead of un-premultiplying the colour by it.
  if (attributes.count("oiio:UnassociatedAlpha")) spec.attribute("oiio:UnassociatedAlpha", 1);
  if (!out->set_ioproxy(&proxy) || !out->open(proxy.filename(), spec))
    throwOutputError(path, proxy, *out);
  return out;
}

void throwOutputError(const fs::path& path, const AtomicFileProxy& proxy, OIIO::ImageOutput& out) {
  proxy.rethrowIfFailed();
  throw std::runtime_error(path.string() + ": " + out.geterror());
}

FloatImage rgbOf(const OIIO::ImageBuf& buffer) {
  const OIIO::ImageSpec& spec = buffer.spec();
  FloatImage out;
  out.width = spec.width;
  out.height = spec.height;
  out.channels = 3;
  out.pixels.resize(size_t(out.width) * out.height * 3);
  buffer.get_pixels(OIIO::ROI(0, out.width, 0, out.height, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT,
                    out.pixels.data());
  return out;
}

}  // namespace detail

namespace {

void encode(AtomicFile& file, const FloatImage& image, const WriteOptions& options) {
  if (image.pixels.size() != size_t(image.width) * image.height * image.channels)
    throw std::logic_error("writeImage: pixel count does not match the size");
  detail::AtomicFileProxy proxy(file);
  auto out = detail::openOutput(file.path(), proxy, image.width, image.height, image.channels,
                                image.channelNames, image.attributes, options);
  if (!out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data()))
    detail::throwOutputError(file.path(), proxy, *out);
  if (!out->close()) detail::throwOutputError(file.path(), proxy, *out);
  proxy.rethrowIfFailed();  // libpng reports nothing of a failed write
}

// --- Read limits

std::mutex gLimitsMutex;
bool gLimitsSet = false;
ReadLimits gLimits;

int64_t parsePixels(const char* s) {
  char* end = nullptr;
  errno = 0;
  const long long a = std::strtoll(s, &end, 10);
  if (errno || end == s || a <= 0) return -1;
  if (*end == '\0') return a;
  if (*end != 'x' && *end != 'X') return -1;
  const char* second = end + 1;
  const long long b = std::strtoll(second, &end, 10);
  if (errno || end == second || *end != '\0' || b <= 0 || a > (int64_t(1) << 31) ||
      b > (int64_t(1) << 31))
    return -1;
  return a * b;
}

// Sets the libraries' own limits once, to our values: OpenImageIO's uncompressed size
// and OpenEXR's maximum image and tile size, checked while they parse a header.
void applyLibraryLimits(const ReadLimits& l) {
  OIIO::attribute("limits:imagesize_MB", int(std::min<int64_t>(l.maxValues * 4 >> 20, 1 << 30)));
  OIIO::attribute("limits:channels", std::max(64, l.maxChannels));
  Imf::Header::setMaxImageSize(l.maxSide, l.maxSide);
  // OpenEXR allocates tile buffers from the header before any check of ours: tiles of
  // 1024^2 at most (mdfbake's and common tiled EXRs use 32 to 256).
  Imf::Header::setMaxTileSize(std::min(l.maxSide, 1024), std::min(l.maxSide, 1024));
}

ReadLimits limitsInForce() {
  std::lock_guard lock(gLimitsMutex);
  if (!gLimitsSet) {
    if (const char* p = std::getenv("MDFBAKE_MAX_IMAGE_PIXELS")) {
      const int64_t n = parsePixels(p);
      if (n > 0) {
        gLimits.maxPixels = n;
        gLimits.maxValues = std::max(gLimits.maxValues, n * 4);
        gLimits.maxSide = int(std::max<int64_t>(gLimits.maxSide, std::min<int64_t>(n, 1 << 30)));
      }
    }
    if (const char* c = std::getenv("MDFBAKE_MAX_IMAGE_CHANNELS")) {
      const int64_t n = parsePixels(c);
      if (n > 0 && n <= 1024) gLimits.maxChannels = int(n);
    }
    applyLibraryLimits(gLimits);
    gLimitsSet = true;
  }
  return gLimits;
}

// A file that is not an image mdfbake reads, or over the limits: bad input (exit 2).
[[noreturn]] void refuse(const std::string& name, const std::string& why) {
  throw render::InputError(name + ": " + why);
}

void checkSpec(const std::string& name, const OIIO::ImageSpec& spec, const ReadLimits& l) {
  if (spec.deep) refuse(name, "deep images are not supported");
  if (spec.depth > 1) refuse(name, "volume images are not supported");
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    refuse(name, "empty image (" + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                     ", " + std::to_string(spec.nchannels) + " channels)");
  const int64_t pixels = int64_t(spec.width) * spec.height;
  const std::string size = std::to_string(spec.width) + "x" + std::to_string(spec.height);
  if (spec.width > l.maxSide || spec.height > l.maxSide || pixels > l.maxPixels)
    refuse(name, size + " is over the limit of " + std::to_string(l.maxPixels) + " pixels and " +
                     std::to_string(l.maxSide) + " on a side (MDFBAKE_MAX_IMAGE_PIXELS raises it)");
  if (spec.nchannels > l.maxChannels)
    refuse(name, std::to_string(spec.nchannels) + " channels; at most " +
                     std::to_string(l.maxChannels) + " (MDFBAKE_MAX_IMAGE_CHANNELS raises it)");
  if (pixels * spec.nchannels > l.maxValues)
    refuse(name, size + " x " + std::to_string(spec.nchannels) + " channels is over the limit of " +
                     std::to_string(l.maxValues) + " values");
}

// The formats mdfbake reads, told by their first bytes. OpenImageIO's other plugins are
// never tried on a file mdfbake did not write: fewer parsers exposed to hostile input.
const char* sniffFormat(OIIO::Filesystem::IOProxy& proxy) {
  unsigned char b[10] = {};
  const size_t n = proxy.pread(b, sizeof(b), 0);
  auto is = [&](const char* magic, size_t len) {
    return n >= len && std::memcmp(b, magic, len) == 0;
  };
  if (is("\x89PNG\r\n\x1a\n", 8)) return "png";
  if (is("\x76\x2f\x31\x01", 4)) return "openexr";
  if (is("II*\0", 4) || is("MM\0*", 4) || is("II+\0", 4) || is("MM\0+", 4)) return "tiff";
  if (is("\xff\xd8\xff", 3)) return "jpeg";
  if (is("#?RADIANCE", 10) || is("#?RGBE", 6)) return "hdr";
  return nullptr;
}

// OpenImageIO 2.4's JPEG and Radiance HDR readers crash or fail through an IOProxy; they
// read by file name (readImage has checked it is a regular file).
bool readsThroughProxy(const char* format) {
  return std::strcmp(format, "jpeg") && std::strcmp(format, "hdr");
}

// The bytes OpenEXR 3.1's reader of a known fixed-size attribute type consumes whatever
// size the file declares; 0 for the types read by their declared size (string,
// stringvector, floatvector, unknown types) or by their content (chlist, preview).
size_t exrFixedSize(const std::string& type) {
  static const std::pair<const char*, size_t> kSizes[] = {
      {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
      {"compression", 1}, {"double", 8},   {"envmap", 1},
      {"float", 4},       {"int", 4},      {"keycode", 28},
      {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
      {"m44f", 64},       {"m44d", 128},   {"rational", 8},
      {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
      {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
      {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1}};
  for (const auto& [t, n] : kSizes)
    if (type == t) return n;
  return 0;
}

// OpenEXR 3.1 allocates an attribute's claimed size before reading it: up to 2 GiB from
// a file of a few bytes. The header is walked here first (OpenEXR file layout: name\0
// type\0 int32 size, data; a null byte ends a header, an empty header ends a multi-part
// file's list), and every attribute must fit in the file. OpenEXR reads fixed-size
// types, channel lists and previews by their content, not by the declared size; where
// the two differ, its walk and this one part, so such a header is refused as well.
void checkExrHeader(const std::string& name, OIIO::Filesystem::IOProxy& proxy) {
  const uint64_t fileSize = proxy.size();
  unsigned char version[4] = {};
  if (proxy.pread(version, 4, 4) != 4) refuse(name, "truncated OpenEXR header");
  const bool multipart = version[1] & 0x10, longNames = version[1] & 0x04;  // bits 12, 10
  const size_t maxName = longNames ? 255 : 31;
  uint64_t at = 8;
  auto readString = [&](std::string& out, size_t longest) {
    char buf[256];
    const size_t got = proxy.pread(buf, longest + 1, int64_t(at));
    const void* end = std::memchr(buf, '\0', got);
    if (!end)
      refuse(name, "corrupt OpenEXR header (a name without its end) at byte " + std::to_string(at));
    out.assign(buf, size_t(static_cast<const char*>(end) - buf));
    at += out.size() + 1;
  };
  int attributes = 0;
  for (;;) {
    bool empty = true;
    for (std::string attribute, type;;) {
      readString(attribute, maxName);
      if (attribute.empty()) break;
      empty = false;
      readString(type, maxName);
      unsigned char b[4] = {};
      if (proxy.pread(b, 4, int64_t(at)) != 4) refuse(name, "truncated OpenEXR header");
      at += 4;
      const int64_t size = int32_t(uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 |
                                   uint32_t(b[3]) << 24);
      if (size < 0 || uint64_t(size) > fileSize - std::min(at, fileSize))
        refuse(name, "corrupt OpenEXR header: attribute '" + attribute + "' claims " +
                         std::to_string(size) + " bytes, the file has " +
                         std::to_string(fileSize - std::min(at, fileSize)) + " left");
      const uint64_t start = at;
      auto mismatch = [&](uint64_t holds) {
        refuse(name, "corrupt OpenEXR header: attribute '" + attribute + "' of type " + type +
                         " declares " + std::to_string(size) + " bytes and holds " +
                         std::to_string(holds));
      };
      if (const size_t fixed = exrFixedSize(type); fixed && uint64_t(size) != fixed)
        mismatch(fixed);
      if (type == "chlist") {  // entries of name\0 + 16 bytes, then an empty name
        for (std::string channel;;) {
          readString(channel, 255);  // OpenEXR reads channel names up to 255 bytes
          if (channel.empty()) break;
          at += 16;
          if (at - start > uint64_t(size)) mismatch(at - start);
        }
        if (at - start != uint64_t(size)) mismatch(at - start);
      }
      if (type == "preview") {  // uint32 width, height, then 4 bytes a pixel
        unsigned char wh[8] = {};
        if (size < 8 || proxy.pread(wh, 8, int64_t(at)) != 8) mismatch(8);
        auto u32 = [&](int k) {
          return uint64_t(wh[k]) | uint64_t(wh[k + 1]) << 8 | uint64_t(wh[k + 2]) << 16 |
                 uint64_t(wh[k + 3]) << 24;
        };
        const uint64_t pixels = u32(0) * u32(4);  // < 2^64; 4 * pixels may not be
        if (pixels > uint64_t(size) / 4)
          refuse(name, "corrupt OpenEXR header: attribute '" + attribute + "' is a preview of " +
                           std::to_string(u32(0)) + " x " + std::to_string(u32(4)) + " pixels in " +
                           std::to_string(size) + " bytes");
        if (8 + 4 * pixels != uint64_t(size)) mismatch(8 + 4 * pixels);
      }
      at = start + uint64_t(size);
      if (++attributes > 100000) refuse(name, "corrupt OpenEXR header: too many attributes");
    }
    if (!multipart || empty) return;
  }
}

// libpng (as Debian builds it, with no chunk allocation limit) allocates a chunk's
// claimed length before reading it: 1.5 GiB for a tEXt chunk in a file of 359 bytes.
// The chunks are walked here first (length, type, data, CRC) and each must fit; the walk
// must end at IEND, which libpng does not read when the image data came before it (a
// file cut short in its last chunk would be read).
void checkPngChunks(const std::string& name, OIIO::Filesystem::IOProxy& proxy) {
  const uint64_t fileSize = proxy.size();
  for (uint64_t at = 8;;) {
    unsigned char b[8] = {};
    if (at >= fileSize || proxy.pread(b, 8, int64_t(at)) != 8)
      refuse(name, "truncated PNG: the file ends at byte " + std::to_string(fileSize) +
                       " before its IEND chunk");
    const uint64_t length =
        uint64_t(b[0]) << 24 | uint64_t(b[1]) << 16 | uint64_t(b[2]) << 8 | uint64_t(b[3]);
    const std::string type(reinterpret_cast<const char*>(b + 4), 4);
    if (length > 0x7fffffffu || length + 12 > fileSize - at)
      refuse(name, "corrupt PNG: chunk '" + type + "' claims " + std::to_string(length) +
                       " bytes, the file has " + std::to_string(fileSize - at) + " left");
    if (type == "IEND") return;
    at += length + 12;
  }
}

// Opens `format`'s reader alone on `proxy`, or on the file `name` when proxy is null.
std::unique_ptr<OIIO::ImageInput> openInput(const std::string& name, const char* format,
                                            OIIO::Filesystem::IOProxy* proxy) {
  if (proxy && std::strcmp(format, "openexr") == 0) checkExrHeader(name, *proxy);
  if (proxy && std::strcmp(format, "png") == 0) checkPngChunks(name, *proxy);
  auto in = OIIO::ImageInput::create(format, false, nullptr, proxy);
  if (!in) refuse(name, OIIO::geterror());
  if (proxy && !in->set_ioproxy(proxy)) refuse(name, in->geterror());
  OIIO::ImageSpec opened;
  if (!in->open(name, opened)) refuse(name, in->geterror());
  return in;
}

// Bytes in memory as an OpenImageIO input proxy. OpenImageIO 2.4's IOMemReader copies
// past the end of its buffer when a reader seeks beyond it (found by fuzzing EXR).
class MemoryReader final : public OIIO::Filesystem::IOProxy {
 public:
  MemoryReader(const void* data, size_t size)
      : IOProxy("", Read), data_(static_cast<const char*>(data)), size_(size) {}
  const char* proxytype() const override { return "mdfbake-memory"; }
  size_t read(void* buf, size_t size) override {
    const size_t n = pread(buf, size, m_pos);
    m_pos += int64_t(n);
    return n;
  }
  size_t pread(void* buf, size_t size, int64_t offset) override {
    if (offset < 0 || uint64_t(offset) >= size_) return 0;
    const size_t n = std::min(size, size_ - size_t(offset));
    std::memcpy(buf, data_ + offset, n);
    return n;
  }
  size_t size() const override { return size_; }

 private:
  const char* data_;
  size_t size_;
};

[[noreturn]] void refuseFormat(const std::string& name) {
  refuse(name, "not a PNG, OpenEXR, TIFF, JPEG or Radiance HDR file");
}

// Refuses the first NaN or infinite value of `count` values of rows from `y0` on.
void checkFinite(const std::string& name, const float* v, size_t count, int width, int channels,
                 int y0) {
  for (size_t k = 0; k < count; ++k) {
    if (std::isfinite(v[k])) continue;
    const size_t pixel = k / size_t(channels);
    refuse(name, std::string(std::isnan(v[k]) ? "NaN" : "an infinite value") + " at pixel (" +
                     std::to_string(pixel % size_t(width)) + ", " +
                     std::to_string(size_t(y0) + pixel / size_t(width)) + ") channel " +
                     std::to_string(k % size_t(channels)) + "; mdfbake needs finite pixels");
  }
}

FloatImage decode(const std::string& name, std::unique_ptr<OIIO::ImageInput> in,
                  const ReadOptions& options) {
  const ReadLimits limits = limitsInForce();
  const OIIO::ImageSpec& spec = in->spec();
  checkSpec(name, spec, limits);
  FloatImage image;
  image.width = spec.width;
  image.height = spec.height;
  image.channels = spec.nchannels;
  image.channelNames = spec.channelnames;
  image.pixels.resize(size_t(image.width) * image.height * image.channels);
  if (!in->read_image(0, 0, 0, image.channels, OIIO::TypeDesc::FLOAT, image.pixels.data()))
    refuse(name, in->geterror());
  // OpenImageIO's TIFF reader fills the strips that a truncated file lacks with zeros and
  // returns true, leaving libtiff's "got N bytes, expected M" as a pending error.
  if (in->has_error()) refuse(name, "truncated or corrupt image data: " + in->geterror());
  for (const OIIO::ParamValue& p : spec.extra_attribs)
    if (p.type() == OIIO::TypeDesc::STRING) image.attributes[p.name().string()] = p.get_string();
  in->close();
  if (!options.allowNonFinite)
    checkFinite(name, image.pixels.data(), image.pixels.size(), image.width, image.channels, 0);
  return image;
}

// decode's checks, its pixels handed on band by band (image_io.h: ImageBands) from one
// band's buffer: scanline reads, or the whole image at once where the file is tiled.
void decodeBands(const std::string& name, std::unique_ptr<OIIO::ImageInput> in,
                 const ImageBands& bands, const ReadOptions& options) {
  const OIIO::ImageSpec& spec = in->spec();
  checkSpec(name, spec, limitsInForce());
  const int w = spec.width, h = spec.height, c = spec.nchannels;
  const bool tiled = spec.tile_width > 0;
  const int step = tiled ? h : std::max(1, std::min(bands.rows, h));
  bands.start(w, h, c);
  std::vector<float> buf(size_t(w) * size_t(step) * size_t(c));
  for (int y = 0; y < h; y += step) {
    const int y1 = std::min(h, y + step);
    const bool ok = tiled ? in->read_image(0, 0, 0, c, OIIO::TypeDesc::FLOAT, buf.data())
                          : in->read_scanlines(0, 0, spec.y + y, spec.y + y1, 0, 0, c,
                                               OIIO::TypeDesc::FLOAT, buf.data());
    if (!ok) refuse(name, in->geterror());
    if (in->has_error()) refuse(name, "truncated or corrupt image data: " + in->geterror());
    const size_t values = size_t(w) * size_t(y1 - y) * size_t(c);
    if (!options.allowNonFinite) checkFinite(name, buf.data(), values, w, c, y);
    bands.band(y, y1 - y, buf.data());
  }
  in->close();
}

}  // namespace

namespace oiio {

void encodeImage(AtomicFile& file, const FloatImage& image, const WriteOptions& options) {
  encode(file, image, options);
}

std::vector<uint8_t> encodeImageToMemory(const FloatImage& image, const std::string& format,
                                         const WriteOptions& options) {
  if (image.pixels.size() != size_t(image.width) * image.height * image.channels)
    throw std::logic_error("encodeImageToMemory: pixel count does not match the size");
  std::vector<uint8_t> bytes;
  // Room for the raw pixels: the encoding grows in place (no copies, no fresh pages).
  bytes.reserve(size_t(image.width) * size_t(image.height) * size_t(image.channels) *
                (options.type == PixelType::Float   ? 4
                 : options.type == PixelType::UInt8 ? 1
                                                    : 2));
  OIIO::Filesystem::IOVecOutput vec(bytes);
  const std::string name = "image." + format;
  auto out = OIIO::ImageOutput::create(name);
  if (!out || !out->supports("ioproxy"))
    throw std::runtime_error("cannot encode " + format + " in memory");
  OIIO::ImageSpec spec(image.width, image.height, image.channels, detail::toTypeDesc(options.type));
  if (!image.channelNames.empty()) spec.channelnames = image.channelNames;
  spec.attribute("compression", options.compression);
  if (options.pngLevel > 0) spec.attribute("png:compressionLevel", options.pngLevel);
  spec.attribute("DateTime", "");  // byte-identical from run to run (openOutput)
  for (const auto& [key, value] : image.attributes) spec.attribute(key, value);
  // As openOutput: a fourth channel that is data stays as given.
  if (image.attributes.count("oiio:UnassociatedAlpha")) spec.attribute("oiio:UnassociatedAlpha", 1);
  if (!out->set_ioproxy(&vec) || !out->open(name, spec) ||
      !out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data()) || !out->close())
    throw std::runtime_error("encoding " + format + " in memory: " + out->geterror());
  return bytes;
}

ReadLimits readLimits() {
  return limitsInForce();
}

void setReadLimits(const ReadLimits& limits) {
  std::lock_guard lock(gLimitsMutex);
  gLimits = limits;
  applyLibraryLimits(gLimits);
  gLimitsSet = true;
}

namespace {

// The file's reader (its format told by its first bytes), handed to `decodeWith` while
// the file is open.
template <class Decode>
auto withFileInput(const fs::path& path, const Decode& decodeWith) {
  const int fd = render::openRegularFile(path);  // a FIFO or device refused without blocking
  FILE* f = ::fdopen(fd, "rb");
  if (!f) {
    const int err = errno;
    ::close(fd);
    refuse(path.string(), std::strerror(err));
  }
  struct Closer {
    FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{f};
  OIIO::Filesystem::IOFile proxy(f, OIIO::Filesystem::IOProxy::Read);
  const char* format = sniffFormat(proxy);
  if (!format) refuseFormat(path.string());
  const bool byProxy = readsThroughProxy(format);
  return decodeWith(openInput(path.string(), format, byProxy ? &proxy : nullptr));
}

}  // namespace

FloatImage readImage(const fs::path& path, const ReadOptions& options) {
  return withFileInput(path, [&](std::unique_ptr<OIIO::ImageInput> in) {
    return decode(path.string(), std::move(in), options);
  });
}

void readImageBands(const fs::path& path, const ImageBands& bands, const ReadOptions& options) {
  withFileInput(path, [&](std::unique_ptr<OIIO::ImageInput> in) {
    decodeBands(path.string(), std::move(in), bands, options);
  });
}

FloatImage readImageFromMemory(const void* data, size_t size, const std::string& name,
                               const ReadOptions& options) {
  MemoryReader proxy(data, size);
  const char* format = sniffFormat(proxy);
  if (!format || !readsThroughProxy(format)) refuseFormat(name);
  return decode(name, openInput(name, format, &proxy), options);
}

FloatImage colorMap(const std::vector<float>& values, int width, int height,
                    const std::string& map) {
  if (width < 1 || height < 1 || values.size() != size_t(width) * size_t(height))
    throw std::invalid_argument("colorMap: the values do not match the size");
  OIIO::ImageBuf buf(OIIO::ImageSpec(width, height, 1, OIIO::TypeDesc::FLOAT));
  buf.set_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, 1), OIIO::TypeDesc::FLOAT, values.data());
  const OIIO::ImageBuf c = OIIO::ImageBufAlgo::color_map(buf, 0, map);
  if (c.has_error()) throw std::invalid_argument("colorMap: " + c.geterror());
  return detail::rgbOf(c);
}

}  // namespace oiio

}  // namespace render
