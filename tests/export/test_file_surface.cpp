// A [normal_map] file as the export's surface, made only as far as the outputs need: a
// KTX2-only export draws no slope moments and writes the bytes of one made with them; the
// file's rows come in bands (render::readImageBands) holding readImage's pixels, a
// non-finite pixel named at its row in the whole image.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "../cli/cli_harness.h"
#include "bake/export.h"
#include "bake/pits.h"
#include "bake/surface.h"
#include "oiio/image_io.h"
#include "scene/scene.h"

namespace {

namespace fs = std::filesystem;
using testing_cli::readFile;
using testing_cli::scratchDir;

bake::ExportRequest fileRequest(const fs::path& dir) {
  bake::ExportRequest r;
  r.scene = scene::parseScene("[material]\nex = 300\ney = 8\n[normal_map]\nfile = \"artist.png\"\n",
                              "s.toml", dir);
  r.targetDir = dir;
  return r;
}

// A 16-bit PNG normal map of generated pits, 40 x 150 texels (150 rows: three bands of 64).
fs::path artistMap(const fs::path& dir) {
  const scene::Scene s = scene::parseScene(
      "[normal_map.pits]\ncount = 40\nradius = [0.03, 0.08]\ndepth = [0.3, 0.8]\n"
      "size = \"40x150\"\nbits = 16\nseed = 5\n",
      "p.toml", dir);
  bake::PitsRequest p;
  p.pits = s.pits->resolved;
  p.normalMap = dir / "artist.png";
  bake::runPits(p, bake::Progress::none());
  return p.normalMap;
}

}  // namespace

// The KTX2 alone asks no moments of the surface; with a roughness map beside it, it does,
// and the KTX2's bytes are the same either way.
TEST(FileSurface, AKtx2OnlyExportDrawsNoMomentsAndWritesTheSameBytes) {
  const fs::path dir = scratchDir("export-file-surface");
  artistMap(dir);
  bake::ExportRequest alone = fileRequest(dir);
  alone.normalKtx2 = dir / "alone.ktx2";
  EXPECT_FALSE(bake::exportChannels(alone).moments);
  bake::ExportRequest withLobes = fileRequest(dir);
  withLobes.normalKtx2 = dir / "with.ktx2";
  withLobes.roughnessMap = dir / "rough.png";
  EXPECT_TRUE(bake::exportChannels(withLobes).moments);

  // The shared source as a bake makes it: drawn without moments for the KTX2 alone.
  bake::SurfaceSource source(dir / "artist.png", false);
  source.need(bake::exportChannels(alone));
  const auto drawn = source.drawn(bake::Progress::none());
  EXPECT_TRUE(drawn->maps.moments.empty());
  EXPECT_EQ(drawn->maps.normal.size(), size_t(3 * 40 * 150));

  bake::runExport(alone, bake::Progress::none());
  bake::runExport(withLobes, bake::Progress::none());
  const std::string a = readFile(alone.normalKtx2), b = readFile(withLobes.normalKtx2);
  ASSERT_GT(a.size(), size_t(40 * 150));  // BC5: a byte a texel, and the mips
  EXPECT_TRUE(a == b);
}

// The normals read without moments are those read with them.
TEST(FileSurface, TheNormalsDoNotDependOnTheMoments) {
  const fs::path dir = scratchDir("export-file-normals");
  const fs::path map = artistMap(dir);
  for (const bool directx : {false, true}) {
    const scratch::RasterMaps with = bake::readNormalTexels(map, directx, true),
                              without = bake::readNormalTexels(map, directx, false);
    EXPECT_EQ(with.moments.size(), size_t(5 * 40 * 150));
    EXPECT_TRUE(without.moments.empty());
    EXPECT_TRUE(with.normal == without.normal) << directx;
  }
}

// The bands cover the image in order and hold readImage's pixels; a NaN in the third
// band is named at its row in the image.
TEST(FileSurface, TheBandsHoldReadImagesPixels) {
  const fs::path dir = scratchDir("export-file-bands");
  render::FloatImage img;
  img.width = 3;
  img.height = 150;
  img.channels = 4;
  for (int k = 0; k < img.width * img.height * img.channels; ++k)
    img.pixels.push_back(float(k % 997) / 997);
  render::writeImage(dir / "m.exr", img, {render::PixelType::Float, "zip"});
  std::vector<float> got;
  std::vector<int> starts;
  render::ImageBands bands;
  bands.start = [&](int w, int h, int c) {
    EXPECT_EQ(w, 3);
    EXPECT_EQ(h, 150);
    EXPECT_EQ(c, 4);
  };
  bands.band = [&](int y, int rows, const float* px) {
    EXPECT_EQ(y, int(got.size() / 12));
    starts.push_back(y);
    got.insert(got.end(), px, px + size_t(rows) * 12);
  };
  render::readImageBands(dir / "m.exr", bands);
  EXPECT_EQ(starts, (std::vector<int>{0, 64, 128}));
  EXPECT_TRUE(got == render::readImage(dir / "m.exr").pixels);

  img.pixels[(140 * 3 + 2) * 4 + 1] = std::numeric_limits<float>::quiet_NaN();
  render::writeImage(dir / "nan.exr", img, {render::PixelType::Float, "zip"});
  bands.band = [](int, int, const float*) {};
  try {
    render::readImageBands(dir / "nan.exr", bands);
    FAIL() << "a NaN was handed on";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("NaN at pixel (2, 140) channel 1"), std::string::npos)
        << e.what();
  }
}
