#include "oiio/image_stream.h"

#include "oiio_backend.h"

namespace render {

struct ImageRowWriter::Impl {
  std::unique_ptr<oiio::RowWriter> writer;
};

ImageRowWriter::ImageRowWriter(const std::filesystem::path& path, const ImageHeader& header,
                               const WriteOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->writer = oiio::backend().openRowWriter(path, header, options);
}

ImageRowWriter::~ImageRowWriter() = default;

void ImageRowWriter::write(int y, int rows, std::vector<float> pixels) {
  impl_->writer->write(y, rows, std::move(pixels));
}

void ImageRowWriter::finishWriting() {
  impl_->writer->finish();
}

void ImageRowWriter::finish() {
  finishWriting();
  impl_->writer->file().commit();
}

void ImageRowWriter::finish(OutputSet& set) {
  finishWriting();
  set.adopt(std::move(impl_->writer->file()));
}

}  // namespace render
