// The filtered techniques (filter moments, MATH.md section 16) in the preview: a flat map
// gives the unfiltered image; one texel a pixel at the finest level gives the unfiltered
// technique within the GLSL tolerance; the shader's widened lobe against libmdf's
// (mdf/filtered.h); and the filtered error against a 64-spp render of the same technique
// as the map's resolution rises against the image's.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstdio>
#include <tuple>

#include "gl_test_support.h"
#include "mdf/filtered.h"

namespace {

using render::GlBackend;
using render::Technique;

const std::vector<Technique> kFiltered = {Technique::Nmap,   Technique::Frame,
                                          Technique::Mdf,    Technique::MdfJacobian,
                                          Technique::Mobius, Technique::GltfAniso};

render::FloatImage constantImage(int side, std::vector<float> texel) {
  render::FloatImage img;
  img.width = img.height = side;
  img.channels = int(texel.size());
  for (size_t p = 0; p < size_t(side) * side; ++p)
    img.pixels.insert(img.pixels.end(), texel.begin(), texel.end());
  return img;
}

// A square of side 2 filling a size × size view exactly, seen head on: pixel (x, y) is at
// uv ((x + 0.5) / size, 1 - (y + 0.5) / size).
render::PreviewSetup planeSetup(int size) {
  render::PreviewSetup s;
  s.width = s.height = size;
  s.mesh = render::makePlane(2.0f, 1);
  s.fovYDegrees = 40;
  s.cameraPosition = {0, 0, float(1 / std::tan(20 * M_PI / 180))};
  s.lights = {{true, {0.4f, 0.3f, 1.5f}, {3, 3, 3}}};
  s.ex = 60;
  s.ey = 8;
  return s;
}

double maxRelDiff(const render::FloatImage& a, const render::FloatImage& b) {
  double peak = 0, worst = 0;
  for (float v : b.pixels) peak = std::max(peak, double(std::abs(v)));
  for (size_t k = 0; k < a.pixels.size(); ++k)
    worst = std::max(worst, std::abs(double(a.pixels[k]) - b.pixels[k]));
  return peak > 0 ? worst / peak : worst;
}

std::string name(Technique t) {
  std::string n(render::techniqueName(t));
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
}

// Each filtered technique against its unfiltered form drawn from the same setup: the
// largest difference relative to the peak, printed, at most `tolerance`.
void expectFilteredNearPlain(render::GlContext& ctx, const render::PreviewSetup& s,
                             const char* label, double tolerance) {
  render::PreviewRenderer r(ctx, s);
  for (Technique t : kFiltered) {
    r.render(t);
    const render::FloatImage plain = r.readColor();
    r.render(t, mdf::Filter::Moments);
    const render::FloatImage filtered = r.readColor();
    const double d = maxRelDiff(filtered, plain);
    std::printf("[filtered] %s, %s: max |filtered - unfiltered| / peak = %.3g\n", label,
                name(t).c_str(), d);
    EXPECT_LE(d, tolerance) << label << ", " << name(t);
  }
}

TEST(Filtered, AFlatMapGivesTheUnfilteredImage) {
  MDF_GL_CONTEXT_OR_SKIP(ctx, GlBackend::OSMesa);
  const render::FloatImage flat = constantImage(32, {0.5f, 0.5f, 1.0f});
  render::PreviewSetup s = testgl::sphereSetup(64);
  s.normalMap = &flat;
  s.tiling = {3, 2};
  s.filtered = true;
  expectFilteredNearPlain(*ctx, s, "flat map", 1e-6);
}

TEST(Filtered, OneTexelAPixelIsTheUnfilteredTechnique) {
  MDF_GL_CONTEXT_OR_SKIP(ctx, GlBackend::OSMesa);
  constexpr int kSide = 64;
  const render::FloatImage bumps = testgl::bumpNormalMap(kSide);
  render::PreviewSetup s = planeSetup(kSide);
  s.normalMap = &bumps;
  s.filtered = true;
  s.momentAnisotropy = 1;  // trilinear: llvmpipe's anisotropic footprint is wider than a texel
  expectFilteredNearPlain(*ctx, s, "one texel a pixel", 1e-3);
}

// Constant moments with a covariance: every footprint, at every level, has the same mean
// and covariance, so libmdf's filteredSpecularBrdf must give each pixel's f_s.
TEST(Filtered, GlslAgainstLibmdf) {
  MDF_GL_CONTEXT_OR_SKIP(ctx, GlBackend::OSMesa);
  const float sx = 0.25f, sy = -0.15f;
  const mdf::SlopeCov<float> c{0.012f, 0.004f, -0.003f};
  const render::FloatImage moments =
      constantImage(32, {sx, sy, c.xx + sx * sx, c.yy + sy * sy, c.xy + sx * sy});
  const render::FloatImage nmap = constantImage(32, {0.5f, 0.5f, 1.0f});
  render::PreviewSetup s = testgl::sphereSetup(80);
  s.tiling = {8, 8};  // minified everywhere: no magnification scaling of C
  s.normalMap = &nmap;
  s.slopeMoments = &moments;
  s.filtered = true;
  s.debugOutputs = true;
  render::PreviewRenderer r(*ctx, s);
  // C in the material frame: turned by the brushing as the slopes are.
  const float cb = std::cos(s.brushing), sb = std::sin(s.brushing);
  const mdf::SlopeCov<float> cm = mdf::congruence(cb, sb, -sb, cb, c);
  for (Technique t : kFiltered) {
    r.render(t, mdf::Filter::Moments);
    const render::FloatImage color = r.readColor();
    const auto dbg = r.readDebug();
    const mdf::Material<float> m{*render::techniqueVariant(t, mdf::Variant::Mdf),
                                 mdf::Lobe<float>(s.ex, s.ey),
                                 mdf::Vec3<float>(s.f0.x, s.f0.y, s.f0.z)};
    std::vector<mdf::Vec3<float>> cpu(color.pixels.size() / 3, mdf::Vec3<float>(0));
    std::vector<char> use(cpu.size(), 0);
    double peak = 0;
    for (size_t p = 0; p < cpu.size(); ++p) {
      const float* n = &dbg.normal.pixels[p * 4];
      const float* l = &dbg.light.pixels[p * 4];
      const float* v = &dbg.view.pixels[p * 4];
      if (l[3] != 1.0f) continue;
      const mdf::Vec3<float> nn(n[0], n[1], n[2]), ll(l[0], l[1], l[2]), vv(v[0], v[1], v[2]);
      if (vv.z < 0.1f || std::abs(glm::dot(nn, ll)) < 1e-3f || std::abs(glm::dot(nn, vv)) < 1e-3f)
        continue;
      use[p] = 1;
      cpu[p] = mdf::filteredSpecularBrdf(m, nn, cm, ll, vv);
      peak = std::max({peak, double(cpu[p].x), double(cpu[p].y), double(cpu[p].z)});
    }
    ASSERT_GT(peak, 0) << name(t);
    testgl::ErrorStats st;
    for (size_t p = 0; p < cpu.size(); ++p)
      if (use[p])
        for (int k = 0; k < 3; ++k)
          st.add(color.pixels[p * 3 + size_t(k)], cpu[p][k], 1e-3 * peak, peak);
    std::printf("[filtered] glsl vs cpu, %s: max rel %.3g over %ld values (small: %.3g of peak)\n",
                name(t).c_str(), st.maxRel, st.compared, st.maxAbsSmall);
    EXPECT_TRUE(st.finite);
    EXPECT_GT(st.compared, 1000) << name(t);
    EXPECT_LE(st.maxRel, 1e-3) << name(t);
    EXPECT_LE(st.maxAbsSmall, 1e-3) << name(t);
  }
}

// The box average of `factor`² pixels: a render at `factor` times the size as spp.
render::FloatImage downsample(const render::FloatImage& img, int factor) {
  render::FloatImage out;
  out.width = img.width / factor;
  out.height = img.height / factor;
  out.channels = 3;
  out.pixels.assign(size_t(out.width) * out.height * 3, 0.0f);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c)
        out.pixels[(size_t(y / factor) * out.width + x / factor) * 3 + size_t(c)] +=
            img.pixels[(size_t(y) * img.width + x) * 3 + size_t(c)] / float(factor * factor);
  return out;
}

double relRmse(const render::FloatImage& a, const render::FloatImage& ref) {
  double num = 0, den = 0;
  for (size_t k = 0; k < a.pixels.size(); ++k) {
    num += (double(a.pixels[k]) - ref.pixels[k]) * (double(a.pixels[k]) - ref.pixels[k]);
    den += double(ref.pixels[k]) * ref.pixels[k];
  }
  return std::sqrt(num / den);
}

// A tilted plane of bumps at 48² px, the map at 1/2, 2 and 8 texels a pixel (tiling): the
// unfiltered technique at 1 spp aliases more as the texels shrink; the filtered one's
// error against the 64-spp render of the same technique falls relative to it. frame and
// mobius: at every step (measured ratios 0.87, 0.60, 0.32 and 1.10, 0.42, 0.28, llvmpipe,
// trilinear moments); mdf only at 8 texels a pixel (0.99, 1.34, 0.69: its radial warp's
// J_T is taken as I).
TEST(Filtered, ErrorFallsAsTheMapsResolutionRises) {
  MDF_GL_CONTEXT_OR_SKIP(ctx, GlBackend::OSMesa);
  constexpr int kPx = 48, kSpp = 8;
  const render::FloatImage bumps = testgl::bumpNormalMap(64);
  for (Technique t : {Technique::Frame, Technique::Mobius, Technique::Mdf}) {
    double lastRatio = 1e9;
    for (float texelsPerPixel : {0.5f, 2.0f, 8.0f}) {
      const float tiling = texelsPerPixel * kPx / 64.0f;
      auto setup = [&](int size) {
        render::PreviewSetup s = planeSetup(size);
        s.model = glm::rotate(glm::mat4(1), 0.5f, glm::vec3(1, 0, 0));
        s.normalMap = &bumps;
        s.tiling = {tiling, tiling};
        s.filtered = true;
        return s;
      };
      render::PreviewRenderer big(*ctx, setup(kPx * kSpp));
      big.render(t);
      const render::FloatImage ref = downsample(big.readColor(), kSpp);
      render::PreviewRenderer small(*ctx, setup(kPx));
      small.render(t);
      const double e1 = relRmse(small.readColor(), ref);
      small.render(t, mdf::Filter::Moments);
      const double ef = relRmse(small.readColor(), ref);
      std::printf(
          "[filtered] %s, %.1f texels a pixel: rel. RMSE to 64 spp: 1 spp %.4f, "
          "filtered %.4f (ratio %.3f)\n",
          name(t).c_str(), texelsPerPixel, e1, ef, ef / e1);
      if (t != Technique::Mdf) {
        if (texelsPerPixel > 1) {
          EXPECT_LT(ef, e1) << name(t) << " at " << texelsPerPixel;
        }
        EXPECT_LT(ef / e1, lastRatio) << name(t) << " at " << texelsPerPixel;
      }
      if (texelsPerPixel > 4) {
        EXPECT_LT(ef, 0.75 * e1) << name(t) << " at " << texelsPerPixel;
      }
      lastRatio = ef / e1;
    }
  }
}

}  // namespace
