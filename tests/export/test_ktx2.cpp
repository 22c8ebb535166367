// KTX2 files (texture/ktx2.h, texture/texture_export.h) read back by a reader written here
// from the specification (header, level index, DFD, key/value data, alignment), the
// normals decoded (BC5 by libsquish) with their angle error per level, and the file read
// by an independent parser, ktx-parse, where node and the module are installed.
#include <gtest/gtest.h>
#include <squish.h>

#include <Imath/half.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <numeric>
#include <string>

#include <tbb/task_arena.h>

#include "export_test_support.h"
#include "scratch/roughness.h"
#include "texture/ktx2.h"
#include "texture/texture_export.h"

namespace {

namespace fs = std::filesystem;
using render::NormalEncoding;
using render::ktx2::Format;

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
  return uint32_t(b.at(at)) | uint32_t(b.at(at + 1)) << 8 | uint32_t(b.at(at + 2)) << 16 |
         uint32_t(b.at(at + 3)) << 24;
}
uint64_t u64(const std::vector<uint8_t>& b, size_t at) {
  return uint64_t(u32(b, at)) | uint64_t(u32(b, at + 4)) << 32;
}

struct Parsed {
  uint32_t vkFormat, typeSize, width, height, depth, layers, faces, levelCount, scheme;
  uint32_t dfdOffset, dfdLength, kvdOffset, kvdLength;
  uint64_t sgdOffset, sgdLength;
  struct Level {
    uint64_t offset, length, uncompressed;
  };
  std::vector<Level> levels;
  std::vector<std::pair<std::string, std::string>> kv;  // in file order
};

// The KTX 2.0 layout, section 3 of the specification, read independently of ktx2.cpp.
Parsed parse(const std::vector<uint8_t>& b) {
  static const uint8_t id[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32,
                                 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
  EXPECT_TRUE(std::equal(id, id + 12, b.begin()));
  Parsed p{};
  p.vkFormat = u32(b, 12);
  p.typeSize = u32(b, 16);
  p.width = u32(b, 20);
  p.height = u32(b, 24);
  p.depth = u32(b, 28);
  p.layers = u32(b, 32);
  p.faces = u32(b, 36);
  p.levelCount = u32(b, 40);
  p.scheme = u32(b, 44);
  p.dfdOffset = u32(b, 48);
  p.dfdLength = u32(b, 52);
  p.kvdOffset = u32(b, 56);
  p.kvdLength = u32(b, 60);
  p.sgdOffset = u64(b, 64);
  p.sgdLength = u64(b, 72);
  for (uint32_t l = 0; l < p.levelCount; ++l)
    p.levels.push_back({u64(b, 80 + 24 * l), u64(b, 88 + 24 * l), u64(b, 96 + 24 * l)});
  for (size_t at = p.kvdOffset; at < size_t(p.kvdOffset) + p.kvdLength;) {
    const uint32_t n = u32(b, at);
    const char* s = reinterpret_cast<const char*>(&b[at + 4]);
    const std::string key(s);
    std::string value(s + key.size() + 1, n - key.size() - 1);
    if (!value.empty() && value.back() == '\0') value.pop_back();
    p.kv.emplace_back(key, value);
    at += 4 + ((n + 3) / 4) * 4;
  }
  return p;
}

std::vector<uint8_t> readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path scratchDir() {
  const fs::path d =
      fs::temp_directory_path() /
      ("mdf_export_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(d);
  return d;
}

double degrees(double rad) {
  return rad * 180 / std::numbers::pi;
}

// BC4 blocks (`channels` of them per 4×4 texels: 1 for BC4, 2 for BC5) decoded by
// libsquish. Debian's libsquish 1.15 compresses kBc4/kBc5 but decompresses every block
// as a colour block; a BC4 block is a DXT5 alpha block, so each is decoded as the alpha
// of a DXT5 block.
std::vector<uint8_t> decodeBc4Channels(const uint8_t* data, int w, int h, int channels) {
  std::vector<uint8_t> out(size_t(w) * size_t(h) * size_t(channels));
  const int bx = (w + 3) / 4, by = (h + 3) / 4;
  for (int j = 0; j < by; ++j)
    for (int i = 0; i < bx; ++i)
      for (int c = 0; c < channels; ++c) {
        uint8_t dxt5[16] = {};
        std::copy_n(data + (size_t(j * bx + i) * size_t(channels) + size_t(c)) * 8, 8, dxt5);
        uint8_t rgba[64];
        squish::Decompress(rgba, dxt5, squish::kDxt5);
        for (int y = 0; y < 4 && 4 * j + y < h; ++y)
          for (int x = 0; x < 4 && 4 * i + x < w; ++x)
            out[(size_t(4 * j + y) * size_t(w) + size_t(4 * i + x)) * size_t(channels) +
                size_t(c)] = rgba[4 * (4 * y + x) + 3];
      }
  return out;
}

// Decoded normals of one level: x, y from the two stored channels, z rebuilt as an
// engine does (sqrt(1 - x² - y²)), or all three from RGBA16F.
std::vector<std::array<double, 3>> decode(Format f, const uint8_t* data, int w, int h) {
  std::vector<std::array<double, 3>> n(size_t(w) * size_t(h));
  auto fromXY = [](double x, double y) {
    const double z = std::sqrt(std::max(0.0, 1 - x * x - y * y));
    return std::array<double, 3>{x, y, z};
  };
  if (f == Format::Bc5UnormBlock) {
    const std::vector<uint8_t> rg = decodeBc4Channels(data, w, h, 2);
    for (size_t t = 0; t < n.size(); ++t)
      n[t] = fromXY(rg[2 * t] / 255.0 * 2 - 1, rg[2 * t + 1] / 255.0 * 2 - 1);
  } else if (f == Format::R8G8Unorm) {
    for (size_t t = 0; t < n.size(); ++t)
      n[t] = fromXY(data[2 * t] / 255.0 * 2 - 1, data[2 * t + 1] / 255.0 * 2 - 1);
  } else if (f == Format::R16G16Unorm) {
    for (size_t t = 0; t < n.size(); ++t) {
      const double x = (data[4 * t] | data[4 * t + 1] << 8) / 65535.0 * 2 - 1;
      const double y = (data[4 * t + 2] | data[4 * t + 3] << 8) / 65535.0 * 2 - 1;
      n[t] = fromXY(x, y);
    }
  } else {
    for (size_t t = 0; t < n.size(); ++t)
      for (size_t k = 0; k < 3; ++k) {
        Imath::half v;
        v.setBits(uint16_t(data[8 * t + 2 * k] | data[8 * t + 2 * k + 1] << 8));
        n[t][k] = float(v);
      }
  }
  return n;
}

class Ktx2 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    levels_ =
        new std::vector<scratch::SurfaceMap>(scratch::surfaceMips(export_test::brushedMap(256)));
  }
  static void TearDownTestSuite() {
    delete levels_;
    levels_ = nullptr;
  }
  static std::vector<scratch::SurfaceMap>* levels_;
};
std::vector<scratch::SurfaceMap>* Ktx2::levels_ = nullptr;

TEST_F(Ktx2, LayoutFollowsTheSpecification) {
  const render::ktx2::KeyValues kv = {{"mdfbake.params", "{\"seed\":7}"}, {"a.first", "1"}};
  for (NormalEncoding e :
       {NormalEncoding::Rg8, NormalEncoding::Rg16, NormalEncoding::Rgba16f, NormalEncoding::Bc5}) {
    const render::ktx2::Texture tex =
        render::normalTexture(export_test::normalViews(*levels_), e, kv);
    const std::vector<uint8_t> b = render::ktx2::serialize(tex);
    const Parsed p = parse(b);
    const auto fi = render::ktx2::formatInfo(tex.format);
    SCOPED_TRACE(render::ktx2::formatName(tex.format));
    EXPECT_EQ(p.vkFormat, uint32_t(tex.format));
    EXPECT_EQ(p.typeSize, (e == NormalEncoding::Rg16 || e == NormalEncoding::Rgba16f) ? 2u : 1u);
    EXPECT_EQ(p.width, 256u);
    EXPECT_EQ(p.height, 256u);
    EXPECT_EQ(p.depth, 0u);
    EXPECT_EQ(p.layers, 0u);
    EXPECT_EQ(p.faces, 1u);
    EXPECT_EQ(p.levelCount, 9u);
    EXPECT_EQ(p.scheme, 0u);
    EXPECT_EQ(p.sgdOffset, 0u);
    EXPECT_EQ(p.sgdLength, 0u);
    // DFD right after the level index, KVD right after the DFD.
    EXPECT_EQ(p.dfdOffset, 80u + 24u * 9u);
    EXPECT_EQ(p.kvdOffset, p.dfdOffset + p.dfdLength);
    EXPECT_EQ(p.kvdLength % 4, 0u);
    // The DFD: total size, then one basic block (KDF 1.3 section 5).
    const size_t d = p.dfdOffset;
    EXPECT_EQ(u32(b, d), p.dfdLength);
    EXPECT_EQ(u32(b, d + 4), 0u);           // Khronos, basic format
    EXPECT_EQ(u32(b, d + 8) & 0xFFFF, 2u);  // version 2
    const uint32_t blockSize = u32(b, d + 8) >> 16;
    EXPECT_EQ(blockSize + 4, p.dfdLength);
    const uint32_t samples = (blockSize - 24) / 16;
    const uint8_t model = b[d + 12];
    if (e == NormalEncoding::Bc5) {
      EXPECT_EQ(model, 132);  // KHR_DF_MODEL_BC5
      EXPECT_EQ(b[d + 16], 3);
      EXPECT_EQ(b[d + 17], 3);  // 4×4 blocks
      EXPECT_EQ(samples, 2u);
      EXPECT_EQ(u32(b, d + 28 + 16) & 0xFFFF, 64u);  // green's bit offset
    } else {
      EXPECT_EQ(model, 1);  // KHR_DF_MODEL_RGBSDA
      EXPECT_EQ(b[d + 16], 0);
      EXPECT_EQ(samples, e == NormalEncoding::Rgba16f ? 4u : 2u);
    }
    EXPECT_EQ(b[d + 14], 1);              // transfer: linear
    EXPECT_EQ(b[d + 20], fi.blockBytes);  // bytesPlane0
    for (uint32_t s = 0; s < samples; ++s) {
      const uint32_t w0 = u32(b, d + 28 + 16 * s);
      const uint32_t bits = ((w0 >> 16) & 0xFF) + 1;
      EXPECT_EQ(bits, e == NormalEncoding::Rg8 ? 8u : e == NormalEncoding::Bc5 ? 64u : 16u);
      if (e == NormalEncoding::Rgba16f) {
        EXPECT_EQ(w0 >> 24 & 0xC0, 0xC0u);                     // float, signed
        EXPECT_EQ(u32(b, d + 28 + 16 * s + 8), 0xBF800000u);   // -1.0f
        EXPECT_EQ(u32(b, d + 28 + 16 * s + 12), 0x3F800000u);  // 1.0f
      }
    }
    // Key/value data: sorted by key, the KTX keys and the caller's.
    std::vector<std::string> keys;
    std::map<std::string, std::string> values;
    for (const auto& [k, v] : p.kv) {
      keys.push_back(k);
      values[k] = v;
    }
    EXPECT_TRUE(std::is_sorted(keys.begin(), keys.end()));
    EXPECT_EQ(values["KTXwriter"], "mdfbake");
    EXPECT_EQ(values["KTXorientation"], "rd");
    EXPECT_EQ(values["mdfbake.params"], "{\"seed\":7}");
    EXPECT_EQ(values["a.first"], "1");
    // Levels: aligned to lcm(block bytes, 4), smallest first, packed, the last ending the file.
    const uint64_t align = std::lcm(uint64_t(fi.blockBytes), uint64_t(4));
    for (uint32_t l = 0; l < p.levelCount; ++l) {
      const int w = std::max(1, 256 >> l);
      EXPECT_EQ(p.levels[l].offset % align, 0u) << l;
      EXPECT_EQ(p.levels[l].length, render::ktx2::levelByteLength(tex.format, w, w)) << l;
      EXPECT_EQ(p.levels[l].uncompressed, p.levels[l].length) << l;
      EXPECT_TRUE(std::equal(tex.levels[l].begin(), tex.levels[l].end(),
                             b.begin() + long(p.levels[l].offset)));
      if (l + 1 < p.levelCount) {
        EXPECT_LT(p.levels[l + 1].offset + p.levels[l + 1].length, p.levels[l].offset + 1) << l;
        EXPECT_LT(p.levels[l].offset - (p.levels[l + 1].offset + p.levels[l + 1].length), align)
            << l;
      }
    }
    EXPECT_GE(p.levels[p.levelCount - 1].offset, uint64_t(p.kvdOffset) + p.kvdLength);
    EXPECT_EQ(p.levels[0].offset + p.levels[0].length, b.size());
  }
}

TEST_F(Ktx2, DecodedNormalsPerLevel) {
  // Angle between the written unit normal and the decoded one (z rebuilt from x, y for
  // the two-channel formats), per level: mean and 99th percentile, on the fig4-brushed
  // preset's map (1024², the example).
  const auto brushed = scratch::surfaceMips(export_test::fig4Brushed());
  struct Bound {
    NormalEncoding e;
    double p99Deg, unitTol;
  };
  // Unit length after z-reconstruction: exact by construction where x² + y² <= 1; the
  // tolerance covers quantised (x, y) just outside the disk (their z clamps to 0).
  // BC5 (libsquish, its worst blocks refitted) measured p99 3.9° at level 0 and 3.5° at
  // level 1 (where the scratches' walls put both ends of [-1, 1] in one 4×4 block), under
  // 3° from level 2 (squish alone: 4.7°, 4.3°, 3.0°); RG8 0.32° (8-bit steps), RG16 and
  // RGBA16F 0.016°.
  for (const Bound& bound :
       {Bound{NormalEncoding::Bc5, 4.5, 8e-3}, Bound{NormalEncoding::Rg8, 1.0, 8e-3},
        Bound{NormalEncoding::Rg16, 0.02, 4e-5}, Bound{NormalEncoding::Rgba16f, 0.1, 2e-3}}) {
    const render::ktx2::Texture tex =
        render::normalTexture(export_test::normalViews(brushed), bound.e);
    SCOPED_TRACE(render::ktx2::formatName(tex.format));
    for (size_t l = 0; l < brushed.size(); ++l) {
      const scratch::SurfaceMap& m = brushed[l];
      const auto dec = decode(tex.format, tex.levels[l].data(), m.width, m.height);
      std::vector<double> err;
      double sum = 0, worstUnit = 0;
      for (size_t t = 0; t < dec.size(); ++t) {
        const auto& d = dec[t];
        const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        worstUnit = std::max(worstUnit, std::abs(len - 1));
        const double c =
            (d[0] * m.normal[3 * t] + d[1] * m.normal[3 * t + 1] + d[2] * m.normal[3 * t + 2]) /
            len;
        err.push_back(degrees(std::acos(std::clamp(c, -1.0, 1.0))));
        sum += err.back();
      }
      std::sort(err.begin(), err.end());
      const double p99 = err[size_t(0.99 * double(err.size() - 1))];
      const std::string tag =
          std::string(render::ktx2::formatName(tex.format)) + "_level" + std::to_string(l);
      char buf[64];
      std::snprintf(buf, sizeof buf, "mean %.3g deg, p99 %.3g deg, max %.3g deg",
                    sum / double(err.size()), p99, err.back());
      RecordProperty(tag, buf);
      std::printf("%s: %s\n", tag.c_str(), buf);
      EXPECT_LT(p99, bound.p99Deg) << "level " << l;
      EXPECT_LT(worstUnit, bound.unitTol) << "level " << l;
    }
  }
}

TEST_F(Ktx2, ScalarMapsInBc4) {
  // A roughness-like ramp: BC4's error is at most half a step of its 8-value palette.
  std::vector<float> v(64 * 64);
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i)
      v[size_t(j * 64 + i)] = float(0.5 + 0.4 * std::sin(0.2 * i) * std::cos(0.1 * j));
  const render::ktx2::Texture t =
      render::scalarTexture({{64, 64, 1, v.data()}}, 0, render::ScalarEncoding::Bc4);
  ASSERT_EQ(t.levels[0].size(), 16u * 16u * 8u);
  const std::vector<uint8_t> r = decodeBc4Channels(t.levels[0].data(), 64, 64, 1);
  double worst = 0;
  for (size_t k = 0; k < v.size(); ++k) worst = std::max(worst, std::abs(r[k] / 255.0 - v[k]));
  EXPECT_LT(worst, 0.02);
  const Parsed p = parse(render::ktx2::serialize(t));
  EXPECT_EQ(p.vkFormat, 139u);
  EXPECT_EQ(p.levels[0].offset % 8, 0u);
}

TEST_F(Ktx2, Bc5DoesNotDependOnTheThreadCount) {
  const auto& base = (*levels_)[0];
  const render::ImageView v{base.width, base.height, 3, base.normal.data()};
  std::vector<uint8_t> one;
  tbb::task_arena(1).execute([&] { one = render::encodeNormals(v, NormalEncoding::Bc5); });
  EXPECT_TRUE(one == render::encodeNormals(v, NormalEncoding::Bc5));
}

TEST_F(Ktx2, RoughnessMipsInBc4) {
  // The glTF roughness of every level (materialMaps of the mip chain, the brushed lobe
  // (200, 10)) in one BC4 texture: each level decodes within BC4's error, and coarser
  // levels are rougher (their covariance holds the spread of the finer normals).
  std::vector<scratch::MaterialMaps> mats;
  render::MipChainView views;
  for (const auto& l : *levels_) mats.push_back(scratch::materialMaps(l, {200, 10, 0}));
  for (const auto& m : mats) views.push_back({m.width, m.height, 4, m.gltf.data()});
  const render::ktx2::Texture t = render::scalarTexture(views, 0, render::ScalarEncoding::Bc4);
  const Parsed p = parse(render::ktx2::serialize(t));
  EXPECT_EQ(p.vkFormat, 139u);
  ASSERT_EQ(p.levelCount, uint32_t(levels_->size()));
  double previousMean = 0;
  for (size_t l = 0; l < mats.size(); ++l) {
    const auto& m = mats[l];
    const std::vector<uint8_t> r = decodeBc4Channels(t.levels[l].data(), m.width, m.height, 1);
    double worst = 0, mean = 0;
    for (size_t k = 0; k < r.size(); ++k) {
      worst = std::max(worst, std::abs(r[k] / 255.0 - m.gltf[4 * k]));
      mean += m.gltf[4 * k] / double(r.size());
    }
    EXPECT_LT(worst, 0.05) << "level " << l;
    if (l > 0) {
      EXPECT_GE(mean, previousMean - 1e-6) << "level " << l;
    }
    previousMean = mean;
  }
  // The 1×1 level is rougher than the base lobe alone (roughness √α of e = 200, its
  // smoother axis): the spread of the whole tile's normals widened it.
  EXPECT_GT(previousMean, std::sqrt(scratch::ggxAlphaFromAsExponent(200)));
}

TEST(Ktx2Errors, RefusedWithAReason) {
  render::ktx2::Texture t;
  t.format = Format::R8G8Unorm;
  t.width = t.height = 4;
  t.levels = {std::vector<uint8_t>(31)};
  auto message = [&] {
    try {
      render::ktx2::serialize(t);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message().find("needs 32"), std::string::npos) << message();
  t.levels = {std::vector<uint8_t>(32)};
  EXPECT_EQ(message(), "(accepted)");
  t.keyValues = {{"KTXwriter", "me"}};
  EXPECT_NE(message().find("reserved"), std::string::npos) << message();
  t.keyValues = {{"k", "1"}, {"k", "2"}};
  EXPECT_NE(message().find("twice"), std::string::npos) << message();
  t.keyValues = {};
  t.levels.assign(4, std::vector<uint8_t>(32));
  EXPECT_NE(message().find("1 to 3"), std::string::npos) << message();
}

// The module directory of ktx-parse: $MDF_KTX_PARSE, else where scripts/setup.sh puts it.
fs::path ktxParseModule() {
  if (const char* e = std::getenv("MDF_KTX_PARSE")) return e;
  return fs::path(MDF_SOURCE_DIR) / "build/npm/node_modules/ktx-parse";
}

TEST_F(Ktx2, ReadByKtxParse) {
  const fs::path module = ktxParseModule() / "dist/index.mjs";
  if (std::system("node --version > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "node is not installed: the ktx-parse check is skipped";
  if (!fs::exists(module))
    GTEST_SKIP()
        << "ktx-parse is not installed at " << module.parent_path().parent_path()
        << " (scripts/setup.sh installs it when npm can reach its registry): the check is skipped";
  const fs::path dir = scratchDir();
  const fs::path file = dir / "normal.ktx2", script = dir / "read.mjs", out = dir / "out.txt";
  const render::ktx2::Texture tex = render::normalTexture(
      export_test::normalViews(*levels_), NormalEncoding::Bc5, {{"mdfbake.params", "seed=7"}});
  render::ktx2::write(file, tex);
  EXPECT_TRUE(readFile(file) == render::ktx2::serialize(tex));
  std::ofstream(script) << "import { read } from '" << module.string() << "';\n"
                        << "import { readFileSync } from 'fs';\n"
                        << "const c = read(new Uint8Array(readFileSync(process.argv[2])));\n"
                        << "const d = c.dataFormatDescriptor[0];\n"
                        << "const text = v => typeof v === 'string' ? v : "
                           "new TextDecoder().decode(v).replace(/\\0$/, '');\n"
                        << "const kv = Object.keys(c.keyValue).sort().map(k => k + '=' + "
                           "text(c.keyValue[k])).join(';');\n"
                        << "console.log([c.vkFormat, c.pixelWidth, c.pixelHeight, c.levels.length, "
                           "c.levels.map(l => l.levelData.byteLength).join(','), d.colorModel, "
                           "d.samples.length, d.bytesPlane[0], kv].join(' '));\n";
  const std::string cmd =
      "node " + script.string() + " " + file.string() + " > " + out.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(out);
  const std::string got((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(rc, 0) << got;
  std::string sizes;
  for (int l = 0; l < 9; ++l) {
    if (l) sizes.append(",");
    sizes.append(
        std::to_string(render::ktx2::levelByteLength(Format::Bc5UnormBlock, 256 >> l, 256 >> l)));
  }
  std::string expect = "141 256 256 9 ";
  expect.append(sizes).append(
      " 132 2 16 KTXorientation=rd;KTXwriter=mdfbake;mdfbake.params=seed=7\n");
  EXPECT_EQ(got, expect);
  fs::remove_all(dir);
}

}  // namespace
