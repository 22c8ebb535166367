// Image files through OpenImageIO: the one place mdfbake reads and writes pixels.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace render {

enum class PixelType { Float, Half, UInt8, UInt16 };

// A float image in memory, row-major, row 0 at the top, channels interleaved.
struct FloatImage {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;
  std::vector<std::string> channelNames;  // empty: OIIO's defaults (R, G, B, A, ...)
  std::map<std::string, std::string> attributes;  // string metadata, e.g. "mdfbake:variant"
};

struct WriteOptions {
  PixelType type = PixelType::Float;
  std::string compression = "zip";  // EXR: "zip" or "piz" (lossless); ignored elsewhere
};

// Writes atomically (atomic_file.h); the format follows the extension. Throws
// std::runtime_error with OpenImageIO's message on failure, leaving `path` untouched.
void writeImage(const std::filesystem::path& path, const FloatImage& image,
                const WriteOptions& options = {});

// Reads any format OpenImageIO knows into float, with every string attribute.
FloatImage readImage(const std::filesystem::path& path);

}  // namespace render
