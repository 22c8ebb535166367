// The discrete Fourier transforms of fourier.h, by OpenImageIO's ImageBufAlgo::fft/ifft.
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <stdexcept>
#include <string>

#include "oiio_backend.h"

namespace render::oiio {

std::vector<float> fft(const std::vector<float>& real, int width, int height) {
  OIIO::ImageBuf src(OIIO::ImageSpec(width, height, 1, OIIO::TypeDesc::FLOAT),
                     const_cast<float*>(real.data()));
  const OIIO::ImageBuf dst = OIIO::ImageBufAlgo::fft(src);
  if (dst.has_error()) throw std::runtime_error("fft: " + dst.geterror());
  std::vector<float> out(2 * size_t(width) * size_t(height));
  dst.get_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, 2), OIIO::TypeDesc::FLOAT, out.data());
  return out;
}

std::vector<float> ifft(const std::vector<float>& complex, int width, int height) {
  OIIO::ImageBuf src(OIIO::ImageSpec(width, height, 2, OIIO::TypeDesc::FLOAT),
                     const_cast<float*>(complex.data()));
  const OIIO::ImageBuf dst = OIIO::ImageBufAlgo::ifft(src);
  if (dst.has_error()) throw std::runtime_error("ifft: " + dst.geterror());
  std::vector<float> out(size_t(width) * size_t(height));
  dst.get_pixels(OIIO::ROI(0, width, 0, height, 0, 1, 0, 1), OIIO::TypeDesc::FLOAT, out.data());
  return out;
}

}  // namespace render::oiio
