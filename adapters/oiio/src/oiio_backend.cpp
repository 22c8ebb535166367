// The table of oiio_backend.h, the module's entry point.
#include "oiio_backend.h"

extern "C" const render::oiio::Backend* mdfbake_oiio_backend() {
  namespace o = render::oiio;
  static const o::Backend table{o::kAbi,
                                o::readImage,
                                o::readImageFromMemory,
                                o::encodeImage,
                                o::encodeImageToMemory,
                                o::readLimits,
                                o::setReadLimits,
                                o::colorMap,
                                o::openRowWriter,
                                o::makeContactSheet,
                                o::rasterize,
                                o::writeMipmappedExr,
                                o::fft,
                                o::ifft,
                                o::readImageBands};
  return &table;
}
