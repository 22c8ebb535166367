// Internal to adapters/oiio: OpenImageIO encoders that write through an AtomicFile, shared by
// writeImage (image_io.cpp) and ImageRowWriter (image_stream.cpp).
#pragma once

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>

#include <atomic>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "files/atomic_file.h"
#include "oiio/image_io.h"

namespace render::detail {

namespace OIIO = OIIO_NAMESPACE;

OIIO::TypeDesc toTypeDesc(PixelType t);

// An OpenImageIO output proxy onto an AtomicFile: the encoder's bytes go through the file
// layer's checked writes, so a full disk is an error even where the codec (libpng)
// ignores its own write errors. The first error is kept and rethrown by rethrowIfFailed.
class AtomicFileProxy final : public OIIO::Filesystem::IOProxy {
 public:
  explicit AtomicFileProxy(AtomicFile& file);
  const char* proxytype() const override { return "mdfbake-atomic"; }
  size_t write(const void* buf, size_t size) override;
  size_t pwrite(const void* buf, size_t size, int64_t offset) override;
  size_t size() const override { return size_t(file_.size()); }
  // From now on bytes are accepted and dropped (an abandoned file about to be removed).
  void discardFromNow() { discard_ = true; }
  bool failed() const;
  void rethrowIfFailed() const;

 private:
  AtomicFile& file_;
  mutable std::mutex mutex_;
  std::exception_ptr error_;
  std::atomic<bool> discard_{false};
};

// An opened encoder for `path`'s format writing into `proxy` (the spec from the header
// fields and options, no time stamp). Throws std::runtime_error naming `path`.
std::unique_ptr<OIIO::ImageOutput> openOutput(const std::filesystem::path& path,
                                              AtomicFileProxy& proxy, int width, int height,
                                              int channels,
                                              const std::vector<std::string>& channelNames,
                                              const std::map<std::string, std::string>& attributes,
                                              const WriteOptions& options);

// The first three channels of an OpenImageIO buffer, as float RGB.
FloatImage rgbOf(const OIIO::ImageBuf& buffer);

// Throws the proxy's error (it names the OS error) or else the encoder's.
[[noreturn]] void throwOutputError(const std::filesystem::path& path, const AtomicFileProxy& proxy,
                                   OIIO::ImageOutput& out);

}  // namespace render::detail
