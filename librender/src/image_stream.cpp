#include "render/image_stream.h"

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

#include "image_output.h"
#include "render/atomic_file.h"

namespace render {

namespace OIIO = OIIO_NAMESPACE;
namespace fs = std::filesystem;

namespace {

struct Band {
  int y = 0, rows = 0;
  std::vector<float> pixels;
};

}  // namespace

struct ImageRowWriter::Impl {
  fs::path path;
  ImageHeader header;
  std::optional<AtomicFile> file;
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
};

ImageRowWriter::ImageRowWriter(const fs::path& path, const ImageHeader& header,
                               const WriteOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.header = header;
  m.file.emplace(path);
  m.proxy.emplace(*m.file);
  m.out = detail::openOutput(path, *m.proxy, header.width, header.height, header.channels,
                             header.channelNames, header.attributes, options);
  m.encoder = std::thread([&m] { m.encode(); });
}

ImageRowWriter::~ImageRowWriter() {
  if (!impl_ || impl_->finished || !impl_->out) return;
  Impl& m = *impl_;
  m.stop(true);
  // libpng prints "No IDATs written into file" when a PNG is closed before zlib has
  // emitted any data (it does at 8 KiB of output). Feed it 64 KiB of incompressible
  // rows, or the rest of the image if that is less; the proxy drops the bytes, and the
  // AtomicFile removes its temporary.
  m.proxy->discardFromNow();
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

void ImageRowWriter::finishWriting() {
  Impl& m = *impl_;
  m.stop(false);
  if (m.error) std::rethrow_exception(m.error);
  if (m.nextRow != m.header.height)
    throw std::logic_error("ImageRowWriter::finish: " + std::to_string(m.nextRow) + " of " +
                           std::to_string(m.header.height) + " rows written");
  if (!m.out->close()) detail::throwOutputError(m.path, *m.proxy, *m.out);
  m.proxy->rethrowIfFailed();  // libpng reports nothing of a failed write
  m.finished = true;
}

void ImageRowWriter::finish() {
  finishWriting();
  impl_->file->commit();
}

void ImageRowWriter::finish(OutputSet& set) {
  finishWriting();
  set.adopt(std::move(*impl_->file));
}

}  // namespace render
