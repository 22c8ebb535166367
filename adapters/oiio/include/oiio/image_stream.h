// An image file written band by band, the encoding on a thread of its own: the producer
// computes the next rows while the encoder compresses the previous ones (mdfbake pits:
// the encoder is then the floor of the run time, not encoder plus generator).
// Same formats, pixel types, metadata and atomic replacement as writeImage (image_io.h);
// the bytes are those writeImage writes for the same pixels.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "files/atomic_file.h"
#include "oiio/image_io.h"

namespace render {

struct ImageHeader {
  int width = 0, height = 0, channels = 0;
  std::vector<std::string> channelNames;          // empty: OIIO's defaults
  std::map<std::string, std::string> attributes;  // string metadata
};

class ImageRowWriter {
 public:
  // Opens a temporary file beside `path` through the file layer (atomic_file.h; the
  // format follows path's extension) and starts the encoder thread. Throws
  // std::runtime_error naming `path` (a refused destination, OpenImageIO's message).
  ImageRowWriter(const std::filesystem::path& path, const ImageHeader& header,
                 const WriteOptions& options = {});
  // Without finish(): stops the encoder and removes the temporary; `path` is untouched.
  // Write errors (a full disk) surface in write() or finish() with the OS error.
  ~ImageRowWriter();
  ImageRowWriter(const ImageRowWriter&) = delete;
  ImageRowWriter& operator=(const ImageRowWriter&) = delete;

  // Queues rows [y, y + rows): rows·width·channels floats, row-major, the next rows of
  // the image (bands come in order). Blocks while two bands wait to be encoded. Throws
  // the encoder's error, if it had one.
  void write(int y, int rows, std::vector<float> pixels);
  // Waits for the encoder, closes the file and renames it over `path`. Throws on any
  // error (then `path` is untouched), or when fewer rows than the height were written.
  void finish();
  // The same, but the written file joins `set` and goes into place at set.commit().
  void finish(OutputSet& set);

 private:
  void finishWriting();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace render
