// The export's engine targets ([export] target, bake/export.h) and a [normal_map] file
// as the surface: each target's files read back channel by channel against the packing
// of MATH.md section 10.7 (metallic, roughness, smoothness = 1 - roughness, occlusion,
// green sign), each set complete, two targets in one bake drawing the surface once, a
// normal map file refused or renormalised by its rule, and an artist's map round trip
// (the generated map read back as [normal_map] file gives the same mips and roughness).
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "../cli/cli_harness.h"
#include "bake/engine.h"
#include "bake/export.h"
#include "bake/pits.h"
#include "bake/surface.h"
#include "bake_in_process.h"
#include "oiio/image_io.h"
#include "scene/scene.h"
#include "scratch/fit_mips.h"
#include "scratch/mips.h"
#include "scratch/raster.h"
#include "scratch/roughness.h"

namespace {

namespace fs = std::filesystem;
using testing_cli::scratchDir;

std::string pitsScene(const std::string& extra = "", int samples = 2) {
  return "title = \"targets\"\n[geometry]\nshape = \"plane\"\nsegments = 8\n"
         "[material]\nex = 300\ney = 8\nbrushing = 30\n"
         "[normal_map.pits]\ncount = 60\nradius = [0.03, 0.06]\ndepth = [0.3, 0.8]\n"
         "stretch = [1, 6]\nsize = 48\nbits = 16\nseed = 3\nsamples = " +
         std::to_string(samples) + "\n" + extra;
}

// A PNG's channels as stored: alpha neither premultiplied nor divided out.
render::FloatImage readRaw(const fs::path& file) {
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO::ImageInput::open(file.string(), &config);
  EXPECT_TRUE(in) << file;
  render::FloatImage img;
  if (!in) return img;
  img.width = in->spec().width;
  img.height = in->spec().height;
  img.channels = in->spec().nchannels;
  img.pixels.resize(size_t(img.width) * size_t(img.height) * size_t(img.channels));
  EXPECT_TRUE(in->read_image(0, 0, 0, img.channels, OIIO::TypeDesc::FLOAT, img.pixels.data()));
  return img;
}

bake::ExportRequest requestOf(const std::string& text, const fs::path& dir) {
  bake::ExportRequest r;
  r.scene = scene::parseScene(text, "s.toml", dir);
  if (const auto it = r.scene.stageTables.find("export"); it != r.scene.stageTables.end())
    bake::exportTable().apply(r.params, it->second, "s.toml");
  r.targetDir = dir;
  return r;
}

constexpr double kQ16 = 1.0 / 65535;  // a 16-bit channel's step

}  // namespace

// Every target from one surface: the glTF maps of the same run give the lobe per texel
// (roughness = sqrt(α_lo), strength: α_hi = mix(α_lo, 1, s²)); each target's channels
// hold what MATH.md section 10.7 packs from it, and each set holds its files exactly.
TEST(ExportTargets, EachTargetsFilesHoldWhatWasPacked) {
  const fs::path dir = scratchDir("export-targets");
  bake::ExportRequest r = requestOf(
      // fit plain: the targets pack the plain lobes, which the two maps then hold too.
      pitsScene("[export]\ngltf_bits = 16\nfit = \"plain\"\ntarget = [\"gltf\", \"unreal\", "
                "\"unity-urp\", \"unity-hdrp\", \"godot\"]\n"),
      dir);
  r.roughnessMap = dir / "gltf_rough.png";
  r.anisotropyMap = dir / "gltf_aniso.png";
  const bake::StageResult result = bake::runExport(r, bake::Progress::none());

  // Each set complete, and nothing else under the targets' folders.
  const std::map<std::string, std::set<std::string>> sets = {
      {"gltf", {"s_gltf.gltf", "s_normal.png", "s_orm.png", "s_anisotropy.png"}},
      {"unreal", {"s_normal.png", "s_orm.png", "s_anisotropy.png", "s_tangent.png"}},
      {"unity-urp", {"s_normal.png", "s_metallic_smoothness.png"}},
      {"unity-hdrp", {"s_normal.png", "s_mask.png", "s_anisotropy.png", "s_tangent.png"}},
      {"godot", {"s_normal.png", "s_orm.png", "s_flowmap.png"}}};
  for (const auto& [target, files] : sets) {
    std::set<std::string> found;
    for (const auto& e : fs::directory_iterator(dir / target))
      found.insert(e.path().filename().string());
    EXPECT_EQ(found, files) << target;
  }
  EXPECT_EQ(bake::targetFilesOf(r).size(), 17u);

  const render::FloatImage rough = readRaw(r.roughnessMap), aniso = readRaw(r.anisotropyMap);
  const auto img = [&](const std::string& target, const std::string& map) {
    return readRaw(dir / target / ("s_" + map + ".png"));
  };
  const render::FloatImage unrealN = img("unreal", "normal"), urpN = img("unity-urp", "normal"),
                           hdrpN = img("unity-hdrp", "normal"), godotN = img("godot", "normal"),
                           gltfN = img("gltf", "normal");
  const render::FloatImage unrealOrm = img("unreal", "orm"), godotOrm = img("godot", "orm"),
                           gltfOrm = img("gltf", "orm");
  const render::FloatImage urpMs = img("unity-urp", "metallic_smoothness"),
                           hdrpMask = img("unity-hdrp", "mask");
  const render::FloatImage unrealA = img("unreal", "anisotropy"),
                           hdrpA = img("unity-hdrp", "anisotropy"),
                           unrealT = img("unreal", "tangent"), hdrpT = img("unity-hdrp", "tangent"),
                           godotF = img("godot", "flowmap"), gltfA = img("gltf", "anisotropy");
  ASSERT_EQ(urpMs.channels, 4);
  ASSERT_EQ(hdrpMask.channels, 4);
  ASSERT_EQ(godotF.channels, 4);
  const size_t texels = size_t(rough.width) * size_t(rough.height);
  ASSERT_EQ(size_t(hdrpMask.width) * size_t(hdrpMask.height), texels);
  size_t anisotropic = 0;
  for (size_t t = 0; t < texels; ++t) {
    const double lo = std::pow(rough.pixels[3 * t + 1], 2), s = aniso.pixels[3 * t + 2];
    const double hi = lo + (1 - lo) * s * s;
    anisotropic += hi > 1.5 * lo;
    const double kc = 0.5 * (lo + hi), kcA = (hi - lo) / (hi + lo);
    const double bu = std::sqrt(lo * hi), buA = std::min(1.0, (1 - lo / hi) / 0.9);
    const double iso = std::sqrt(0.5 * (lo * lo + hi * hi));
    const double tol = 2e-3;  // two 16-bit roundings through sqrt and squares
    // Metallic 1, occlusion 1 (the pits' map without [export] occlusion), roughness.
    for (const render::FloatImage* orm : {&unrealOrm, &godotOrm, &gltfOrm}) {
      EXPECT_NEAR(orm->pixels[3 * t], 1, kQ16);
      EXPECT_NEAR(orm->pixels[3 * t + 2], 1, kQ16);
    }
    EXPECT_NEAR(gltfOrm.pixels[3 * t + 1], rough.pixels[3 * t + 1], kQ16);
    EXPECT_NEAR(unrealOrm.pixels[3 * t + 1], std::sqrt(kc), tol) << t;
    EXPECT_NEAR(godotOrm.pixels[3 * t + 1], std::sqrt(bu), tol) << t;
    // Smoothness = 1 - roughness, metallic in R, occlusion in G, B 0.
    EXPECT_NEAR(urpMs.pixels[4 * t + 3], 1 - std::sqrt(iso), tol) << t;
    EXPECT_NEAR(hdrpMask.pixels[4 * t + 3], 1 - unrealOrm.pixels[3 * t + 1], 2 * kQ16) << t;
    for (const render::FloatImage* m : {&urpMs, &hdrpMask}) {
      EXPECT_NEAR(m->pixels[4 * t], 1, kQ16);
      EXPECT_NEAR(m->pixels[4 * t + 1], 1, kQ16);
      EXPECT_NEAR(m->pixels[4 * t + 2], 0, kQ16);
    }
    // Anisotropy in the engines' terms.
    EXPECT_NEAR(unrealA.pixels[3 * t], kcA, tol) << t;
    EXPECT_NEAR(hdrpA.pixels[3 * t], kcA, tol) << t;
    EXPECT_NEAR(godotF.pixels[4 * t + 3], buA, tol) << t;
    EXPECT_NEAR(gltfA.pixels[3 * t + 2], s, kQ16);
    // Green: DirectX for Unreal alone, on the normal and on the tangent.
    EXPECT_NEAR(unrealN.pixels[3 * t + 1], 1 - urpN.pixels[3 * t + 1], kQ16 + 1e-7);
    for (const render::FloatImage* n : {&hdrpN, &godotN, &gltfN})
      EXPECT_EQ(n->pixels[3 * t + 1], urpN.pixels[3 * t + 1]);
    EXPECT_NEAR(unrealT.pixels[3 * t + 1], 1 - hdrpT.pixels[3 * t + 1], kQ16 + 1e-7);
    EXPECT_EQ(godotF.pixels[4 * t], hdrpT.pixels[3 * t]);
    EXPECT_EQ(godotF.pixels[4 * t + 1], hdrpT.pixels[3 * t + 1]);
    // The direction without glTF's rotation: the glTF texture's turned back by it.
    const double rotation = result.summary["anisotropyRotation"].get<double>();
    const double gx = 2.0 * gltfA.pixels[3 * t] - 1, gy = 2.0 * gltfA.pixels[3 * t + 1] - 1;
    const double tx = 2.0 * hdrpT.pixels[3 * t] - 1, ty = 2.0 * hdrpT.pixels[3 * t + 1] - 1;
    const double c = std::cos(rotation), sn = std::sin(rotation);
    // Axes: d and -d are one.
    const double dot = (c * gx - sn * gy) * tx + (sn * gx + c * gy) * ty;
    EXPECT_NEAR(std::abs(dot), 1, 1e-3) << t;
  }
  EXPECT_GT(anisotropic, texels / 4);  // the lobe is brushed: a test that can fail
}

// Two targets in one bake share the one surface: drawn once, the convention applied when
// each file is written.
TEST(ExportTargets, TwoTargetsInOneBakeDrawTheSurfaceOnce) {
  const fs::path dir = scratchDir("export-targets-bake");
  const size_t before = bake::surfaceDrawCount();
  export_test::bakeInProcess(dir, pitsScene("[export]\ntarget = [\"unreal\", \"godot\"]\n"
                                            "[outputs]\ndir = \"out\"\nnormal_map = \"n.png\"\n"));
  EXPECT_EQ(bake::surfaceDrawCount() - before, 1u);
  const render::FloatImage dx = readRaw(dir / "out" / "unreal" / "s_normal.png"),
                           gl = readRaw(dir / "out" / "godot" / "s_normal.png");
  ASSERT_EQ(dx.pixels.size(), gl.pixels.size());
  size_t tilted = 0;
  for (size_t k = 1; k < dx.pixels.size(); k += 3) {
    EXPECT_NEAR(dx.pixels[k], 1 - gl.pixels[k], 1.0 / 255 + 1e-6);  // 0.5 rounds up both ways
    tilted += std::abs(gl.pixels[k] - 0.5) > 0.05;
  }
  EXPECT_GT(tilted, dx.pixels.size() / 30);
}

// An artist's map: the generated normal map (16-bit PNG, one sample a texel so that a
// texel's moments are its normal's) read back as [normal_map] file gives the same mips
// and roughness within the PNG's quantisation; declared DirectX, the same again.
TEST(ExportTargets, AnArtistsMapRoundTrips) {
  const fs::path dir = scratchDir("export-artist-map");
  for (const char* convention : {"opengl", "directx"}) {
    SCOPED_TRACE(convention);
    const std::string pits = pitsScene(
        std::string("convention = \"") + convention + "\"\n[export]\ngltf_bits = 16\n", 1);
    bake::ExportRequest generated = requestOf(pits, dir);
    generated.normalMips = dir / "gen_mips.exr";
    generated.roughnessMap = dir / "gen_rough.png";
    bake::runExport(generated, bake::Progress::none());
    bake::PitsRequest p;
    p.pits = generated.scene.pits->resolved;
    p.normalMap = dir / "artist.png";
    bake::runPits(p, bake::Progress::none());

    bake::ExportRequest fromFile = requestOf(
        std::string("[geometry]\nshape = \"plane\"\nsegments = 8\n[material]\nex = 300\n"
                    "ey = 8\nbrushing = 30\n[normal_map]\nfile = \"artist.png\"\nconvention = \"") +
            convention + "\"\n[export]\ngltf_bits = 16\n",
        dir);
    fromFile.normalMips = dir / "file_mips.exr";
    fromFile.roughnessMap = dir / "file_rough.png";
    fromFile.params.target = "unity-urp";
    bake::runExport(fromFile, bake::Progress::none());

    OIIO::ImageSpec spec;
    auto a = OIIO::ImageInput::open((dir / "gen_mips.exr").string());
    auto b = OIIO::ImageInput::open((dir / "file_mips.exr").string());
    ASSERT_TRUE(a && b);
    int levels = 0;
    for (int level = 0; a->seek_subimage(0, level); ++level, ++levels) {
      ASSERT_TRUE(b->seek_subimage(0, level)) << level;
      const size_t n = size_t(a->spec().width) * size_t(a->spec().height) * 3;
      std::vector<float> x(n), y(n);
      ASSERT_TRUE(a->read_image(0, level, 0, 3, OIIO::TypeDesc::FLOAT, x.data()));
      ASSERT_TRUE(b->read_image(0, level, 0, 3, OIIO::TypeDesc::FLOAT, y.data()));
      double worst = 0;
      for (size_t k = 0; k < n; ++k) worst = std::max(worst, double(std::abs(x[k] - y[k])));
      // The 16-bit PNG's step, and the half EXR's (2^-11 near 1) on both.
      EXPECT_LT(worst, 2e-3) << "level " << level;
    }
    EXPECT_FALSE(b->seek_subimage(0, levels));
    EXPECT_GE(levels, 6);
    const render::FloatImage ra = readRaw(dir / "gen_rough.png"),
                             rb = readRaw(dir / "file_rough.png");
    ASSERT_EQ(ra.pixels.size(), rb.pixels.size());
    for (size_t k = 1; k < ra.pixels.size(); k += 3)
      EXPECT_NEAR(ra.pixels[k], rb.pixels[k], 2e-3) << k / 3;
    EXPECT_TRUE(fs::exists(dir / "unity-urp" / "s_metallic_smoothness.png"));
  }
}

// The rule for a file's texels: renormalised as read; refused (naming the texel) where no
// normal facing out is held.
TEST(ExportTargets, ANormalMapFilesTexelsAreRenormalisedOrRefused) {
  const fs::path dir = scratchDir("export-texel-rule");
  render::FloatImage img;
  img.width = 2;
  img.height = 1;
  img.channels = 3;
  // (0.3, 0, 0.6): length 0.67, renormalised; then (0.5, 0.5, 0.5): n = 0.
  img.pixels = {0.65f, 0.5f, 0.8f, 0.5f, 0.5f, 0.5f};
  render::writeImage(dir / "bad.exr", img, {render::PixelType::Float, "zip"});
  try {
    bake::readNormalTexels(dir / "bad.exr", false);
    FAIL() << "a texel without a normal was passed on";
  } catch (const bake::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("texel (1, 0)"), std::string::npos) << e.what();
  }
  img.pixels = {0.65f, 0.5f, 0.8f, 0.5f, 0.25f, 0.9f};
  render::writeImage(dir / "ok.exr", img, {render::PixelType::Float, "zip"});
  const scratch::RasterMaps m = bake::readNormalTexels(dir / "ok.exr", true);
  ASSERT_EQ(m.normal.size(), 6u);
  const double x = 0.3, z = 0.6, len = std::hypot(x, z);
  EXPECT_NEAR(m.normal[0], x / len, 1e-6);
  EXPECT_NEAR(m.normal[2], z / len, 1e-6);
  EXPECT_NEAR(m.normal[4], 0.5 / std::hypot(0.5, 0.8), 1e-6);  // DirectX: y negated
  EXPECT_NEAR(m.moments[0], x / z, 1e-6);                      // E[sx] of the texel's own slope
  EXPECT_NEAR(m.moments[2], (x / z) * (x / z), 1e-6);
}

// [export] occlusion_rays: the traced occlusion (render/occlusion.h) in every target's
// occlusion channel, the same in each; below 1 in the pits, 1 on the flat.
TEST(ExportTargets, TheOcclusionGoesIntoEachTargetsOcclusionChannel) {
  const fs::path dir = scratchDir("export-targets-occlusion");
  bake::ExportRequest r =
      requestOf(pitsScene("[export]\ntarget = [\"unreal\", \"unity-hdrp\", \"unity-urp\"]\n"
                          "occlusion_rays = 32\n"),
                dir);
  const bake::StageResult result = bake::runExport(r, bake::Progress::none());
  const auto computed = result.summary["computed"].get<std::vector<std::string>>();
  EXPECT_NE(std::find(computed.begin(), computed.end(), "occlusion"), computed.end());
  const render::FloatImage orm = readRaw(dir / "unreal" / "s_orm.png"),
                           mask = readRaw(dir / "unity-hdrp" / "s_mask.png"),
                           ms = readRaw(dir / "unity-urp" / "s_metallic_smoothness.png");
  const size_t texels = size_t(orm.width) * size_t(orm.height);
  size_t occluded = 0, open = 0;
  for (size_t t = 0; t < texels; ++t) {
    EXPECT_EQ(orm.pixels[3 * t], mask.pixels[4 * t + 1]);
    EXPECT_EQ(orm.pixels[3 * t], ms.pixels[4 * t + 1]);
    occluded += orm.pixels[3 * t] < 0.9f;
    open += orm.pixels[3 * t] == 1.0f;
  }
  EXPECT_GT(occluded, texels / 50);
  EXPECT_GT(open, texels / 10);
}

// A normal map file's occlusion (MATH.md 10.8, 10.9): traced on the height integrated
// from its normals. The pits' map written as a 16-bit file and read back gives nearly the
// pits' own occlusion: the integration's ripples near the rims add some (the mean within
// 0.06 at 128², pits 4 to 8 texels across: measured 0.043), and the two maps go together
// (a correlation above 0.4, measured 0.65; a height unrelated to the pits gives about 0).
TEST(ExportTargets, ANormalMapFilesOcclusionIsThatOfItsIntegratedHeight) {
  const fs::path dir = scratchDir("export-file-occlusion");
  std::string scene = pitsScene("[export]\ntarget = \"unreal\"\nocclusion_rays = 64\n", 1);
  scene.replace(scene.find("size = 48"), 9, "size = 128");
  bake::ExportRequest pits = requestOf(scene, dir / "a");
  bake::runExport(pits, bake::Progress::none());
  bake::PitsRequest p;
  p.pits = pits.scene.pits->resolved;
  p.normalMap = dir / "artist.png";
  bake::runPits(p, bake::Progress::none());
  bake::ExportRequest file = requestOf(
      "[geometry]\nshape = \"plane\"\nsegments = 8\n[material]\nex = 300\ney = 8\n"
      "[normal_map]\nfile = \"artist.png\"\n[export]\ntarget = \"unreal\"\nocclusion_rays = 64\n",
      dir);
  file.targetDir = dir / "b";
  bake::runExport(file, bake::Progress::none());
  const render::FloatImage a = readRaw(dir / "a" / "unreal" / "s_orm.png"),
                           b = readRaw(dir / "b" / "unreal" / "s_orm.png");
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  const size_t texels = size_t(a.width) * size_t(a.height);
  double ma = 0, mb = 0;
  size_t occluded = 0;
  for (size_t t = 0; t < texels; ++t) {
    ma += a.pixels[3 * t];
    mb += b.pixels[3 * t];
    occluded += a.pixels[3 * t] < 0.9f;
  }
  ma /= double(texels);
  mb /= double(texels);
  double sab = 0, saa = 0, sbb = 0;
  for (size_t t = 0; t < texels; ++t) {
    const double da = a.pixels[3 * t] - ma, db = b.pixels[3 * t] - mb;
    sab += da * db;
    saa += da * da;
    sbb += db * db;
  }
  EXPECT_GT(occluded, texels / 50);  // the pits occlude: a test that can fail
  EXPECT_NEAR(mb, ma, 0.06);
  EXPECT_GT(sab / std::sqrt(saa * sbb), 0.4) << "means " << ma << " " << mb;
}

// [export] fit = "engine" (the default) with every target: each target's roughness and
// anisotropy channels hold the fit of MATH.md section 17.6, recomputed here: the gltf
// target the glTF's own textures (scratch::fitMipConsistent), Unreal, Unity and Godot the
// lobe of every box mip level about its normal (scratch::levelFits) in the target's terms
// (section 10.7) made consistent with the engine's mips (scratch::mipConsistentBase). Its
// box mips then come closer to each level's lobe than those of the plain level 0 do.
TEST(ExportTargets, EachTargetsFittedChannelsReadBack) {
  const fs::path dir = scratchDir("export-targets-fit");
  bake::ExportRequest r = requestOf(
      pitsScene("[export]\ngltf_bits = 16\ntarget = [\"gltf\", \"unreal\", \"unity-urp\", "
                "\"unity-hdrp\", \"godot\"]\n"),
      dir);
  r.roughnessMap = dir / "gltf_rough.png";
  r.anisotropyMap = dir / "gltf_aniso.png";
  const bake::StageResult result = bake::runExport(r, bake::Progress::none());
  const double rotation = result.summary["anisotropyRotation"].get<double>();

  // The surface as the export draws it, its box mips and each level's lobe.
  const scene::ResolvedPits& rp = r.scene.pits->resolved;
  scratch::RasterOptions ro = rp.raster;
  ro.wantMoments = true;
  const scratch::SurfaceMap surface = scratch::surfaceFromRaster(
      scratch::rasterize(scratch::PitField(bake::placePits(rp, bake::Progress::none())), ro));
  const scratch::AsLobe base{r.scene.ex, r.scene.ey, 30 * std::numbers::pi / 180};
  std::vector<scratch::SurfaceMap> chain = scratch::surfaceMips(surface);
  chain.resize(size_t(scratch::boxMipLevels(surface.width, surface.height)));
  ASSERT_EQ(chain.size(), 5u);  // 48² halves to 3²
  const scratch::FittedMaps gltf = scratch::fitMipConsistent(chain, base);
  // Per model, each level's (sqrt α, a) (MATH.md 10.7) and the consistent level 0.
  enum { KullaConty, Burley, Isotropic };
  std::array<std::vector<std::vector<float>>, 3> levels;
  for (const std::vector<float>& g :
       scratch::levelFits(chain, base, scratch::LevelLobe::AboutNormal)) {
    for (auto& l : levels) l.emplace_back(g.size() / 2);
    for (size_t k = 0; k < g.size() / 4; ++k) {
      const double lo = double(g[4 * k]) * g[4 * k], s = g[4 * k + 1];
      const double hi = lo + (1 - lo) * s * s;
      const double values[3][2] = {
          {std::sqrt(0.5 * (lo + hi)), (hi - lo) / (hi + lo)},
          {std::sqrt(std::sqrt(lo * hi)), std::min(1.0, (1 - lo / hi) / 0.9)},
          {std::sqrt(std::sqrt(0.5 * (lo * lo + hi * hi))), 0}};
      for (int m = 0; m < 3; ++m)
        for (int c = 0; c < 2; ++c)
          levels[size_t(m)].back()[2 * k + size_t(c)] = float(values[m][c]);
    }
  }
  std::array<std::vector<float>, 3> fit;
  for (int m = 0; m < 3; ++m)
    fit[size_t(m)] = scratch::mipConsistentBase(levels[size_t(m)], surface.width, surface.height, 2,
                                                {0, 1}, 0, 1);

  const auto img = [&](const std::string& target, const std::string& map) {
    return readRaw(dir / target / ("s_" + map + ".png"));
  };
  const render::FloatImage gltfOrm = img("gltf", "orm"), gltfA = img("gltf", "anisotropy"),
                           unrealOrm = img("unreal", "orm"), unrealA = img("unreal", "anisotropy"),
                           hdrpMask = img("unity-hdrp", "mask"),
                           hdrpA = img("unity-hdrp", "anisotropy"),
                           urpMs = img("unity-urp", "metallic_smoothness"),
                           godotOrm = img("godot", "orm"), godotF = img("godot", "flowmap");
  const render::FloatImage rough = readRaw(r.roughnessMap), aniso = readRaw(r.anisotropyMap);
  const size_t texels = size_t(surface.width) * size_t(surface.height);
  ASSERT_EQ(size_t(gltfOrm.width) * size_t(gltfOrm.height), texels);
  const double q = 0.5 * kQ16 + 1e-6;
  double moved = 0;
  size_t shorter = 0;  // directions the fit shortened (their weight in the engine's mean)
  for (size_t t = 0; t < texels; ++t) {
    // The gltf target: the glTF's own textures, roughness, strength and direction.
    EXPECT_NEAR(gltfOrm.pixels[3 * t + 1], gltf.gltf[4 * t], q) << t;
    EXPECT_NEAR(rough.pixels[3 * t + 1], gltf.gltf[4 * t], q) << t;
    EXPECT_NEAR(gltfA.pixels[3 * t + 2], gltf.gltf[4 * t + 1], q) << t;
    EXPECT_NEAR(aniso.pixels[3 * t + 2], gltf.gltf[4 * t + 1], q) << t;
    // The direction with its length (section 17.6), the same in both.
    for (int c = 0; c < 2; ++c)
      EXPECT_NEAR(gltfA.pixels[3 * t + size_t(c)], aniso.pixels[3 * t + size_t(c)], 2 * kQ16);
    const double a = std::atan2(double(gltf.gltf[4 * t + 3]), double(gltf.gltf[4 * t + 2])) -
                     rotation,
                 len = std::hypot(double(gltf.gltf[4 * t + 2]), double(gltf.gltf[4 * t + 3]));
    EXPECT_NEAR(2.0 * gltfA.pixels[3 * t] - 1, std::clamp(len * std::cos(a), -1.0, 1.0), 2 * q);
    EXPECT_NEAR(2.0 * gltfA.pixels[3 * t + 1] - 1, std::clamp(len * std::sin(a), -1.0, 1.0), 2 * q);
    shorter += len < 0.9;
    // Kulla and Conty's: Unreal's and HDRP's roughness (smoothness) and anisotropy.
    const float* kc = &fit[KullaConty][2 * t];
    EXPECT_NEAR(unrealOrm.pixels[3 * t + 1], kc[0], q) << t;
    EXPECT_NEAR(hdrpMask.pixels[4 * t + 3], 1 - kc[0], q) << t;
    EXPECT_NEAR(unrealA.pixels[3 * t], kc[1], q) << t;
    EXPECT_NEAR(hdrpA.pixels[3 * t], kc[1], q) << t;
    // Burley's (Godot) and the isotropic equivalent (URP smoothness).
    EXPECT_NEAR(godotOrm.pixels[3 * t + 1], fit[Burley][2 * t], q) << t;
    EXPECT_NEAR(godotF.pixels[4 * t + 3], fit[Burley][2 * t + 1], q) << t;
    EXPECT_NEAR(urpMs.pixels[4 * t + 3], 1 - fit[Isotropic][2 * t], q) << t;
    moved = std::max(moved, std::abs(double(kc[0]) - levels[KullaConty][0][2 * t]));
  }
  EXPECT_GT(moved, 0.02) << "the fit equals level 0's lobe: the check proves nothing";
  EXPECT_GT(shorter, 0u) << "no direction fitted: the length check proves nothing";
  // What an engine's box mips of Unreal's roughness show against each level's lobe: the
  // fitted level 0 closer in total than the plain one.
  const auto error = [&](std::vector<float> level0) {
    double e = 0;
    int w = surface.width, h = surface.height;
    for (size_t l = 0; l < chain.size(); ++l) {
      double s = 0;
      for (size_t k = 0; k < level0.size() / 2; ++k) {
        const double d = double(level0[2 * k]) - levels[KullaConty][l][2 * k];
        s += d * d;
      }
      e += s / double(level0.size() / 2);
      if (l + 1 == chain.size()) break;
      std::vector<float> next(size_t(w / 2) * size_t(h / 2) * 2);
      for (int j = 0; j < h / 2; ++j)
        for (int i = 0; i < w / 2; ++i)
          for (int c = 0; c < 2; ++c) {
            const auto at = [&](int x, int y) {
              return double(level0[2 * (size_t(y) * size_t(w) + size_t(x)) + size_t(c)]);
            };
            next[2 * (size_t(j) * size_t(w / 2) + size_t(i)) + size_t(c)] =
                float(0.25 * (at(2 * i, 2 * j) + at(2 * i + 1, 2 * j) + at(2 * i, 2 * j + 1) +
                              at(2 * i + 1, 2 * j + 1)));
          }
      level0 = std::move(next);
      w /= 2;
      h /= 2;
    }
    return e;
  };
  std::vector<float> read(2 * texels);
  for (size_t t = 0; t < texels; ++t) {
    read[2 * t] = unrealOrm.pixels[3 * t + 1];
    read[2 * t + 1] = unrealA.pixels[3 * t];
  }
  const double fitted = error(read), plain = error(levels[KullaConty][0]);
  RecordProperty("unreal_roughness_pyramid_error",
                 std::to_string(fitted) + " against plain " + std::to_string(plain));
  EXPECT_LT(fitted, 0.9 * plain);
}
