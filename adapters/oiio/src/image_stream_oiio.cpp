// OpenImageIO's side of image_stream.h (oiio_backend.h).
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "files/atomic_file.h"
#include "image_output.h"
#include "oiio_backend.h"

namespace render {

namespace OIIO = OIIO_NAMESPACE;
namespace fs = std::filesystem;

namespace {

struct Band {
  int y = 0, rows = 0;
  std::vector<float> pixels;
};

}  // namespace

namespace oiio {

namespace {

// The encoder of image_stream.h: OpenImageIO's ImageOutput on a thread of its own, fed
// through a queue of at most two bands.
class OiioRowWriter final : public RowWriter {
 public:
  fs::path path;
  ImageHeader header;
  std::optional<AtomicFile> tmp;
  std::optional<detail::AtomicFileProxy> proxy;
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
        try {
          detail::throwOutputError(path, *proxy, *out);
        } catch (...) {
          error = std::current_exception();
        }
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

  OiioRowWriter(const fs::path& p, const ImageHeader& h, const WriteOptions& options) {
    path = p;
    header = h;
    tmp.emplace(p);
    proxy.emplace(*tmp);
    out = detail::openOutput(p, *proxy, h.width, h.height, h.channels, h.channelNames, h.attributes,
                             options);
    encoder = std::thread([this] { encode(); });
  }

  ~OiioRowWriter() override {
    if (finished || !out) return;
    stop(true);
    // libpng prints "No IDATs written into file" when a PNG is closed before zlib has
    // emitted any data (it does at 8 KiB of output). Feed it 64 KiB of incompressible
    // rows, or the rest of the image if that is less; the proxy drops the bytes, and the
    // AtomicFile removes its temporary.
    proxy->discardFromNow();
    if (!error) {
      const size_t rowFloats = size_t(header.width) * size_t(header.channels);
      const int rows =
          int(std::min<size_t>(size_t(header.height - encodedRows), 65536 / rowFloats + 1));
      std::vector<float> noise(rowFloats);
      uint32_t state = 12345;
      for (float& v : noise) v = float((state = state * 1664525u + 1013904223u) >> 8) * 0x1.0p-24f;
      for (int r = 0; r < rows; ++r)
        if (!out->write_scanline(encodedRows + r, 0, OIIO::TypeDesc::FLOAT, noise.data())) break;
    }
    out->close();
  }

  void write(int y, int rows, std::vector<float> pixels) override {
    if (y != nextRow || rows < 1 || y + rows > header.height ||
        pixels.size() != size_t(rows) * size_t(header.width) * size_t(header.channels))
      throw std::logic_error("ImageRowWriter::write: rows out of order or of the wrong size");
    std::unique_lock lock(mutex);
    changed.wait(lock, [&] { return queue.size() < 2 || aborting; });
    if (error) std::rethrow_exception(error);
    queue.push_back({y, rows, std::move(pixels)});
    nextRow = y + rows;
    lock.unlock();
    changed.notify_all();
  }

  void finish() override {
    stop(false);
    if (error) std::rethrow_exception(error);
    if (nextRow != header.height)
      throw std::logic_error("ImageRowWriter::finish: " + std::to_string(nextRow) + " of " +
                             std::to_string(header.height) + " rows written");
    if (!out->close()) detail::throwOutputError(path, *proxy, *out);
    proxy->rethrowIfFailed();  // libpng reports nothing of a failed write
    finished = true;
  }

  AtomicFile& file() override { return *tmp; }
};

}  // namespace

std::unique_ptr<RowWriter> openRowWriter(const fs::path& path, const ImageHeader& header,
                                         const WriteOptions& options) {
  return std::make_unique<OiioRowWriter>(path, header, options);
}

}  // namespace oiio

}  // namespace render
