#include "render/image_stream.h"

#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <system_error>
#include <thread>

namespace render {

namespace OIIO = OIIO_NAMESPACE;
namespace fs = std::filesystem;

namespace {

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

// As atomic_file.cpp's: a hidden name in the destination's directory that keeps the
// extension (OpenImageIO picks the format by it).
fs::path temporaryBeside(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  fs::path tmp = path;
  tmp.replace_filename("." + path.stem().string() + ".tmp" + std::to_string(::getpid()) + "-s" +
                       std::to_string(counter++) + path.extension().string());
  return tmp;
}

struct Band {
  int y = 0, rows = 0;
  std::vector<float> pixels;
};

}  // namespace

struct ImageRowWriter::Impl {
  fs::path path, tmp;
  ImageHeader header;
  std::unique_ptr<OIIO::ImageOutput> out;
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<Band> queue;
  bool closing = false, aborting = false, finished = false;
  std::exception_ptr error;
  int nextRow = 0;      // rows queued so far
  int encodedRows = 0;  // rows the encoder has written (its thread only, until joined)
  std::thread encoder;

  void encode() {
    for (;;) {
      Band band;
      {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return !queue.empty() || closing || aborting; });
        if (aborting || (queue.empty() && closing)) return;
        band = std::move(queue.front());
        queue.pop_front();
      }
      changed.notify_all();  // room in the queue
      if (!out->write_scanlines(band.y, band.y + band.rows, 0, OIIO::TypeDesc::FLOAT,
                                band.pixels.data())) {
        std::lock_guard lock(mutex);
        error = std::make_exception_ptr(std::runtime_error(path.string() + ": " + out->geterror()));
        aborting = true;
        changed.notify_all();
        return;
      }
      encodedRows += band.rows;
    }
  }

  void stop(bool abort) {
    {
      std::lock_guard lock(mutex);
      (abort ? aborting : closing) = true;
    }
    changed.notify_all();
    if (encoder.joinable()) encoder.join();
  }
};

ImageRowWriter::ImageRowWriter(const fs::path& path, const ImageHeader& header,
                               const WriteOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.tmp = temporaryBeside(path);
  m.header = header;
  if (!path.parent_path().empty()) fs::create_directories(path.parent_path());
  m.out = OIIO::ImageOutput::create(path.string());
  if (!m.out) throw std::runtime_error(path.string() + ": " + OIIO::geterror());
  OIIO::ImageSpec spec(header.width, header.height, header.channels, toTypeDesc(options.type));
  if (!header.channelNames.empty()) spec.channelnames = header.channelNames;
  spec.attribute("compression", options.compression);
  spec.attribute("DateTime", "");  // as writeImage: no time stamp, byte-identical reruns
  for (const auto& [key, value] : header.attributes) spec.attribute(key, value);
  if (!m.out->open(m.tmp.string(), spec)) {
    std::error_code ignored;
    fs::remove(m.tmp, ignored);
    throw std::runtime_error(path.string() + ": " + m.out->geterror());
  }
  m.encoder = std::thread([&m] { m.encode(); });
}

ImageRowWriter::~ImageRowWriter() {
  if (!impl_ || impl_->finished) return;
  Impl& m = *impl_;
  m.stop(true);
  // libpng prints "No IDATs written into file" when a PNG is closed before zlib has
  // emitted any data (it does at 8 KiB of output). Feed it 64 KiB of incompressible
  // rows, or the rest of the image if that is less; the file is removed below anyway.
  if (!m.error) {
    const size_t rowFloats = size_t(m.header.width) * size_t(m.header.channels);
    const int rows =
        int(std::min<size_t>(size_t(m.header.height - m.encodedRows), 65536 / rowFloats + 1));
    std::vector<float> noise(rowFloats);
    uint32_t state = 12345;
    for (float& v : noise) v = float((state = state * 1664525u + 1013904223u) >> 8) * 0x1.0p-24f;
    for (int r = 0; r < rows; ++r)
      if (!m.out->write_scanline(m.encodedRows + r, 0, OIIO::TypeDesc::FLOAT, noise.data())) break;
  }
  m.out->close();
  std::error_code ignored;
  fs::remove(impl_->tmp, ignored);
}

void ImageRowWriter::write(int y, int rows, std::vector<float> pixels) {
  Impl& m = *impl_;
  if (y != m.nextRow || rows < 1 || y + rows > m.header.height ||
      pixels.size() != size_t(rows) * size_t(m.header.width) * size_t(m.header.channels))
    throw std::logic_error("ImageRowWriter::write: rows out of order or of the wrong size");
  std::unique_lock lock(m.mutex);
  m.changed.wait(lock, [&] { return m.queue.size() < 2 || m.aborting; });
  if (m.error) std::rethrow_exception(m.error);
  m.queue.push_back({y, rows, std::move(pixels)});
  m.nextRow = y + rows;
  lock.unlock();
  m.changed.notify_all();
}

void ImageRowWriter::finish() {
  Impl& m = *impl_;
  m.stop(false);
  if (m.error) std::rethrow_exception(m.error);
  if (m.nextRow != m.header.height)
    throw std::logic_error("ImageRowWriter::finish: " + std::to_string(m.nextRow) + " of " +
                           std::to_string(m.header.height) + " rows written");
  if (!m.out->close()) throw std::runtime_error(m.path.string() + ": " + m.out->geterror());
  fs::rename(m.tmp, m.path);
  m.finished = true;
}

}  // namespace render
