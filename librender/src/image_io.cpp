#include "render/image_io.h"

#include <OpenImageIO/imageio.h>

#include <stdexcept>

#include "render/atomic_file.h"

namespace render {

namespace OIIO = OIIO_NAMESPACE;

namespace {

OIIO::TypeDesc toTypeDesc(PixelType t) {
  switch (t) {
    case PixelType::Float: return OIIO::TypeDesc::FLOAT;
    case PixelType::Half: return OIIO::TypeDesc::HALF;
    case PixelType::UInt8: return OIIO::TypeDesc::UINT8;
    case PixelType::UInt16: return OIIO::TypeDesc::UINT16;
  }
  return OIIO::TypeDesc::FLOAT;
}

}  // namespace

void writeImage(const std::filesystem::path& path, const FloatImage& image,
                const WriteOptions& options) {
  if (image.pixels.size() != size_t(image.width) * image.height * image.channels)
    throw std::logic_error("writeImage: pixel count does not match the size");
  writeAtomically(path, [&](const std::filesystem::path& tmp) {
    // The plugin is chosen by the final name; the temporary keeps the extension anyway.
    auto out = OIIO::ImageOutput::create(path.string());
    if (!out) throw std::runtime_error(path.string() + ": " + OIIO::geterror());
    OIIO::ImageSpec spec(image.width, image.height, image.channels, toTypeDesc(options.type));
    if (!image.channelNames.empty()) spec.channelnames = image.channelNames;
    spec.attribute("compression", options.compression);
    // OpenImageIO stamps the current time (EXR capDate, TIFF DateTime) unless the spec
    // has one; an empty one keeps outputs byte-identical from run to run.
    spec.attribute("DateTime", "");
    for (const auto& [key, value] : image.attributes) spec.attribute(key, value);
    if (!out->open(tmp.string(), spec))
      throw std::runtime_error(path.string() + ": " + out->geterror());
    if (!out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data()))
      throw std::runtime_error(path.string() + ": " + out->geterror());
    if (!out->close()) throw std::runtime_error(path.string() + ": " + out->geterror());
  });
}

FloatImage readImage(const std::filesystem::path& path) {
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) throw std::runtime_error(path.string() + ": " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  FloatImage image;
  image.width = spec.width;
  image.height = spec.height;
  image.channels = spec.nchannels;
  image.channelNames = spec.channelnames;
  image.pixels.resize(size_t(image.width) * image.height * image.channels);
  if (!in->read_image(0, 0, 0, image.channels, OIIO::TypeDesc::FLOAT, image.pixels.data()))
    throw std::runtime_error(path.string() + ": " + in->geterror());
  for (const OIIO::ParamValue& p : spec.extra_attribs)
    if (p.type() == OIIO::TypeDesc::STRING) image.attributes[p.name().string()] = p.get_string();
  in->close();
  return image;
}

}  // namespace render
