// The export stage (bake/export.h) in process and through mdfbake export and mdfbake
// bake: unit normals in every format written (PNG, tiled mip-mapped EXR, KTX2) within the
// format's quantisation, the glTF maps against libscratch's lobes, the glTF material,
// byte identity across thread counts, only what is asked computed, [outputs] and flag
// errors (exit status 2 naming the key), a scene's mesh file in the glTF read back through
// the mesh loader, and the Khronos glTF-Validator on the files (where node and the npm
// package gltf-validator are installed).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Imath/half.h>
#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <glm/glm.hpp>
#include <nlohmann/json.hpp>
#include <numbers>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "../cli/cli_harness.h"
#include "../mesh/mesh_writers.h"
#include "bake/engine.h"
#include "bake/export.h"
#include "bake/surface.h"
#include "bake_in_process.h"
#include "meshio/mesh_file.h"
#include "oiio/image_io.h"
#include "scene/pits_params.h"
#include "scene/scene.h"
#include "scratch/fit.h"
#include "scratch/fit_mips.h"
#include "scratch/generate.h"
#include "scratch/mips.h"
#include "scratch/raster.h"
#include "scratch/roughness.h"

namespace {

namespace fs = std::filesystem;
using testing_cli::readFile;
using testing_cli::run;
using testing_cli::scratchDir;

// A brushed sphere with pits and scratches, small enough to export in a fraction of a
// second. `extra` goes at the end (an [outputs] or [export] table).
std::string sceneText(int bits = 8, const std::string& extra = "") {
  return R"(title = "export test"
[geometry]
shape = "sphere"
segments = 12
[material]
ex = 120
ey = 12
brushing = 20
metal = "copper"
[normal_map]
tiling = [2, 1]
[normal_map.pits]
count = 80
radius = [0.02, 0.05]
depth = [0.3, 0.8]
stretch = [1, 5]
size = 64
samples = 2
seed = 5
bits = )" +
         std::to_string(bits) + "\n" + extra;
}

bake::ExportRequest requestFor(const std::string& text, const fs::path& dir) {
  bake::ExportRequest r;
  r.scene = scene::parseScene(text, "s.toml", dir);
  r.params = bake::ExportParams{};
  if (const auto it = r.scene.stageTables.find("export"); it != r.scene.stageTables.end())
    bake::exportTable().apply(r.params, it->second, "s.toml");
  return r;
}

bake::StageResult exportNow(const bake::ExportRequest& r) {
  return bake::runExport(r, bake::Progress::none());
}

std::vector<uint8_t> bytesOf(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t(b.at(at)) | uint32_t(b.at(at + 1)) << 8 | uint32_t(b.at(at + 2)) << 16 |
         uint32_t(b.at(at + 3)) << 24;
}
uint64_t u64(const std::vector<uint8_t>& b, size_t at) {
  return uint64_t(u32(b, at)) | uint64_t(u32(b, at + 4)) << 32;
}

// Every level of a tiled mip-mapped EXR, as floats (OpenImageIO reads each MIP level).
std::vector<render::FloatImage> exrLevels(const fs::path& file) {
  std::vector<render::FloatImage> out;
  auto in = OIIO::ImageInput::open(file.string());
  EXPECT_TRUE(in) << file;
  if (!in) return out;
  for (int level = 0; in->seek_subimage(0, level); ++level) {
    const OIIO::ImageSpec& spec = in->spec();
    render::FloatImage img;
    img.width = spec.width;
    img.height = spec.height;
    img.channels = spec.nchannels;
    img.pixels.resize(size_t(img.width) * size_t(img.height) * size_t(img.channels));
    EXPECT_TRUE(
        in->read_image(0, level, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data()));
    out.push_back(std::move(img));
  }
  return out;
}

// |n| - 1 of RGB = (n + 1) / 2 texels: the largest, and the share of texels tilted by
// more than 5° (so that a flat map cannot pass).
struct UnitCheck {
  double worst = 0, tilted = 0;
};
UnitCheck unitCheck(const std::vector<float>& rgb) {
  UnitCheck c;
  size_t tilted = 0;
  for (size_t t = 0; t + 2 < rgb.size(); t += 3) {
    const double x = 2.0 * rgb[t] - 1, y = 2.0 * rgb[t + 1] - 1, z = 2.0 * rgb[t + 2] - 1;
    c.worst = std::max(c.worst, std::abs(std::sqrt(x * x + y * y + z * z) - 1));
    tilted += z < std::cos(5 * std::numbers::pi / 180);
  }
  c.tilted = double(tilted) / double(rgb.size() / 3);
  return c;
}

// moments_mips: every level of the slope moments' chain (MATH.md 10.5, the export's Box
// filter) read back channel by channel, by name in the include's layout, equal to the
// surface's moments filtered by scratch::surfaceMips; the same bytes on one thread.
TEST(Export, TheMomentsMipsAreTheSurfacesMomentsAtEveryLevel) {
  const fs::path dir = scratchDir("export-moments");
  bake::ExportRequest r = requestFor(sceneText(), dir);
  r.momentsMips = dir / "moments.exr";
  ASSERT_NO_THROW(exportNow(r));
  bake::SurfaceChannels channels;
  channels.moments = true;
  bake::SurfaceSource source(scene::resolveScenePits(*r.scene.pits), channels);
  const std::vector<scratch::SurfaceMap> chain =
      scratch::surfaceMips(scratch::surfaceFromRaster(source.drawn(bake::Progress::none())->maps));
  auto in = OIIO::ImageInput::open(r.momentsMips.string());
  ASSERT_TRUE(in);
  const std::vector<std::string> names = {"R", "G", "B", "A", "sxy"};
  std::vector<int> index;
  for (const std::string& n : names) index.push_back(in->spec().channelindex(n));
  ASSERT_EQ(in->spec().nchannels, 5);
  ASSERT_EQ(in->spec().format, OIIO::TypeDesc::FLOAT);
  EXPECT_EQ(in->spec().get_string_attribute("mdfbake:map"), "moments");
  const std::vector<render::FloatImage> levels = exrLevels(r.momentsMips);
  ASSERT_EQ(levels.size(), chain.size());
  double spread = 0;
  for (size_t l = 0; l < chain.size(); ++l) {
    ASSERT_EQ(levels[l].width, chain[l].width) << l;
    ASSERT_EQ(levels[l].height, chain[l].height) << l;
    size_t differ = 0;
    const size_t texels = size_t(chain[l].width) * size_t(chain[l].height);
    for (size_t t = 0; t < texels; ++t)
      for (size_t c = 0; c < names.size(); ++c) {
        ASSERT_GE(index[c], 0) << names[c];
        differ += levels[l].pixels[5 * t + size_t(index[c])] != chain[l].moments[5 * t + c];
      }
    EXPECT_EQ(differ, 0u) << "level " << l;
  }
  for (size_t t = 0; t < size_t(chain[0].width) * size_t(chain[0].height); ++t) {
    const float* m = &chain[0].moments[5 * t];
    spread = std::max(spread, double(m[2] - m[0] * m[0] + m[3] - m[1] * m[1]));
  }
  EXPECT_GT(spread, 1e-3) << "no texel has a covariance: the check proves nothing";
  const std::vector<uint8_t> bytes = bytesOf(r.momentsMips);
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    ASSERT_NO_THROW(exportNow(r));
  }
  EXPECT_TRUE(bytes == bytesOf(r.momentsMips)) << "the file depends on the thread count";
}

TEST(Export, EveryWrittenNormalIsUnitWithinItsQuantisation) {
  const fs::path dir = scratchDir("export-unit");
  for (const int bits : {8, 16}) {
    bake::ExportRequest r =
        requestFor(sceneText(8, "[export]\ngltf_bits = " + std::to_string(bits) + "\n"), dir);
    r.gltf = dir / ("m" + std::to_string(bits) + ".gltf");
    r.normalMips = dir / ("mips" + std::to_string(bits) + ".exr");
    ASSERT_NO_THROW(exportNow(r));
    // PNG: each channel within half a step of (n + 1) / 2, so |n| within sqrt(3) steps of 1.
    const render::FloatImage png =
        render::readImage(dir / ("m" + std::to_string(bits) + "_normal.png"));
    ASSERT_EQ(png.width, 64);
    const UnitCheck pc = unitCheck(png.pixels);
    EXPECT_LE(pc.worst, std::sqrt(3.0) / ((1 << bits) - 1)) << bits << "-bit PNG";
    EXPECT_GT(pc.tilted, 0.05) << "the map is nearly flat: the check proves nothing";
  }
  // The mipped EXR, half (the pits table's exr_type): every level, 64 down to 1.
  const std::vector<render::FloatImage> levels = exrLevels(dir / "mips8.exr");
  ASSERT_EQ(levels.size(), 7u);
  for (size_t l = 0; l < levels.size(); ++l) {
    EXPECT_EQ(levels[l].width, 64 >> l);
    // half: (n + 1) / 2 <= 1 within 2^-12, so n within 2^-11 a channel.
    EXPECT_LE(unitCheck(levels[l].pixels).worst, std::sqrt(3.0) * std::ldexp(1.0, -11)) << l;
  }
  EXPECT_GT(unitCheck(levels[0].pixels).tilted, 0.05);

  // KTX2: three channels (RGBA16F) are unit within half's step; two (RG8, RG16, BC5) leave
  // z to the shader, sqrt(1 - x² - y²): x² + y² may not pass 1 by more than the format's step.
  struct Case {
    std::string format;
    uint32_t vkFormat;
    double step;
  };
  for (const Case& c : {Case{"rgba16f", 97, std::ldexp(1.0, -11)}, Case{"rg8", 16, 1.0 / 255},
                        Case{"rg16", 77, 1.0 / 65535}, Case{"bc5", 141, 0}}) {
    bake::ExportRequest r =
        requestFor(sceneText(8, "[export]\nnormal_format = \"" + c.format + "\"\n"), dir);
    r.normalKtx2 = dir / ("n_" + c.format + ".ktx2");
    ASSERT_NO_THROW(exportNow(r));
    const std::vector<uint8_t> b = bytesOf(r.normalKtx2);
    ASSERT_GT(b.size(), 80u);
    EXPECT_EQ(u32(b, 12), c.vkFormat) << c.format;
    const uint32_t levelCount = u32(b, 40);
    ASSERT_EQ(levelCount, 7u) << c.format;
    if (c.format == "bc5") continue;  // its error: tests/export/test_ktx2.cpp, per level
    for (uint32_t l = 0; l < levelCount; ++l) {
      const size_t offset = u64(b, 80 + 24 * l), length = u64(b, 88 + 24 * l);
      const size_t texels = size_t(64 >> l) * size_t(64 >> l);
      double worst = 0, tilted = 0;
      for (size_t t = 0; t < texels; ++t) {
        double x, y, z = -2;
        if (c.format == "rg8") {
          ASSERT_EQ(length, texels * 2);
          x = b[offset + 2 * t] / 255.0 * 2 - 1;
          y = b[offset + 2 * t + 1] / 255.0 * 2 - 1;
        } else if (c.format == "rg16") {
          ASSERT_EQ(length, texels * 4);
          x = (b[offset + 4 * t] | b[offset + 4 * t + 1] << 8) / 65535.0 * 2 - 1;
          y = (b[offset + 4 * t + 2] | b[offset + 4 * t + 3] << 8) / 65535.0 * 2 - 1;
        } else {
          ASSERT_EQ(length, texels * 8);
          double v[3];
          for (int k = 0; k < 3; ++k) {
            Imath::half h;
            h.setBits(uint16_t(b[offset + 8 * t + 2 * size_t(k)] |
                               b[offset + 8 * t + 2 * size_t(k) + 1] << 8));
            v[k] = float(h);
          }
          x = v[0], y = v[1], z = v[2];
        }
        if (z == -2) {  // two channels: how far x² + y² passes 1, in lengths
          worst = std::max(worst, std::sqrt(x * x + y * y) - 1);
          tilted += x * x + y * y > 0.01;
        } else {
          worst = std::max(worst, std::abs(std::sqrt(x * x + y * y + z * z) - 1));
          tilted += z < 0.995;
        }
      }
      EXPECT_LE(worst, std::sqrt(3.0) * c.step) << c.format << " level " << l;
      if (l == 0) {
        EXPECT_GT(tilted / double(texels), 0.05) << c.format;
      }
    }
  }
  fs::remove_all(dir);
}

// The glTF maps hold libscratch's lobes of the same surface (placed and drawn here).
TEST(Export, GltfMapsHoldTheWidenedLobesOfTheSurface) {
  const fs::path dir = scratchDir("export-lobes");
  bake::ExportRequest r =
      requestFor(sceneText(8, "[export]\ngltf_bits = 16\nfit = \"plain\"\n"), dir);
  r.roughnessMap = dir / "rough.png";
  r.anisotropyMap = dir / "aniso.png";
  r.exponents = dir / "lobe.exr";
  const bake::StageResult result = exportNow(r);

  const scene::ResolvedPits& rp = r.scene.pits->resolved;
  scratch::RasterOptions ro = rp.raster;
  ro.wantMoments = true;
  const scratch::SurfaceMap surface = scratch::surfaceFromRaster(
      scratch::rasterize(scratch::PitField(bake::placePits(rp, bake::Progress::none())), ro));
  const scratch::AsLobe base{120, 12, 20 * std::numbers::pi / 180};
  const scratch::MaterialMaps lobes = scratch::materialMaps(surface, base);
  const double rotation = scratch::gltfLobe(base).direction;
  EXPECT_DOUBLE_EQ(result.summary["anisotropyRotation"].get<double>(), rotation);

  const render::FloatImage rough = render::readImage(r.roughnessMap);
  const render::FloatImage aniso = render::readImage(r.anisotropyMap);
  const render::FloatImage lobe = render::readImage(r.exponents);
  ASSERT_EQ(rough.pixels.size(), lobes.gltf.size() / 4 * 3);
  ASSERT_EQ(lobe.pixels, lobes.lobe);  // float EXR: exact
  EXPECT_EQ(lobe.channelNames, (std::vector<std::string>{"ex", "ey", "rotation"}));
  const double step = 0.5 / 65535 + 1e-7;
  double spread = 0;
  for (size_t t = 0; t < lobes.gltf.size() / 4; ++t) {
    const float* g = &lobes.gltf[4 * t];
    EXPECT_NEAR(rough.pixels[3 * t + 1], g[0], step) << t;
    EXPECT_EQ(rough.pixels[3 * t + 2], 1.0f);  // metallic
    EXPECT_NEAR(aniso.pixels[3 * t + 2], g[1], step) << t;
    // The direction, turned back by the material's rotation, is the lobe's axis.
    const double x = 2.0 * aniso.pixels[3 * t] - 1, y = 2.0 * aniso.pixels[3 * t + 1] - 1;
    EXPECT_GE(x, -1e-4) << "the direction is kept on the half circle about the rotation";
    const double a = std::atan2(y, x) + rotation, b = std::atan2(g[3], g[2]);
    EXPECT_NEAR(std::abs(std::sin(a - b)), 0, 1e-4) << t;
    spread = std::max(spread, std::abs(double(g[0]) - lobes.gltf[0]));
  }
  EXPECT_GT(spread, 0.05) << "the roughness does not vary: the check proves nothing";
  fs::remove_all(dir);
}

// [export] fit = "engine" (the default): the two textures hold libscratch's fit of the
// surface channel by channel, level 0 consistent with the engine's box mips (MATH.md
// sections 17 and 17.6), the anisotropy texture names the model
// chosen, and the glTF carries KHR_materials_anisotropy exactly where it is the extension's.
// A strongly brushed lobe keeps the extension; a narrow isotropic lobe over the same pits
// is the isotropic model with the normal map, the extension and its texture left out.
TEST(Export, EngineFitMapsReadBackChannelByChannel) {
  for (const auto& [lobe, expected] :
       {std::pair{std::string("ex = 900\ney = 3"), scratch::StockModel::Extension},
        std::pair{std::string("ex = 400\ney = 400"), scratch::StockModel::Isotropic}}) {
    const fs::path dir = scratchDir("export-fit");
    std::string text = sceneText(8, "[export]\ngltf_bits = 16\n");
    const std::string own = "ex = 120\ney = 12";
    text.replace(text.find(own), own.size(), lobe);
    bake::ExportRequest r = requestFor(text, dir);
    r.gltf = dir / "m.gltf";
    const bake::StageResult result = exportNow(r);

    const scene::ResolvedPits& rp = r.scene.pits->resolved;
    scratch::RasterOptions ro = rp.raster;
    ro.wantMoments = true;
    const scratch::SurfaceMap surface = scratch::surfaceFromRaster(
        scratch::rasterize(scratch::PitField(bake::placePits(rp, bake::Progress::none())), ro));
    const scratch::AsLobe base{r.scene.ex, r.scene.ey, 20 * std::numbers::pi / 180};
    const scratch::FittedMaps fit = scratch::fitMipConsistent(scratch::surfaceMips(surface), base);
    ASSERT_EQ(fit.model, expected)
        << lobe << ": extension " << fit.extensionError << ", isotropic " << fit.isotropicError;
    const bool extension = expected == scratch::StockModel::Extension;
    const double rotation = scratch::gltfLobe(base).direction;

    const render::FloatImage rough = render::readImage(dir / "m_metallic_roughness.png");
    const render::FloatImage aniso = render::readImage(dir / "m_anisotropy.png");
    ASSERT_EQ(rough.pixels.size(), fit.gltf.size() / 4 * 3);
    EXPECT_EQ(aniso.attributes.at("mdfbake:fit"), extension ? "extension" : "isotropic");
    const double step = 0.5 / 65535 + 1e-7;
    const scratch::MaterialMaps plain = scratch::materialMaps(surface, base);
    double changed = 0;
    for (size_t t = 0; t < fit.gltf.size() / 4; ++t) {
      const float* g = &fit.gltf[4 * t];
      EXPECT_EQ(rough.pixels[3 * t], 1.0f) << t;
      EXPECT_NEAR(rough.pixels[3 * t + 1], g[0], step) << t;
      EXPECT_EQ(rough.pixels[3 * t + 2], 1.0f) << t;  // metallic
      EXPECT_NEAR(aniso.pixels[3 * t + 2], g[1], step) << t;
      const double x = 2.0 * aniso.pixels[3 * t] - 1, y = 2.0 * aniso.pixels[3 * t + 1] - 1;
      const double a = std::atan2(y, x) + rotation, b = std::atan2(g[3], g[2]);
      EXPECT_NEAR(std::abs(std::sin(a - b)), 0, 1e-4) << t;
      changed = std::max(changed, std::abs(double(g[0]) - plain.gltf[4 * t]));
    }
    EXPECT_GT(changed, 0.02) << "the fit equals the plain maps: the check proves nothing";
    const nlohmann::json g = nlohmann::json::parse(readFile(r.gltf));
    EXPECT_EQ(g["materials"][0].contains("extensions"), extension);
    EXPECT_EQ(g.contains("extensionsUsed"), extension);
    EXPECT_EQ(g["images"].size(), extension ? 3u : 2u);
    EXPECT_EQ(result.summary["computed"],
              nlohmann::json::array({"surface", "lobes", "fit", "gltf"}));
    fs::remove_all(dir);
  }
}

TEST(Export, GltfHoldsTheSceneGeometryAndItsMaterial) {
  const fs::path dir = scratchDir("export-gltf");
  bake::ExportRequest r = requestFor(sceneText(8, "[export]\nfit = \"plain\"\n"), dir);
  r.gltf = dir / "sub dir/mat.gltf";
  r.roughnessMap = dir / "rough.png";
  const bake::StageResult result = exportNow(r);
  const nlohmann::json g = nlohmann::json::parse(readFile(r.gltf));
  EXPECT_EQ(g["asset"]["version"], "2.0");
  EXPECT_EQ(g["extensionsUsed"], nlohmann::json::array({"KHR_materials_anisotropy"}));
  const nlohmann::json& m = g["materials"][0];
  const mdf::Vec3<double> f0 = scene::sceneF0(r.scene);
  EXPECT_EQ(m["pbrMetallicRoughness"]["baseColorFactor"],
            nlohmann::json::array({f0.x, f0.y, f0.z, 1.0}));
  const nlohmann::json& a = m["extensions"]["KHR_materials_anisotropy"];
  EXPECT_DOUBLE_EQ(a["anisotropyRotation"].get<double>(),
                   scratch::gltfLobe({120, 12, 20 * std::numbers::pi / 180}).direction);
  EXPECT_DOUBLE_EQ(a["anisotropyStrength"].get<double>(), 1);
  // Every texture a file beside the glTF, relative and percent-encoded; the roughness
  // map the explicit output.
  std::set<std::string> uris;
  for (const auto& img : g["images"]) uris.insert(img["uri"].get<std::string>());
  EXPECT_EQ(uris, (std::set<std::string>{"mat_normal.png", "mat_anisotropy.png", "../rough.png"}));
  for (const auto& u : uris) EXPECT_TRUE(fs::exists(r.gltf.parent_path() / u)) << u;
  EXPECT_FALSE(fs::exists(dir / "sub dir/mat_metallic_roughness.png"));
  // The sphere of 12 segments: 25 × 13 vertices, the camera beside it.
  const nlohmann::json& prim = g["meshes"][0]["primitives"][0];
  EXPECT_EQ(g["accessors"][prim["attributes"]["POSITION"].get<int>()]["count"], 25 * 13);
  EXPECT_TRUE(prim["attributes"].contains("TANGENT"));
  EXPECT_EQ(g["nodes"].size(), 2u);
  EXPECT_EQ(result.summary["computed"], nlohmann::json::array({"surface", "lobes", "gltf"}));
  fs::remove_all(dir);
}

// The bits a channel of a PNG as its header holds them.
int pngBits(const fs::path& file) {
  auto in = OIIO::ImageInput::open(file.string());
  EXPECT_TRUE(in) << file;
  return in ? int(in->spec().format.size() * 8) : 0;
}

// The glTF's textures are 8-bit PNGs by default (what engines read) and 16-bit with
// [export] gltf_bits = 16, whatever the pits table's bits; roughness_map and
// anisotropy_map are glTF textures too. Other values are refused, naming the key.
TEST(Export, GltfTexturesAre8BitsUnlessAskedFor16) {
  const fs::path dir = scratchDir("export-bits");
  for (const int bits : {8, 16}) {
    const std::string b = std::to_string(bits);
    // The pits table asks the other depth: the glTF's textures do not follow it.
    bake::ExportRequest r = requestFor(
        sceneText(bits == 8 ? 16 : 8, bits == 8 ? "" : "[export]\ngltf_bits = 16\n"), dir);
    r.gltf = dir / ("g" + b + ".gltf");
    r.anisotropyMap = dir / ("a" + b + ".png");
    ASSERT_NO_THROW(exportNow(r));
    for (const std::string& f :
         {"g" + b + "_normal.png", "g" + b + "_metallic_roughness.png", "a" + b + ".png"})
      EXPECT_EQ(pngBits(dir / f), bits) << f;
    bake::ExportRequest alone =
        requestFor(sceneText(16, bits == 8 ? "" : "[export]\ngltf_bits = 16\n"), dir);
    alone.roughnessMap = dir / ("r" + b + ".png");
    ASSERT_NO_THROW(exportNow(alone));
    EXPECT_EQ(pngBits(alone.roughnessMap), bits);
  }
  bake::ExportRequest bad = requestFor(sceneText(8, "[export]\ngltf_bits = 12\n"), dir);
  bad.gltf = dir / "bad.gltf";
  try {
    exportNow(bad);
    ADD_FAILURE() << "gltf_bits = 12 was accepted";
  } catch (const bake::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--gltf-bits 12: must be 8 or 16"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

// The JSON chunk of a .glb (glTF 2.0 section 4.4: header, then the JSON chunk first).
nlohmann::json glbJson(const std::vector<uint8_t>& b) {
  EXPECT_EQ(u32(b, 0), 0x46546C67u);   // "glTF"
  EXPECT_EQ(u32(b, 16), 0x4E4F534Au);  // "JSON"
  return nlohmann::json::parse(b.begin() + 20, b.begin() + 20 + u32(b, 12));
}

// A .glb is one self-contained file: its buffer and its three textures in the binary
// chunk (images by bufferView and mimeType, no URI anywhere), the bytes those of the PNGs
// written beside it; each embedded PNG decodes to the map.
TEST(Export, GlbCarriesItsTexturesInItsBinaryChunk) {
  const fs::path dir = scratchDir("export-glb");
  bake::ExportRequest r = requestFor(sceneText(8), dir);
  r.gltf = dir / "m.glb";
  r.roughnessMap = dir / "rough.png";
  ASSERT_NO_THROW(exportNow(r));
  const std::vector<uint8_t> b = bytesOf(r.gltf);
  const nlohmann::json g = glbJson(b);
  ASSERT_EQ(g["buffers"].size(), 1u);
  EXPECT_FALSE(g["buffers"][0].contains("uri"));
  const size_t jsonEnd = 20 + u32(b, 12);
  ASSERT_EQ(u32(b, jsonEnd + 4), 0x004E4942u);  // "BIN\0"
  const size_t bin = jsonEnd + 8;
  // The anisotropy texture too where the engine fit keeps the extension (this scene's
  // leaves it out: MATH.md section 17.4).
  const size_t images = g.contains("extensionsUsed") ? 3 : 2;
  ASSERT_EQ(g["images"].size(), images);
  const std::vector<std::string> beside = {"m_normal.png", "rough.png", "m_anisotropy.png"};
  for (size_t k = 0; k < images; ++k) {
    const nlohmann::json& img = g["images"][k];
    EXPECT_FALSE(img.contains("uri")) << img.dump();
    EXPECT_EQ(img["mimeType"], "image/png");
    const nlohmann::json& view = g["bufferViews"][img["bufferView"].get<size_t>()];
    EXPECT_FALSE(view.contains("target")) << view.dump();
    const size_t at = bin + view.value("byteOffset", size_t(0)), n = view["byteLength"];
    const std::vector<uint8_t> png(b.begin() + long(at), b.begin() + long(at + n));
    EXPECT_TRUE(png == bytesOf(dir / beside[k])) << beside[k];
    const render::FloatImage decoded =
        render::readImageFromMemory(png.data(), png.size(), beside[k]);
    EXPECT_EQ(decoded.width, 64);
    EXPECT_EQ(decoded.channels, 3);
  }
  // Every view of geometry still starts on a 4-byte boundary.
  for (const auto& v : g["bufferViews"]) EXPECT_EQ(v.value("byteOffset", size_t(0)) % 4, 0u);
  // The .gltf beside it references its textures by URI, as before.
  r.gltf = dir / "m.gltf";
  ASSERT_NO_THROW(exportNow(r));
  const nlohmann::json j = nlohmann::json::parse(readFile(r.gltf));
  for (const auto& img : j["images"]) EXPECT_TRUE(img.contains("uri")) << img.dump();
  fs::remove_all(dir);
}

// The glTF's mesh, material, node and scene are named by the scene's title, else by the
// scene file's stem; never by a file name with its extension.
TEST(Export, GltfNamesComeFromTheTitleOrTheSceneFileStem) {
  const fs::path dir = scratchDir("export-names");
  const auto names = [&](const std::string& text, const std::string& file) {
    bake::ExportRequest r;
    r.scene = scene::parseScene(text, file, dir);
    r.gltf = dir / "out.gltf";
    EXPECT_NO_THROW(exportNow(r));
    const nlohmann::json g = nlohmann::json::parse(readFile(r.gltf));
    return std::vector<std::string>{g["meshes"][0]["name"], g["materials"][0]["name"],
                                    g["nodes"][0]["name"], g["scenes"][0]["name"]};
  };
  const std::string titled = sceneText(8);
  EXPECT_EQ(names(titled, (dir / "brushed.toml").string()),
            std::vector<std::string>(4, "export test"));
  const std::string untitled =
      std::regex_replace(titled, std::regex("title = \"export test\"\n"), "");
  ASSERT_EQ(untitled.find("title"), std::string::npos);
  EXPECT_EQ(names(untitled, (dir / "brushed copper.v2.toml").string()),
            std::vector<std::string>(4, "brushed copper.v2"));
  fs::remove_all(dir);
}

TEST(Export, TheFilesAreByteIdenticalAcrossThreadCounts) {
  const fs::path base = scratchDir("export-threads");
  const std::vector<std::string> names = {"r.png", "a.png",  "e.exr",        "n.ktx2",
                                          "m.exr", "g.gltf", "g_normal.png", "b.glb"};
  for (const int threads : {1, 2}) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
    const fs::path dir = base / std::to_string(threads);
    bake::ExportRequest r = requestFor(sceneText(8), dir);
    r.roughnessMap = dir / "r.png";
    r.anisotropyMap = dir / "a.png";
    r.exponents = dir / "e.exr";
    r.normalKtx2 = dir / "n.ktx2";
    r.normalMips = dir / "m.exr";
    r.gltf = dir / "g.gltf";
    ASSERT_NO_THROW(exportNow(r));
    r.gltf = dir / "b.glb";
    r.exponents = r.normalKtx2 = r.normalMips = fs::path();
    ASSERT_NO_THROW(exportNow(r));
  }
  for (const std::string& n : names) {
    const std::vector<uint8_t> one = bytesOf(base / "1" / n), two = bytesOf(base / "2" / n);
    EXPECT_FALSE(one.empty()) << n;
    EXPECT_TRUE(one == two) << n << " differs between 1 and 2 threads";
  }
  fs::remove_all(base);
}

TEST(Export, OnlyWhatIsAskedIsComputed) {
  const fs::path dir = scratchDir("export-only");
  {
    bake::ExportRequest r = requestFor(sceneText(8), dir);
    r.roughnessMap = dir / "r.png";
    const bake::StageResult s = exportNow(r);
    EXPECT_EQ(s.summary["computed"], nlohmann::json::array({"surface", "lobes", "fit"}));
    EXPECT_EQ(s.summary["mipLevels"], 0);
  }
  {
    bake::ExportRequest r = requestFor(sceneText(8, "[export]\nnormal_format = \"rg8\"\n"), dir);
    r.normalKtx2 = dir / "n.ktx2";
    const bake::StageResult s = exportNow(r);
    EXPECT_EQ(s.summary["computed"], nlohmann::json::array({"surface", "mips"}));  // no BC5
    EXPECT_EQ(s.summary["mipLevels"], 7);
  }
  {
    bake::ExportRequest r = requestFor(sceneText(8), dir);
    r.normalKtx2 = dir / "n.ktx2";
    EXPECT_EQ(exportNow(r).summary["computed"], nlohmann::json::array({"surface", "mips", "bc5"}));
  }
  std::set<std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"r.png", "n.ktx2"}));

  // Through the bake: a scene with a roughness map alone writes it and nothing else.
  const fs::path bakeDir = scratchDir("export-only-bake");
  std::ofstream(bakeDir / "s.toml") << sceneText(8, "[outputs]\nroughness_map = \"r.png\"\n");
  const auto baked = run("bake " + (bakeDir / "s.toml").string());
  ASSERT_EQ(baked.status, 0) << baked.err;
  files.clear();
  for (const auto& e : fs::directory_iterator(bakeDir / "out"))
    files.insert(e.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"r.png", "manifest.json", ".mdfbake"}));
  const auto again = run("bake --progress " + (bakeDir / "s.toml").string());
  EXPECT_NE(again.err.find("export skipped (unchanged"), std::string::npos) << again.err;
  fs::remove_all(dir);
  fs::remove_all(bakeDir);
}

TEST(Export, OutputKeyErrorsExitTwoNamingTheKey) {
  const fs::path dir = scratchDir("export-keys");
  struct Case {
    std::string tail, expect;
  };
  const std::string pits = sceneText(8);
  const std::vector<Case> cases = {
      {"[outputs]\nroughness_map = \"r.exr\"\n", "outputs.roughness_map = \"r.exr\": write .png"},
      {"[outputs]\nnormal_ktx2 = \"n.png\"\n", "outputs.normal_ktx2 = \"n.png\": write .ktx2"},
      {"[outputs]\ngltf = \"m.obj\"\n", "outputs.gltf = \"m.obj\": write .gltf"},
      {"[outputs]\nnormal_mips = \"m.ktx2\"\n", "outputs.normal_mips = \"m.ktx2\": write .exr"},
      {"[outputs]\nroughnes_map = \"r.png\"\n", "unknown key 'outputs.roughnes_map'"},
      {"[outputs]\ngltf = \"m.gltf\"\nroughness_map = \"m_normal.png\"\n", "m_normal.png"},
      {"[export]\nnormal_format = \"bc7\"\n[outputs]\nnormal_ktx2 = \"n.ktx2\"\n",
       "export.normal_format = \"bc7\": must be one of bc5, rg8, rg16, rgba16f"},
      {"[export]\nmip_filter = \"tent\"\n[outputs]\nnormal_mips = \"m.exr\"\n", ""},
  };
  for (const Case& c : cases) {
    std::ofstream(dir / "s.toml") << pits << c.tail;
    const auto r = run("bake --dry-run " + (dir / "s.toml").string());
    if (c.expect.empty()) {
      EXPECT_EQ(r.status, 0) << c.tail << r.err;  // tent on 64²: powers of two
      continue;
    }
    EXPECT_EQ(r.status, 2) << c.tail << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.tail << r.err;
  }
  // The unknown key's message lists the real keys, the export's among them.
  std::ofstream(dir / "s.toml") << pits << "[outputs]\nroughnes_map = \"r.png\"\n";
  const auto unknown = run("bake --dry-run " + (dir / "s.toml").string());
  for (const char* key :
       {"roughness_map", "anisotropy_map", "exponents", "normal_ktx2", "normal_mips", "gltf"})
    EXPECT_NE(unknown.err.find(key), std::string::npos) << key << ": " << unknown.err;
  // A scene without a normal map has no surface to export.
  std::ofstream(dir / "f.toml") << "[material]\nex = 100\n[outputs]\ngltf = \"m.gltf\"\n";
  const auto file = run("bake --dry-run " + (dir / "f.toml").string());
  EXPECT_EQ(file.status, 2);
  EXPECT_NE(file.err.find("f.toml:4: outputs.gltf: the scene has no surface to export"),
            std::string::npos)
      << file.err;
  fs::remove_all(dir);
}

TEST(Export, CommandWritesFromFlagsOrAScene) {
  const fs::path dir = scratchDir("export-cli");
  const auto flags =
      run("export --size 32 --count 20 --radius 0.05 --roughness-map " + (dir / "r.png").string() +
          " --normal-ktx2 " + (dir / "n.ktx2").string() + " --normal-format rg16 --json");
  ASSERT_EQ(flags.status, 0) << flags.err;
  const nlohmann::json j = nlohmann::json::parse(flags.out);
  EXPECT_EQ(j["command"], "export");
  EXPECT_EQ(j["width"], 32);
  EXPECT_EQ(j["pits"], 20);
  EXPECT_EQ(j["mipLevels"], 6);
  EXPECT_EQ(u32(bytesOf(dir / "n.ktx2"), 12), 77u);  // R16G16_UNORM

  std::ofstream(dir / "s.toml") << sceneText(8, "[export]\nnormal_format = \"rg8\"\n");
  const auto fromScene = run("export " + (dir / "s.toml").string() + " --seed 9 --normal-ktx2 " +
                             (dir / "s.ktx2").string() + " --json");
  ASSERT_EQ(fromScene.status, 0) << fromScene.err;
  EXPECT_EQ(nlohmann::json::parse(fromScene.out)["width"], 64);  // the scene's size
  EXPECT_EQ(u32(bytesOf(dir / "s.ktx2"), 12), 16u);              // its [export] format

  // The same surface from the same scene and seed, whichever way it is asked.
  const auto threads1 = run("export " + (dir / "s.toml").string() +
                            " --threads 1 --quiet --roughness-map " + (dir / "t1.png").string());
  const auto threads2 = run("export " + (dir / "s.toml").string() +
                            " --threads 2 --quiet --roughness-map " + (dir / "t2.png").string());
  ASSERT_EQ(threads1.status, 0) << threads1.err;
  ASSERT_EQ(threads2.status, 0) << threads2.err;
  EXPECT_TRUE(bytesOf(dir / "t1.png") == bytesOf(dir / "t2.png"));

  const auto wrong = run("export --size 32 --normal-ktx2 " + (dir / "n.png").string());
  EXPECT_EQ(wrong.status, 2);
  EXPECT_NE(wrong.err.find("--normal-ktx2 " + (dir / "n.png").string() + ": write .ktx2"),
            std::string::npos)
      << wrong.err;
  const auto nothing = run("export --size 32");
  EXPECT_EQ(nothing.status, 2);
  EXPECT_NE(nothing.err.find("nothing to write"), std::string::npos) << nothing.err;
  fs::remove_all(dir);
}

// [export]'s entry in the man page's scene keys names each of its keys, and the bake's
// [outputs] paragraph each output of the stage.
TEST(Export, TheManPageNamesEveryKeyAndOutput) {
  const std::string man = std::regex_replace(readFile(fs::path(MDF_SOURCE_DIR) / "man/mdfbake.1"),
                                             std::regex(R"(\\-)"), "-");
  const size_t at = man.find(".B [export]\n");
  ASSERT_NE(at, std::string::npos) << "no [export] entry among the scene keys";
  const std::string entry = man.substr(at, man.find(".TP", at) - at);
  for (const auto& p : bake::exportTable().params())
    EXPECT_NE(entry.find(p.info.name), std::string::npos) << p.info.name;
  const size_t outputs = man.find("table: \\fBdir\\fR");
  ASSERT_NE(outputs, std::string::npos);
  const std::string paragraph = man.substr(outputs, man.find(".RS", outputs) - outputs);
  for (const char* key :
       {"roughness_map", "anisotropy_map", "exponents", "normal_ktx2", "normal_mips", "gltf"})
    EXPECT_NE(paragraph.find(std::string("\\fB") + key + "\\fR"), std::string::npos) << key;
}

// The module directory of gltf-validator: $MDF_GLTF_VALIDATOR, else where
// scripts/setup.sh puts it.
fs::path gltfValidatorModule() {
  if (const char* e = std::getenv("MDF_GLTF_VALIDATOR")) return e;
  return fs::path(MDF_SOURCE_DIR) / "build/npm/node_modules/gltf-validator";
}

// Why the glTF-Validator cannot run here, or "" when it can.
std::string validatorMissing() {
  const fs::path module = gltfValidatorModule() / "index.js";
  if (std::system("node --version > /dev/null 2>&1") != 0)
    return "node is not installed: the glTF-Validator check is skipped";
  if (!fs::exists(module))
    return "gltf-validator is not installed at " + module.parent_path().string() +
           " (scripts/setup.sh installs it when npm can reach its registry): the glTF-Validator "
           "check is skipped";
  return "";
}

// The glTF-Validator's report on `file`, its external files read beside it (a script
// written into `dir`).
nlohmann::json validatorReport(const fs::path& file, const fs::path& dir) {
  const fs::path module = gltfValidatorModule() / "index.js";
  const fs::path script = dir / "validate.js";
  std::ofstream(script)
      << "const fs = require('fs'), path = require('path');\n"
      << "const validator = require('" << module.string() << "');\n"
      << "const file = process.argv[2];\n"
      << "validator.validateBytes(new Uint8Array(fs.readFileSync(file)), {\n"
      << "  uri: path.basename(file), maxIssues: 100,\n"
      << "  externalResourceFunction: (uri) => new Promise((resolve, reject) => {\n"
      << "    fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)),\n"
      << "                (err, data) => err ? reject(err.toString()) : "
         "resolve(new Uint8Array(data)));\n"
      << "  })\n"
      << "}).then(r => { console.log(JSON.stringify(r)); })\n"
      << "  .catch(e => { console.error(e); process.exit(1); });\n";
  const fs::path out = dir / "report.json";
  const std::string cmd =
      "node " + script.string() + " '" + file.string() + "' > " + out.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  EXPECT_EQ(status, 0) << readFile(out);
  return status == 0 ? nlohmann::json::parse(readFile(out)) : nlohmann::json::object();
}

TEST(Export, GltfPassesTheKhronosValidator) {
  if (const std::string why = validatorMissing(); !why.empty()) GTEST_SKIP() << why;
  const fs::path dir = scratchDir("export-validator");
  // Each shape, .gltf and .glb, the glTF's own textures and an explicit roughness map;
  // the plane's maps plain (with KHR_materials_anisotropy), the others the engine fit's
  // (this scene's is the isotropic model: no extension, MATH.md section 17.4).
  for (const std::string shape : {"sphere", "plane", "torus"}) {
    for (const std::string ext : {".gltf", ".glb"}) {
      const std::string text = std::regex_replace(
          sceneText(8, shape == "plane" ? "[export]\nfit = \"plain\"\n" : ""),
          std::regex("shape = \"sphere\""), "shape = \"" + shape + "\"\nrotation = [10, 20, 30]");
      bake::ExportRequest r = requestFor(text, dir);
      r.gltf = dir / shape / ("m" + ext);
      if (shape == "plane") r.roughnessMap = dir / "rough.png";
      ASSERT_NO_THROW(exportNow(r));
      const nlohmann::json report = validatorReport(r.gltf, dir);
      const nlohmann::json& issues = report["issues"];
      EXPECT_EQ(issues["numErrors"], 0) << shape << ext << ": " << issues.dump(1);
      EXPECT_EQ(issues["numWarnings"], 0) << shape << ext << ": " << issues.dump(1);
      // A .glb needs no file beside it: no URI_GLB ("URI is used in GLB container").
      for (const auto& msg : issues["messages"])
        EXPECT_NE(msg["code"], "URI_GLB") << shape << ext << ": " << msg.dump();
      if (ext == ".glb") {
        EXPECT_EQ(issues["numInfos"], 0) << shape << ext << ": " << issues.dump(1);
      }
      // The three images read and recognised (two without the extension).
      const nlohmann::json used = report["info"].value("extensionsUsed", nlohmann::json::array());
      const bool extension = !used.empty();
      EXPECT_EQ(extension, shape == "plane") << shape << ext << ": " << used.dump();
      int images = 0;
      for (const auto& res : report["info"]["resources"])
        if (res["pointer"].get<std::string>().rfind("/images/", 0) == 0) {
          ++images;
          EXPECT_EQ(res["mimeType"], "image/png") << res.dump();
        }
      EXPECT_EQ(images, extension ? 3 : 2) << report["info"].dump(1);
    }
  }
  fs::remove_all(dir);
}

// A 3/4 turn of a cylinder of radius 1 about y, `cols` x `rows` cells, u mirrored about
// the middle column (u = |2s - 1|) and v = r / rows, no tangents: MikkTSpace makes them
// and splits the seam's vertices.
testing_mesh::Soup mirroredCylinder(int cols, int rows) {
  testing_mesh::Soup s;
  for (int r = 0; r <= rows; ++r)
    for (int c = 0; c <= cols; ++c) {
      const float u = float(c) / float(cols), v = float(r) / float(rows);
      const float a = 1.5f * std::numbers::pi_v<float> * u;
      s.p.insert(s.p.end(), {std::cos(a), 2 * v, -std::sin(a)});
      s.n.insert(s.n.end(), {std::cos(a), 0, -std::sin(a)});
      s.uv.insert(s.uv.end(), {std::abs(2 * u - 1), v});
    }
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const uint32_t a = uint32_t(r * (cols + 1) + c), b = a + 1, d = a + uint32_t(cols + 1),
                     e = d + 1;
      s.idx.insert(s.idx.end(), {a, b, e, a, e, d});
    }
  return s;
}

void editGltf(const fs::path& p, const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json j = nlohmann::json::parse(readFile(p));
  edit(j);
  std::ofstream(p) << j.dump();
}

uint32_t bitsOf(float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

// A scene's mesh file in the glTF, exported with MikkTSpace's tangents and read back
// through the loader users use (render::loadMeshFile): the same triangles; positions,
// normals, tangents and bitangent signs equal as float32 (float32 in the mesh and in the
// file; bit for bit from a glTF source, while an OBJ's -0 reads back +0 through the
// loader's node transform); UVs within 2^-24 (glTF's t = 1 - v rounds to float32 each
// way: exact for UVs read from a glTF, not always for an OBJ's v below 0.5). The
// glTF-Validator passes it. A node's scale is baked into the positions and the file's own
// tangents are written unit.
TEST(Export, GltfCarriesTheSceneMeshAndReadsBackIdentical) {
  const fs::path dir = scratchDir("export-mesh");
  testing_mesh::writeGltf(dir / "src.glb", {{"Panel", mirroredCylinder(12, 3)}}, true);
  testing_mesh::writeObj(dir / "src.obj", {{"Panel", mirroredCylinder(12, 3)}});  // 6 digits
  const std::string pits = "[normal_map.pits]\ncount = 20\nsize = 32\nseed = 3\n";
  const std::string noValidator = validatorMissing();
  constexpr int F = render::Mesh::kFloatsPerVertex;
  const std::pair<std::string, std::string> cases[] = {
      {"src.glb", ".gltf"}, {"src.glb", ".glb"}, {"src.obj", ".gltf"}};
  for (const auto& [file, ext] : cases) {
    const render::LoadedMesh source = render::loadMeshFile(dir / file);
    ASSERT_FALSE(source.hadTangents);
    ASSERT_GT(source.splitVertices, 0u) << "no mirror seam: the sign check proves nothing";
    bake::ExportRequest r = requestFor("[geometry]\nmesh = \"" + file + "\"\n" + pits, dir);
    r.gltf = dir / "out" / ("rt" + ext);
    const bake::StageResult result = exportNow(r);
    EXPECT_EQ(result.read, std::vector<fs::path>{dir / file});
    const render::LoadedMesh back = render::loadMeshFile(r.gltf, "Panel");
    EXPECT_TRUE(back.hadTangents) << ext;
    ASSERT_EQ(back.mesh.vertexCount(), source.mesh.vertexCount()) << ext;
    EXPECT_EQ(back.mesh.indices, source.mesh.indices) << ext;
    size_t differ = 0, signedZeros = 0, uvExact = 0, negative = 0;
    double uvWorst = 0;
    for (size_t i = 0; i < source.mesh.vertexCount(); ++i) {
      const float* a = &source.mesh.vertices[i * F];
      const float* b = &back.mesh.vertices[i * F];
      for (int k = 0; k < render::Mesh::kUv; ++k) {
        differ += a[k] != b[k];
        signedZeros += a[k] == b[k] && bitsOf(a[k]) != bitsOf(b[k]);
      }
      for (int k = render::Mesh::kUv; k < F; ++k) {
        uvWorst = std::max(uvWorst, double(std::abs(a[k] - b[k])));
        uvExact += a[k] == b[k];
      }
      negative += a[render::Mesh::kSign] < 0;
    }
    EXPECT_EQ(differ, 0u) << file << ext
                          << ": position, normal, tangent or sign floats that differ";
    if (file.ends_with(".glb")) {
      EXPECT_EQ(signedZeros, 0u) << ext;
    }
    EXPECT_GT(negative, 0u) << "no mirrored bitangent: the sign check proves nothing";
    EXPECT_LE(uvWorst, 0x1p-24) << ext;
    std::printf(
        "[export] %s to %s: %zu vertices (%zu split at the mirror seam), positions, normals, "
        "tangents and signs equal (%zu -0 read back as +0); UVs within %.3g (%zu of %zu "
        "exact)\n",
        file.c_str(), ext.c_str(), source.mesh.vertexCount(), source.splitVertices, signedZeros,
        uvWorst, uvExact, 2 * source.mesh.vertexCount());
    if (noValidator.empty()) {
      const nlohmann::json issues = validatorReport(r.gltf, dir)["issues"];
      EXPECT_EQ(issues["numErrors"], 0) << ext << ": " << issues.dump(1);
      EXPECT_EQ(issues["numWarnings"], 0) << ext << ": " << issues.dump(1);
    }
  }

  // A node scaled 2 along x, with its own unit tangents along +x.
  testing_mesh::writeGltf(dir / "scaled.gltf", {{"S", testing_mesh::gridPlane(3, 3)}}, false);
  editGltf(dir / "scaled.gltf", [](nlohmann::json& j) { j["nodes"][0]["scale"] = {2, 1, 1}; });
  bake::ExportRequest r = requestFor("[geometry]\nmesh = \"scaled.gltf\"\n" + pits, dir);
  r.gltf = dir / "out" / "scaled.glb";
  exportNow(r);
  const render::LoadedMesh scaled = render::loadMeshFile(dir / "scaled.gltf");
  const render::LoadedMesh back = render::loadMeshFile(r.gltf);
  ASSERT_EQ(back.mesh.vertexCount(), 16u);
  for (size_t i = 0; i < 16; ++i) {
    const float* a = &scaled.mesh.vertices[i * F];
    const float* b = &back.mesh.vertices[i * F];
    EXPECT_EQ(a[0], b[0]);
    EXPECT_FLOAT_EQ(std::abs(b[0]), i % 4 == 0 || i % 4 == 3 ? 2.0f : 2.0f / 3) << "x scaled by 2";
    EXPECT_EQ(a[render::Mesh::kTangent], 2.0f) << "the loader keeps the scaled tangent";
    EXPECT_EQ(b[render::Mesh::kTangent], 1.0f) << "written unit";
  }
  if (noValidator.empty()) {
    const nlohmann::json issues = validatorReport(r.gltf, dir)["issues"];
    EXPECT_EQ(issues["numErrors"], 0) << issues.dump(1);
    EXPECT_EQ(issues["numWarnings"], 0) << issues.dump(1);
  }
  fs::remove_all(dir);
  if (!noValidator.empty()) GTEST_SKIP() << noValidator << " (the round trip itself ran)";
}

// A mesh without UVs: the glTF carries the UVs made for it (LSCM, MATH.md section 14)
// with the physical size's repeat, so the baked maps fit the mesh at their size in scene
// units: over the read-back triangles, UV area / surface area = 1 / tile_size², and every
// triangle keeps its orientation in UV.
TEST(Export, GltfOfAMeshWithoutUvsCarriesTheMadeUvsAtThePhysicalSize) {
  const fs::path dir = scratchDir("export-mesh-uvs");
  testing_mesh::Soup sheet = testing_mesh::gridPlane(6, 4);
  sheet.uv.clear();
  for (size_t i = 0; i < sheet.p.size(); i += 3) sheet.p[i] *= 1.5f;  // 3 x 2 scene units
  testing_mesh::writeObj(dir / "nouv.obj", {{"Sheet", sheet}});
  const double tile = 0.25;
  bake::ExportRequest r =
      requestFor(fmt::format("[geometry]\nmesh = \"nouv.obj\"\n[normal_map]\ntile_size = {}\n"
                             "[normal_map.pits]\ncount = 20\nsize = 32\nseed = 3\n",
                             tile),
                 dir);
  r.gltf = dir / "out" / "made.gltf";
  exportNow(r);
  const render::LoadedMesh back = render::loadMeshFile(r.gltf);
  ASSERT_TRUE(back.hadUvs);
  constexpr int F = render::Mesh::kFloatsPerVertex;
  double uvArea = 0, area = 0;
  size_t flipped = 0;
  for (size_t k = 0; k < back.mesh.indices.size(); k += 3) {
    const float* a = &back.mesh.vertices[size_t(back.mesh.indices[k]) * F];
    const float* b = &back.mesh.vertices[size_t(back.mesh.indices[k + 1]) * F];
    const float* c = &back.mesh.vertices[size_t(back.mesh.indices[k + 2]) * F];
    const int u = render::Mesh::kUv;
    const double uv =
        0.5 * ((b[u] - a[u]) * (c[u + 1] - a[u + 1]) - (c[u] - a[u]) * (b[u + 1] - a[u + 1]));
    const glm::dvec3 pa(a[0], a[1], a[2]), pb(b[0], b[1], b[2]), pc(c[0], c[1], c[2]);
    area += 0.5 * glm::length(glm::cross(pb - pa, pc - pa));
    uvArea += std::abs(uv);
    flipped += uv < 0;
  }
  EXPECT_NEAR(area, 6.0, 1e-5);
  EXPECT_NEAR(uvArea / area, 1 / (tile * tile), 1e-3 / (tile * tile)) << "UV area per area";
  EXPECT_TRUE(flipped == 0 || flipped == back.mesh.indices.size() / 3) << flipped << " flipped";
  std::printf("[export] made UVs: UV area / area %.6g (1 / tile_size² = %.6g)\n", uvArea / area,
              1 / (tile * tile));
  const std::string noValidator = validatorMissing();
  if (noValidator.empty()) {
    const nlohmann::json issues = validatorReport(r.gltf, dir)["issues"];
    EXPECT_EQ(issues["numErrors"], 0) << issues.dump(1);
    EXPECT_EQ(issues["numWarnings"], 0) << issues.dump(1);
  }
  fs::remove_all(dir);
  if (!noValidator.empty()) GTEST_SKIP() << noValidator << " (the UVs were checked)";
}

}  // namespace

// The pits stage's maps and the export share one surface (bake/surface.h): the bake draws
// it once, and its files are those of the stages run alone, byte for byte.
TEST(Export, ABakeWithANormalMapAndAnExportDrawsTheSurfaceOnce) {
  const fs::path dir = scratchDir("export-draw-once");
  const size_t before = bake::surfaceDrawCount();
  export_test::bakeInProcess(
      dir, sceneText(8,
                     "[outputs]\ndir = \"out\"\nnormal_map = \"n.png\"\nheight_map = \"h.exr\"\n"
                     "moments = \"m.exr\"\nroughness_map = \"r.png\"\nnormal_ktx2 = \"n.ktx2\"\n"
                     "gltf = \"m.gltf\"\n"));
  EXPECT_EQ(bake::surfaceDrawCount() - before, 1u);

  // The export alone draws its own surface, to the same bytes.
  bake::ExportRequest r = requestFor(sceneText(8), dir);
  r.roughnessMap = dir / "alone_r.png";
  r.normalKtx2 = dir / "alone.ktx2";
  const size_t alone = bake::surfaceDrawCount();
  exportNow(r);
  EXPECT_EQ(bake::surfaceDrawCount() - alone, 1u);
  EXPECT_EQ(bytesOf(dir / "alone.ktx2"), bytesOf(dir / "out" / "n.ktx2"));
  const render::FloatImage a = render::readImage(dir / "alone_r.png"),
                           b = render::readImage(dir / "out" / "r.png");
  EXPECT_EQ(a.pixels, b.pixels);

  // A second bake with nothing changed draws nothing.
  const size_t again = bake::surfaceDrawCount();
  export_test::bakeInProcess(
      dir, sceneText(8,
                     "[outputs]\ndir = \"out\"\nnormal_map = \"n.png\"\nheight_map = \"h.exr\"\n"
                     "moments = \"m.exr\"\nroughness_map = \"r.png\"\nnormal_ktx2 = \"n.ktx2\"\n"
                     "gltf = \"m.gltf\"\n"));
  EXPECT_EQ(bake::surfaceDrawCount(), again);
}
