// Image files through OpenImageIO: the one place mdfbake reads and writes pixels.
// OpenImageIO sits behind adapters/oiio/src/oiio_backend.h; the mdfbake program loads it on
// first use, the tests link it (see there why).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace render {

class OutputSet;

enum class PixelType { Float, Half, UInt8, UInt16 };

// A float image in memory, row-major, row 0 at the top, channels interleaved.
struct FloatImage {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;
  std::vector<std::string> channelNames;          // empty: OIIO's defaults (R, G, B, A, ...)
  std::map<std::string, std::string> attributes;  // string metadata, e.g. "mdfbake:variant"
};

struct WriteOptions {
  PixelType type = PixelType::Float;
  std::string compression = "zip";  // EXR: "zip" or "piz" (lossless); ignored elsewhere
  // PNG: zlib's level, 1 (fastest) to 9 (smallest); 0 leaves OpenImageIO's (6).
  int pngLevel = 0;
};

// Writes through the file layer (atomic_file.h: temporary, checked writes, fsync,
// rename); the format follows the extension. The encoder writes into the temporary
// through an OpenImageIO IOProxy whose every write is checked, because libpng does not
// report write errors. Throws std::runtime_error naming `path` and the OS error (or
// OpenImageIO's message), leaving `path` untouched.
void writeImage(const std::filesystem::path& path, const FloatImage& image,
                const WriteOptions& options = {});
// The same, as a member of `set`: in place only at set.commit().
void writeImage(OutputSet& set, const std::filesystem::path& path, const FloatImage& image,
                const WriteOptions& options = {});

// What readImage accepts, checked from the header before any pixel is decoded.
struct ReadLimits {
  int64_t maxPixels = int64_t(16384) * 16384;  // width x height
  int maxSide = 65536;                         // width, height
  int maxChannels = 8;
  int64_t maxValues = int64_t(1) << 30;  // width x height x channels (4 GiB as float)
};
// The limits in force: ReadLimits' defaults, with MDFBAKE_MAX_IMAGE_PIXELS (a pixel count,
// or WxH) and MDFBAKE_MAX_IMAGE_CHANNELS from the environment when set (read once; a value
// that does not parse is ignored), or the last setReadLimits().
ReadLimits readLimits();
void setReadLimits(const ReadLimits& limits);

struct ReadOptions {
  bool allowNonFinite = false;  // false: a NaN or infinite pixel is an error
};

// Reads a file mdfbake may not have written (a user's normal map, environment, LUT)
// into float, with every string attribute. The format is told by the file's first bytes
// (PNG, OpenEXR, TIFF, JPEG, Radiance HDR; only that reader is run, whatever the
// extension). Refuses, before decoding: a path that is not a regular file (FIFO, device,
// directory; opened without blocking), another format, a deep or volume image, and an
// image over readLimits(). OpenImageIO's "limits:imagesize_MB" and
// OpenEXR's maximum image and tile sizes are set to match. Refuses a file cut short (a
// decoder's error, a short strip, a PNG without its IEND) and non-finite pixels unless
// options allow them. Throws InputError (render/input_file.h; a std::runtime_error)
// naming `path` and what is wrong.
FloatImage readImage(const std::filesystem::path& path, const ReadOptions& options = {});

// readImage's pixels handed on in bands of rows, in order, without the whole image as
// float in memory: for a reader that turns each band into something else as it comes.
struct ImageBands {
  std::function<void(int width, int height, int channels)> start;  // once, before any band
  // Rows [y, y + rows): rows·width·channels floats, valid during the call.
  std::function<void(int y, int rows, const float* pixels)> band;
  int rows = 64;  // rows a band, the last shorter (a tiled file: the whole image, one band)
};
// readImage's checks and refusals; a decoder's error or a non-finite pixel in a band is
// thrown after the bands above it have been handed on.
void readImageBands(const std::filesystem::path& path, const ImageBands& bands,
                    const ReadOptions& options = {});

// readImage's decoder on bytes in memory (the fuzz targets): PNG, OpenEXR or TIFF;
// `name` names the data in errors.
FloatImage readImageFromMemory(const void* data, size_t size, const std::string& name,
                               const ReadOptions& options = {});

// The bytes of `image` encoded as a file of `format` ("png", "exr", ...) would hold: for
// images embedded in another file (a data: URI in HTML). Throws std::runtime_error.
std::vector<uint8_t> encodeImageToMemory(const FloatImage& image, const std::string& format,
                                         const WriteOptions& options = {});

// `values` (width x height, row-major, in [0, 1]) through one of OpenImageIO's named colour
// maps ("inferno", "viridis", ...) into RGB.
FloatImage colorMap(const std::vector<float>& values, int width, int height,
                    const std::string& map = "inferno");

}  // namespace render
