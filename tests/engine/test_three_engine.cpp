// A real engine on the exported glTF: three.js (npm three) in headless Chromium
// (WebGL2 on SwiftShader) draws the file that `mdfbake bake` writes, from its camera and
// lit by the scene's lights (render.mjs, engine.js), and the image is compared with the
// preview's gltf-aniso image of the same scene, which shades the exported maps as
// KHR_materials_anisotropy defines them (MATH.md section 11). Both are tone-mapped to
// 8 bits the same way (render::toneMapToSrgb at the scene's exposure, rounded to /255);
// the figure is the mean absolute difference over the sphere's pixels and the three
// channels, in 1/255.
//
// three.js is drawn twice: set to the extension's model (engine.js says how) and as it
// ships. The first must be within kTolerance of gltf-aniso; the second is reported.
// Files made wrong on purpose (anisotropyRotation turned by +90°, the normal map's green
// channel flipped) must miss by several times the tolerance, so that the comparison can
// tell a convention error from agreement.
//
// Needs node, Chromium and build/npm's three and puppeteer-core (scripts/setup.sh
// installs them); without them each test says what is missing and is skipped.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../cli/cli_harness.h"
#include "oiio/contact_sheet.h"
#include "oiio/image_io.h"

namespace fs = std::filesystem;
using testing_cli::readFile;
using testing_cli::scratchDir;

namespace {

// In 1/255 of the tone-mapped value. Both draw the same mesh from the same camera under
// the same lights with the same texels; besides the model they differ in the rasteriser
// (SwiftShader, the preview's GL) and in filtering and mips (of 8-bit texels in the
// browser, of float ones in the preview).
constexpr double kTolerance = 1.0;
// A wrong file must miss by at least this many tolerances.
constexpr double kWrongMargin = 4.0;
constexpr int kSize = 256;  // pixels of both images

fs::path npmModules() {
  if (const char* e = std::getenv("MDF_NPM_MODULES")) return e;
  return fs::path(MDF_SOURCE_DIR) / "build/npm/node_modules";
}

// Chromium's executable itself (Debian's /usr/bin/chromium is a shell wrapper).
fs::path chromium() {
  if (const char* e = std::getenv("MDF_CHROMIUM")) return e;
  for (const char* p : {"/usr/lib/chromium/chromium", "/usr/bin/chromium"})
    if (fs::exists(p)) return p;
  return {};
}

// Why three.js cannot run here, or "" when it can.
std::string engineMissing() {
  if (std::system("node --version > /dev/null 2>&1") != 0)
    return "node is not installed: the engine test is skipped";
  if (chromium().empty() || !fs::exists(chromium()))
    return "Chromium is not installed" +
           (chromium().empty() ? std::string() : " at " + chromium().string()) +
           " (Debian package chromium; scripts/setup.sh installs it): the engine test is skipped";
  for (const char* p : {"three", "puppeteer-core"})
    if (!fs::exists(npmModules() / p / "package.json"))
      return std::string(p) + " is not installed in " + npmModules().string() +
             " (scripts/setup.sh installs it when npm can reach its registry): the engine "
             "test is skipped";
  return "";
}

struct Light {
  bool point;
  double x, y, z, intensity;
};
// The built-in default scene's lights.
const Light kLights[] = {{false, -0.5, 0.6, 0.8, 3.0}, {true, 2.5, -0.5, 2.0, 6.0}};

struct Case {
  std::string name;
  bool pitted;
  double ex, ey, brushingDeg;
};

// Uniform maps: the perturbed normal is (nearly) the geometric one, so a tangent built in
// either's frame is the same. Pitted maps: the two frames part, and the comparison holds
// where gltf-aniso builds its tangent in the geometric frame as the extension does, and
// shades where the perturbed normal faces away from the eye as the extension's sample
// implementation and three.js do, with ñ·v and ñ·h clamped at 0 (MATH.md section 11).
const Case kUniform[] = {{"uniform-b0", false, 200, 10, 0},
                         {"uniform-b30", false, 200, 10, 30},
                         {"uniform-b90", false, 200, 10, 90},
                         {"uniform-iso", false, 100, 100, 0}};
const Case kPitted[] = {{"pitted-b0", true, 200, 10, 0},
                        {"pitted-b30", true, 200, 10, 30},
                        {"pitted-b90", true, 200, 10, 90},
                        {"pitted-iso", true, 100, 100, 0}};

// A sphere of aluminium under the two lights, no environment, a black background, its
// glTF and gltf-aniso's image baked into dir/name; 64 segments rather than 96 halve the
// glTF the browser loads, and both draw the same mesh. Every map is 8 bits, as the glTF's
// textures are by default and as a browser reads them, so that the preview and three.js
// shade the same texels. Uniform maps are pits with none: 8 bits hold the flat normal as
// (128, 128, 255), tilted by 0.32°, the same in both. Pitted maps are fig4-pits at 256²
// over 2 x 1 tiles (texels about the size of the pixels, so that mip selection plays
// little part).
fs::path bake(const fs::path& dir, const Case& c) {
  std::ostringstream s;
  s << "title = \"engine " << c.name << "\"\n"
    << "[render]\nsize = " << kSize << "\ntechniques = [\"gltf-aniso\"]\nbackground = [0, 0, 0]\n"
    << "[geometry]\nshape = \"sphere\"\nsegments = 64\n"
    << "[material]\nex = " << c.ex << "\ney = " << c.ey
    << "\nmetal = \"aluminium\"\nbrushing = " << c.brushingDeg << "\n";
  for (const Light& l : kLights) {
    s << "[[light]]\n";
    if (l.point)
      s << "type = \"point\"\nposition = [" << l.x << ", " << l.y << ", " << l.z << "]\n";
    else
      s << "direction = [" << l.x << ", " << l.y << ", " << l.z << "]\n";
    s << "intensity = " << l.intensity << "\n";
  }
  s << "[normal_map]\ntiling = [2, 1]\n[normal_map.pits]\n"
    << (c.pitted ? "preset = \"fig4-pits\"\nsize = 256\nseed = 7\nbits = 8\n"
                 : "count = 0\nsize = 64\nbits = 8\n")
    << "[preview]\nframes = 0\n"
    << "[outputs]\ndir = \"" << c.name << "\"\nnormal_map = \"normal.png\"\npreview = \"p.png\"\n"
    << "gltf = \"s.gltf\"\n";
  const fs::path scene = dir / (c.name + ".toml");
  std::ofstream(scene) << s.str();
  const testing_cli::Result r = testing_cli::run("bake --quiet " + scene.string());
  if (r.status != 0)
    throw std::runtime_error("mdfbake bake " + scene.string() + " exited " +
                             std::to_string(r.status) + ": " + r.err);
  const fs::path out = dir / c.name;
  // The comparison holds only if both shade the same normals: the preview reads the
  // bake's normal map, three.js the glTF's.
  if (render::readImage(out / "normal.png").pixels !=
      render::readImage(out / "s_normal.png").pixels)
    throw std::runtime_error(c.name + ": the glTF's normal map is not the preview's");
  return out;
}

// A file made wrong on purpose beside the correct one: anisotropyRotation turned by +90°
// (the lobe's axes swapped), or the normal map's green channel flipped (the DirectX
// convention read as OpenGL's).
fs::path rotatedCopy(const fs::path& dir) {
  nlohmann::json g = nlohmann::json::parse(readFile(dir / "s.gltf"));
  nlohmann::json& aniso = g["materials"][0]["extensions"]["KHR_materials_anisotropy"];
  aniso["anisotropyRotation"] = aniso.value("anisotropyRotation", 0.0) + std::numbers::pi / 2;
  std::ofstream(dir / "rotated.gltf") << g.dump();
  return "rotated.gltf";
}

fs::path greenFlippedCopy(const fs::path& dir) {
  auto in = OIIO::ImageInput::open((dir / "s_normal.png").string());
  if (!in) throw std::runtime_error(OIIO::geterror());
  const OIIO::ImageSpec spec = in->spec();
  if (spec.nchannels != 3 || spec.format != OIIO::TypeDesc::UINT8)
    throw std::runtime_error("s_normal.png: expected 8-bit RGB");
  std::vector<uint8_t> px(size_t(spec.width) * spec.height * 3);
  if (!in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data()))
    throw std::runtime_error(in->geterror());
  in->close();
  for (size_t i = 1; i < px.size(); i += 3) px[i] = uint8_t(255 - px[i]);
  const std::string flipped = (dir / "flipped_normal.png").string();
  auto out = OIIO::ImageOutput::create(flipped);
  if (!out || !out->open(flipped, spec) || !out->write_image(OIIO::TypeDesc::UINT8, px.data()))
    throw std::runtime_error("cannot write " + flipped);
  out->close();
  nlohmann::json g = nlohmann::json::parse(readFile(dir / "s.gltf"));
  const int texture = g["materials"][0]["normalTexture"]["index"].get<int>();
  g["images"][g["textures"][texture]["source"].get<int>()]["uri"] = "flipped_normal.png";
  std::ofstream(dir / "flipped.gltf") << g.dump();
  return "flipped.gltf";
}

// Draws each glTF with three.js, all in one browser process (render.mjs): "gltf" relative
// to dir, "out" {model: raw float32 RGBA file}.
void renderWithThree(const fs::path& dir, const nlohmann::json& cases) {
  nlohmann::json job = {{"npm", npmModules().string()},
                        {"chromium", chromium().string()},
                        {"size", kSize},
                        {"lights", nlohmann::json::array()},
                        {"cases", cases}};
  for (const Light& l : kLights)
    job["lights"].push_back({{"point", l.point},
                             {"position", {l.x, l.y, l.z}},
                             {"color", {l.intensity, l.intensity, l.intensity}}});
  std::ofstream(dir / "job.json") << job.dump(1);
  const fs::path log = dir / "render.log";
  const std::string cmd = "node " +
                          (fs::path(MDF_SOURCE_DIR) / "tests/engine/render.mjs").string() + " " +
                          (dir / "job.json").string() + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  const std::string text = readFile(log);
  std::printf("%s", text.c_str());
  if (status != 0) throw std::runtime_error("render.mjs failed:\n" + text);
}

// The tone-mapped 8-bit image: exposure 1 (the scenes' own), x / (1 + x), sRGB.
std::vector<int> toEightBit(const render::FloatImage& linear) {
  const render::FloatImage srgb = render::toneMapToSrgb(linear, 1.0f);
  std::vector<int> out(srgb.pixels.size());
  for (size_t i = 0; i < out.size(); ++i)
    out[i] = int(std::lround(std::clamp(srgb.pixels[i], 0.0f, 1.0f) * 255.0f));
  return out;
}

struct Difference {
  double mean = 0;  // over the covered pixels and three channels, in 1/255
  int covered = 0;  // pixels three.js drew the mesh in
  int edge = 0;     // pixels the preview drew lit but three.js left empty
};

// three.js's image against the preview's gltf-aniso EXR.
Difference compare(const fs::path& threeRaw, const fs::path& previewExr) {
  const render::FloatImage preview = render::readImage(previewExr);
  const std::string bytes = readFile(threeRaw);
  if (preview.width != kSize || preview.height != kSize ||
      bytes.size() != size_t(kSize) * kSize * 4 * sizeof(float))
    throw std::runtime_error(threeRaw.string() + " or " + previewExr.string() + ": not " +
                             std::to_string(kSize) + "² pixels");
  render::FloatImage three;
  three.width = three.height = kSize;
  three.channels = 4;
  three.pixels.resize(size_t(kSize) * kSize * 4);
  std::memcpy(three.pixels.data(), bytes.data(), bytes.size());
  const std::vector<int> a = toEightBit(three), b = toEightBit(preview);
  Difference d;
  long sum = 0;
  for (size_t p = 0; p < size_t(kSize) * kSize; ++p) {
    long diff = 0;
    for (size_t c = 0; c < 3; ++c) diff += std::abs(a[3 * p + c] - b[3 * p + c]);
    if (three.pixels[4 * p + 3] > 0) {
      ++d.covered;
      sum += diff;
    } else if (b[3 * p] + b[3 * p + 1] + b[3 * p + 2] > 0) {
      ++d.edge;
    }
  }
  d.mean = d.covered > 0 ? double(sum) / (3.0 * d.covered) : HUGE_VAL;
  return d;
}

struct Figures {
  Difference extension, stock;
};

// Everything is baked and drawn once for the suite (one browser start), then each test
// reads its figures.
class Engine : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    skipped_ = engineMissing();
    if (!skipped_.empty()) return;
    try {
      const fs::path dir = scratchDir("engine");
      nlohmann::json cases = nlohmann::json::array();
      for (const auto* group : {&kUniform, &kPitted})
        for (const Case& c : *group) {
          bake(dir, c);
          cases.push_back(
              {{"gltf", c.name + "/s.gltf"},
               {"out",
                {{"extension", c.name + "/extension.f32"}, {"stock", c.name + "/stock.f32"}}}});
        }
      const fs::path rotated = rotatedCopy(dir / kRotatedCase.name),
                     flipped = greenFlippedCopy(dir / kFlippedCase.name);
      cases.push_back({{"gltf", (fs::path(kRotatedCase.name) / rotated).string()},
                       {"out", {{"extension", kRotatedCase.name + "/rotated.f32"}}}});
      cases.push_back({{"gltf", (fs::path(kFlippedCase.name) / flipped).string()},
                       {"out", {{"extension", kFlippedCase.name + "/flipped.f32"}}}});
      renderWithThree(dir, cases);

      for (const auto* group : {&kUniform, &kPitted})
        for (const Case& c : *group) {
          const fs::path exr = dir / c.name / "p_gltf-aniso.exr";
          const Figures f{compare(dir / c.name / "extension.f32", exr),
                          compare(dir / c.name / "stock.f32", exr)};
          std::printf(
              "engine: %-12s three.js with the extension's model %6.3f/255, stock three.js "
              "%6.3f/255 (mean over %d pixels; %d lit in the preview only)\n",
              c.name.c_str(), f.extension.mean, f.stock.mean, f.extension.covered,
              f.extension.edge);
          figures_[c.name] = f;
        }
      rotated_ = compare(dir / kRotatedCase.name / "rotated.f32",
                         dir / kRotatedCase.name / "p_gltf-aniso.exr");
      flipped_ = compare(dir / kFlippedCase.name / "flipped.f32",
                         dir / kFlippedCase.name / "p_gltf-aniso.exr");
      std::printf(
          "engine: wrong files, with the extension's model against the correct file's "
          "gltf-aniso: anisotropyRotation + 90° on %s %.3f/255, green flipped on %s "
          "%.3f/255\n",
          kRotatedCase.name.c_str(), rotated_.mean, kFlippedCase.name.c_str(), flipped_.mean);
      std::fflush(stdout);
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  }

  void SetUp() override {
    if (!skipped_.empty()) GTEST_SKIP() << skipped_;
    ASSERT_TRUE(error_.empty()) << error_;
  }

  // The sphere fills most of the frame (a wrong camera draws little of it), and the two
  // images cover the same pixels.
  static void expectSameFraming(const std::string& name, const Difference& d) {
    EXPECT_GT(d.covered, kSize * kSize / 2) << name << ": three.js drew little of the sphere";
    EXPECT_LT(d.edge, kSize * 4) << name << ": the two images do not cover the same pixels";
  }

  static void expectWithinTolerance(const Case (&cases)[4]) {
    for (const Case& c : cases) {
      const Figures& f = figures_.at(c.name);
      expectSameFraming(c.name, f.extension);
      EXPECT_LE(f.extension.mean, kTolerance)
          << c.name << ": three.js with the extension's model differs from gltf-aniso by "
          << f.extension.mean << "/255 (stock three.js " << f.stock.mean << "/255)";
    }
  }

  static inline const Case& kRotatedCase = kUniform[1];  // brushed 30°
  static inline const Case& kFlippedCase = kPitted[1];
  static inline std::string skipped_, error_;
  static inline std::map<std::string, Figures> figures_;
  static inline Difference rotated_, flipped_;
};

}  // namespace

TEST_F(Engine, UniformMapsMatchTheExtensionModel) {
  expectWithinTolerance(kUniform);
}

TEST_F(Engine, PittedMapsMatchTheExtensionModel) {
  expectWithinTolerance(kPitted);
}

TEST_F(Engine, WrongFilesMissByMoreThanTheTolerance) {
  expectSameFraming("rotated", rotated_);
  expectSameFraming("flipped", flipped_);
  EXPECT_GE(rotated_.mean, kWrongMargin * kTolerance)
      << "anisotropyRotation + 90° is not told from the right file";
  EXPECT_GE(flipped_.mean, kWrongMargin * kTolerance)
      << "the flipped green channel is not told from the right file";
}
