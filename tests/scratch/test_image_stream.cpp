// oiio/image_stream.h: band-by-band writing gives writeImage's bytes, and an
// abandoned writer leaves nothing behind.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli_harness.h"
#include "oiio/image_io.h"
#include "oiio/image_stream.h"

namespace {

namespace fs = std::filesystem;

render::FloatImage gradient(int w, int h, int c) {
  render::FloatImage im;
  im.width = w;
  im.height = h;
  im.channels = c;
  im.pixels.resize(size_t(w) * h * c);
  for (size_t k = 0; k < im.pixels.size(); ++k) im.pixels[k] = float((k * 7919) % 1000) / 999.0f;
  im.attributes = {{"mdfbake:test", "yes"}, {"ImageDescription", "a gradient"}};
  return im;
}

TEST(ImageStream, BandsGiveTheBytesOfWriteImage) {
  const fs::path dir = testing_cli::scratchDir("image-stream");
  const render::FloatImage im = gradient(70, 53, 3);
  for (const auto& [name, type] : {std::pair{"a.png", render::PixelType::UInt16},
                                   {"a.tif", render::PixelType::UInt16},
                                   {"a.exr", render::PixelType::Half},
                                   {"b.png", render::PixelType::UInt8}}) {
    render::writeImage(dir / ("whole-" + std::string(name)), im, {type, "zip"});
    render::ImageHeader h{im.width, im.height, im.channels, {}, im.attributes};
    render::ImageRowWriter w(dir / ("bands-" + std::string(name)), h, {type, "zip"});
    for (int y = 0; y < im.height; y += 20) {
      const int rows = std::min(20, im.height - y);
      const auto* p = im.pixels.data() + size_t(y) * im.width * im.channels;
      w.write(y, rows, std::vector<float>(p, p + size_t(rows) * im.width * im.channels));
    }
    w.finish();
    EXPECT_EQ(testing_cli::readFile(dir / ("bands-" + std::string(name))),
              testing_cli::readFile(dir / ("whole-" + std::string(name))))
        << name;
  }
}

TEST(ImageStream, AnAbandonedWriterLeavesNoFile) {
  const fs::path dir = testing_cli::scratchDir("image-stream-abort");
  const render::FloatImage im = gradient(40, 40, 1);
  {
    render::ImageRowWriter w(dir / "x.exr", {40, 40, 1, {"Y"}, {}},
                             {render::PixelType::Float, "zip"});
    w.write(0, 10, std::vector<float>(im.pixels.begin(), im.pixels.begin() + 400));
  }
  EXPECT_TRUE(fs::is_empty(dir));
  render::ImageRowWriter w(dir / "y.exr", {40, 40, 1, {"Y"}, {}},
                           {render::PixelType::Float, "zip"});
  w.write(0, 10, std::vector<float>(400, 0.5f));
  EXPECT_THROW(w.write(20, 10, std::vector<float>(400, 0.5f)), std::logic_error);  // out of order
  EXPECT_THROW(w.finish(), std::logic_error);                                      // rows missing
  EXPECT_FALSE(fs::exists(dir / "y.exr"));
}

}  // namespace
