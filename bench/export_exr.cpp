// A whole-process counterpart of `maketx` for the side-by-side timing of bench_export's
// exr/ and maketx/ rows (docs/benchmarks.md, section "export"):
//   export_exr --make-input IN.exr   writes bench_export's 4096² fig4-brushed normal map
//                                    (32-bit float RGB, zip)
//   export_exr IN.exr OUT.exr        reads IN, makes its normal mips (box), writes OUT as
//                                    a tiled mip-mapped EXR (half, zip, 64² tiles), the
//                                    file maketx -d half --compression zip --tile 64 64
//                                    --filter box --wrap periodic writes
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <numbers>
#include <string>

#include "scratch/generate.h"
#include "scratch/mips.h"
#include "scratch/raster.h"
#include "texture/texture_export.h"

namespace {

int makeInput(const std::string& path) {
  scratch::PitDistribution d;
  d.radius = {0.002, 0.004, false};
  d.depth = {0.5, 1, false};
  d.stretch = {25, 60, false};
  d.orientation = scratch::Orientation::Brushed;
  d.jitter = {-2 * std::numbers::pi / 180, 2 * std::numbers::pi / 180, false};
  scratch::GenerateOptions g;
  g.count = 500;
  const scratch::PitField field(scratch::generatePits(d, g));
  scratch::RasterOptions o;
  o.width = o.height = 4096;
  o.samples = 2;
  o.wantHeight = false;
  const scratch::RasterMaps m = scratch::rasterize(field, o);
  auto out = OIIO::ImageOutput::create(path);
  OIIO::ImageSpec spec(m.width, m.rows, 3, OIIO::TypeDesc::FLOAT);
  spec.attribute("compression", "zip");
  if (!out || !out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, m.normal.data()) ||
      !out->close()) {
    std::fprintf(stderr, "export_exr: cannot write %s\n", path.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--make-input") return makeInput(argv[2]);
  if (argc != 3) {
    std::fprintf(stderr, "usage: export_exr --make-input IN.exr | export_exr IN.exr OUT.exr\n");
    return 2;
  }
  auto in = OIIO::ImageInput::open(argv[1]);
  if (!in || in->spec().nchannels < 3) {
    std::fprintf(stderr, "export_exr: cannot read a 3-channel image from %s\n", argv[1]);
    return 1;
  }
  scratch::SurfaceMap base;
  base.width = in->spec().width;
  base.height = in->spec().height;
  base.normal.resize(size_t(base.width) * size_t(base.height) * 3);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, base.normal.data())) {
    std::fprintf(stderr, "export_exr: %s\n", in->geterror().c_str());
    return 1;
  }
  in->close();
  const auto levels = scratch::surfaceMips(std::move(base));
  render::MipChainView views;
  for (const auto& l : levels) views.push_back({l.width, l.height, 3, l.normal.data()});
  try {
    render::writeMipmappedExr(argv[2], views);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "export_exr: %s\n", e.what());
    return 1;
  }
  return 0;
}
