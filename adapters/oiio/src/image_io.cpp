// image_io.h's functions: the file layer here, the codecs behind oiio_backend.h.
#include "oiio/image_io.h"

#include "files/atomic_file.h"
#include "oiio_backend.h"

namespace render {

void writeImage(const std::filesystem::path& path, const FloatImage& image,
                const WriteOptions& options) {
  AtomicFile file(path);
  oiio::backend().encodeImage(file, image, options);
  file.commit();
}

void writeImage(OutputSet& set, const std::filesystem::path& path, const FloatImage& image,
                const WriteOptions& options) {
  oiio::backend().encodeImage(set.create(path), image, options);
}

ReadLimits readLimits() {
  return oiio::backend().readLimits();
}

void setReadLimits(const ReadLimits& limits) {
  oiio::backend().setReadLimits(limits);
}

FloatImage readImage(const std::filesystem::path& path, const ReadOptions& options) {
  return oiio::backend().readImage(path, options);
}

void readImageBands(const std::filesystem::path& path, const ImageBands& bands,
                    const ReadOptions& options) {
  oiio::backend().readImageBands(path, bands, options);
}

FloatImage readImageFromMemory(const void* data, size_t size, const std::string& name,
                               const ReadOptions& options) {
  return oiio::backend().readImageFromMemory(data, size, name, options);
}

std::vector<uint8_t> encodeImageToMemory(const FloatImage& image, const std::string& format,
                                         const WriteOptions& options) {
  return oiio::backend().encodeImageToMemory(image, format, options);
}

FloatImage colorMap(const std::vector<float>& values, int width, int height,
                    const std::string& map) {
  return oiio::backend().colorMap(values, width, height, map);
}

}  // namespace render
