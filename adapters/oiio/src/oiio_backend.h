// Internal to adapters/oiio: every call into OpenImageIO, as one table of functions.
// OpenImageIO on Debian 12 needs 260 shared libraries, whose relocation costs about
// 0.3 s at every start of a process (docs/benchmarks.md, "start-up"); a bake with
// nothing to do touches no pixel. So the mdfbake program builds the *_oiio.cpp files as
// a module (mdfbake-oiio.so) and loads it on first use (oiio_backend_loader.cpp), while
// tests and benchmarks link them in (oiio_backend_direct.cpp). The public functions of
// image_io.h, image_stream.h, contact_sheet.h, canvas.h, texture_export.h and fourier.h
// forward here.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "files/atomic_file.h"
#include "oiio/canvas.h"
#include "oiio/contact_sheet.h"
#include "oiio/image_io.h"
#include "oiio/image_stream.h"
#include "oiio/mipmapped_exr.h"

namespace render::oiio {

// An image encoder fed band by band (image_stream.h) into a temporary it owns.
class RowWriter {
 public:
  virtual ~RowWriter() = default;  // unfinished: the temporary is removed
  virtual void write(int y, int rows, std::vector<float> pixels) = 0;
  // Closes the encoder; the temporary is then file(), complete and not yet committed.
  virtual void finish() = 0;
  virtual AtomicFile& file() = 0;
};

struct Backend {
  int abi;  // kAbi of the build that made the table
  FloatImage (*readImage)(const std::filesystem::path&, const ReadOptions&);
  FloatImage (*readImageFromMemory)(const void*, size_t, const std::string&, const ReadOptions&);
  void (*encodeImage)(AtomicFile&, const FloatImage&, const WriteOptions&);
  std::vector<uint8_t> (*encodeImageToMemory)(const FloatImage&, const std::string&,
                                              const WriteOptions&);
  ReadLimits (*readLimits)();
  void (*setReadLimits)(const ReadLimits&);
  FloatImage (*colorMap)(const std::vector<float>&, int, int, const std::string&);
  std::unique_ptr<RowWriter> (*openRowWriter)(const std::filesystem::path&, const ImageHeader&,
                                              const WriteOptions&);
  FloatImage (*makeContactSheet)(const std::vector<ContactSheetCell>&, int, const std::string&,
                                 const std::filesystem::path&, std::string*);
  FloatImage (*rasterize)(const Canvas&, const std::filesystem::path&, bool*);
  void (*writeMipmappedExr)(AtomicFile&, const MipChainView&, const ExrOptions&);
  std::vector<float> (*fft)(const std::vector<float>&, int, int);
  std::vector<float> (*ifft)(const std::vector<float>&, int, int);
  void (*readImageBands)(const std::filesystem::path&, const ImageBands&, const ReadOptions&);
};

// Changes whenever Backend or a type it passes changes: a stale module is refused.
inline constexpr int kAbi = 3;

// The table: linked in, or loaded from the module on the first call (throws
// std::runtime_error saying which file could not be loaded and why).
const Backend& backend();

// The implementations (the *_oiio.cpp files).
FloatImage readImage(const std::filesystem::path&, const ReadOptions&);
void readImageBands(const std::filesystem::path&, const ImageBands&, const ReadOptions&);
FloatImage readImageFromMemory(const void*, size_t, const std::string&, const ReadOptions&);
void encodeImage(AtomicFile&, const FloatImage&, const WriteOptions&);
std::vector<uint8_t> encodeImageToMemory(const FloatImage&, const std::string&,
                                         const WriteOptions&);
ReadLimits readLimits();
void setReadLimits(const ReadLimits&);
FloatImage colorMap(const std::vector<float>&, int, int, const std::string&);
std::unique_ptr<RowWriter> openRowWriter(const std::filesystem::path&, const ImageHeader&,
                                         const WriteOptions&);
FloatImage makeContactSheet(const std::vector<ContactSheetCell>&, int, const std::string&,
                            const std::filesystem::path&, std::string*);
FloatImage rasterize(const Canvas&, const std::filesystem::path&, bool*);
void writeMipmappedExr(AtomicFile&, const MipChainView&, const ExrOptions&);
// The 2D DFT of a real image (width x height, row-major) as interleaved (re, im), and the
// inverse of such a spectrum, real part (fourier_oiio.cpp).
std::vector<float> fft(const std::vector<float>&, int, int);
std::vector<float> ifft(const std::vector<float>&, int, int);

}  // namespace render::oiio

// The module's one entry point.
extern "C" const render::oiio::Backend* mdfbake_oiio_backend();
