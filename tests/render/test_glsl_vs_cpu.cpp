// CPU against GLSL: each technique renders a small sphere with a bump
// normal map; the debug attachments give, per pixel, the ñ, l and v the shader used (in
// the material frame); libmdf in float shades the same pixel, and the two must agree to
// 1e-3 relative, away from silhouettes, on every compiled-in backend. Plus the Δ = 0
// identity: without a normal map every Ashikhmin–Shirley variant reduces to eq. 1.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <tuple>

#include "gl_test_support.h"
#include "mdf/brdf.h"
#include "mdf/lut.h"

namespace {

using render::GlBackend;
using render::Technique;

constexpr int kSize = 96;
constexpr double kTolerance = 1e-3;

// The shading of libmdf for one pixel: D and f_s (brdf.h) for technique t.
struct CpuShade {
  float d = 0;
  mdf::Vec3<float> f{0};
};

CpuShade cpuShade(Technique t, const render::PreviewSetup& s, const mdf::LutImage* lutMdf,
                  const mdf::LutImage* lutWarp, mdf::Vec3<float> n, mdf::Vec3<float> l,
                  mdf::Vec3<float> v) {
  const auto tilt = mdf::Tilt<float>::fromNormal(n);
  const mdf::Lobe<float> lobe{s.ex, s.ey};
  const mdf::Vec3<float> f0(s.f0.x, s.f0.y, s.f0.z);
  CpuShade out;
  if (t == Technique::GltfAniso) {
    // The D the BRDF takes (at the clamped ñ·h), lit wherever ñ·l > 0 (MATH.md section 11).
    out.f = mdf::gltfAnisoBrdf(mdf::GltfAnisotropy<float>::fromLobe(lobe), f0, tilt, l, v, &out.d);
    return out;
  }
  if (t != Technique::LutMdf && t != Technique::LutWarp) {
    const mdf::Material<float> m{*render::techniqueVariant(t, s.lutVariant), lobe, f0};
    out.f = mdf::specularBrdf(m, tilt, l, v);
    const mdf::Vec3<float> h = glm::normalize(l + v);
    out.d = glm::dot(tilt.normal(), l) > 0 && glm::dot(tilt.normal(), v) > 0
                ? mdf::deformedMdf(m.variant, lobe, tilt, h)
                : 0.0f;
    return out;
  }
  // specularBrdf with D from the table, as lookupLut interpolates it.
  const mdf::Vec3<float> nn = tilt.normal();
  const float nl = glm::dot(nn, l), nv = glm::dot(nn, v);
  if (!(nl > 0) || !(nv > 0)) return out;
  const mdf::Vec3<float> h = glm::normalize(l + v);
  const float hk = glm::dot(h, l);
  if (!(hk > 0) || h.z < 0) return out;
  const mdf::Vec2<double> q(h.x, h.y), delta(tilt.delta.x, tilt.delta.y);
  if (t == Technique::LutMdf) {
    out.d = mdf::lookupLut(*lutMdf, q, delta);
  } else {
    const mdf::Vec2<float> p(mdf::lookupLut(*lutWarp, q, delta, 0),
                             mdf::lookupLut(*lutWarp, q, delta, 1));
    out.d = std::exp(mdf::logAnisoMdf(lobe, p.x, p.y, mdf::diskZ(p)));
    if (s.lutVariant == mdf::Variant::MdfJacobian) out.d *= mdf::lookupLut(*lutWarp, q, delta, 2);
  }
  out.f = mdf::schlickFresnel(f0, hk) * (out.d / (4 * hk * std::max(nl, nv)));
  return out;
}

class GlslVsCpu : public ::testing::TestWithParam<std::tuple<GlBackend, Technique>> {};

TEST_P(GlslVsCpu, MaxRelativeErrorAwayFromSilhouettes) {
  const auto [backend, technique] = GetParam();
  MDF_GL_CONTEXT_OR_SKIP(ctx, backend);

  const render::FloatImage nmap = testgl::bumpNormalMap(64);
  render::PreviewSetup s = testgl::sphereSetup(kSize);
  s.normalMap = &nmap;
  s.tiling = {3, 2};
  s.debugOutputs = true;
  s.lutVariant = technique == Technique::LutWarp ? mdf::Variant::MdfJacobian : mdf::Variant::Mdf;
  mdf::LutImage lutMdf, lutWarp;
  if (technique == Technique::LutMdf) {
    lutMdf =
        mdf::tabulate(mdf::LutContent::Mdf, s.lutVariant, {double(s.ex), double(s.ey)}, {12, 32});
    s.lutMdf = &lutMdf;
  }
  if (technique == Technique::LutWarp) {
    lutWarp = mdf::tabulate(mdf::LutContent::Warp, s.lutVariant, {}, {12, 32});
    s.lutWarp = &lutWarp;
  }
  render::PreviewRenderer r(*ctx, s);
  r.render(technique);
  const render::FloatImage color = r.readColor();
  const auto dbg = r.readDebug();

  // Pass 1: the CPU values and their peaks; pass 2: the errors.
  const size_t pixels = size_t(kSize) * kSize;
  std::vector<CpuShade> cpu(pixels);
  std::vector<char> use(pixels, 0);
  double peakD = 0, peakF = 0;
  long litBelowView = 0;  // pixels lit with v below ñ's horizon (gltf-aniso, MATH.md 11)
  for (size_t p = 0; p < pixels; ++p) {
    const float* n = &dbg.normal.pixels[p * 4];
    const float* l = &dbg.light.pixels[p * 4];
    const float* v = &dbg.view.pixels[p * 4];
    if (l[3] != 1.0f) continue;  // background
    const mdf::Vec3<float> nn(n[0], n[1], n[2]), ll(l[0], l[1], l[2]), vv(v[0], v[1], v[2]);
    // Silhouettes and horizons: the geometric normal nearly perpendicular to v, or ñ·l,
    // ñ·v so close to 0 that GPU and CPU may disagree on the cut.
    if (vv.z < 0.1f || std::abs(glm::dot(nn, ll)) < 1e-3f || std::abs(glm::dot(nn, vv)) < 1e-3f)
      continue;
    use[p] = 1;
    cpu[p] = cpuShade(technique, s, s.lutMdf, s.lutWarp, nn, ll, vv);
    if (glm::dot(nn, vv) < 0 && cpu[p].f.x > 0) ++litBelowView;
    peakD = std::max(peakD, double(cpu[p].d));
    peakF = std::max({peakF, double(cpu[p].f.x), double(cpu[p].f.y), double(cpu[p].f.z)});
  }
  ASSERT_GT(peakD, 0) << "nothing lit: the test scene is wrong";
  testgl::ErrorStats statD, statF;
  for (size_t p = 0; p < pixels; ++p) {
    if (!use[p]) continue;
    statD.add(dbg.normal.pixels[p * 4 + 3], cpu[p].d, 1e-3 * peakD, peakD);
    for (int c = 0; c < 3; ++c)
      statF.add(color.pixels[p * 3 + c], cpu[p].f[c], 1e-3 * peakF, peakF);
  }
  std::printf(
      "[glsl-vs-cpu] backend=%s technique=%s D: max rel %.3g over %ld px (small: %.3g of peak); "
      "f_s: max rel %.3g over %ld values; %ld px lit with v below ñ's horizon\n",
      std::string(render::glBackendName(backend)).c_str(),
      std::string(render::techniqueName(technique)).c_str(), statD.maxRel, statD.compared,
      statD.maxAbsSmall, statF.maxRel, statF.compared, litBelowView);
  EXPECT_TRUE(statD.finite && statF.finite) << "a NaN or inf in the GPU output";
  EXPECT_GT(statD.compared, 500) << "too few pixels to compare";
  EXPECT_LE(statD.maxRel, kTolerance);
  EXPECT_LE(statF.maxRel, kTolerance);
  EXPECT_LE(statD.maxAbsSmall, kTolerance);
  // gltf-aniso lights a v below ñ's horizon (the bump map's walls facing away from the eye;
  // measured: 483 px), the other techniques never do.
  if (technique == Technique::GltfAniso) {
    EXPECT_GT(litBelowView, 100);
  } else {
    EXPECT_EQ(litBelowView, 0);
  }
}

std::string techniqueName(const ::testing::TestParamInfo<std::tuple<GlBackend, Technique>>& info) {
  std::string name = fmt::format("{}_{}", render::glBackendName(std::get<0>(info.param)),
                                 render::techniqueName(std::get<1>(info.param)));
  for (char& c : name)
    if (c == '-') c = '_';
  return name;
}

INSTANTIATE_TEST_SUITE_P(
    AllTechniques, GlslVsCpu,
    ::testing::Combine(::testing::Values(GlBackend::OSMesa, GlBackend::Egl),
                       ::testing::Values(Technique::Aniso, Technique::Nmap, Technique::Frame,
                                         Technique::Mdf, Technique::MdfJacobian, Technique::Mobius,
                                         Technique::GltfAniso, Technique::LutMdf,
                                         Technique::LutWarp)),
    techniqueName);

// Without a normal map Δ = 0 and every variant is eq. 1: the six renders agree (to float
// rounding: the variants reach D by different arithmetic).
class DeltaZeroIdentity : public ::testing::TestWithParam<GlBackend> {};

TEST_P(DeltaZeroIdentity, AllVariantsRenderTheSameImage) {
  MDF_GL_CONTEXT_OR_SKIP(ctx, GetParam());
  render::PreviewSetup s = testgl::sphereSetup(kSize);
  s.ex = 200;
  s.ey = 10;
  render::PreviewRenderer r(*ctx, s);
  r.render(Technique::Aniso);
  const render::FloatImage ref = r.readColor();
  double peak = 0;
  for (float x : ref.pixels) peak = std::max(peak, double(x));
  ASSERT_GT(peak, 0);
  for (Technique t : {Technique::Nmap, Technique::Frame, Technique::Mdf, Technique::MdfJacobian,
                      Technique::Mobius}) {
    r.render(t);
    const render::FloatImage img = r.readColor();
    double maxRel = 0;
    long compared = 0;
    for (size_t k = 0; k < ref.pixels.size(); ++k) {
      const double a = ref.pixels[k], b = img.pixels[k];
      if (a >= 1e-3 * peak) {
        maxRel = std::max(maxRel, std::abs(a - b) / a);
        ++compared;
      } else {
        maxRel = std::max(maxRel, std::abs(a - b) / peak);
      }
    }
    std::printf("[delta-zero] backend=%s %s vs aniso: max rel %.3g over %ld values\n",
                std::string(render::glBackendName(GetParam())).c_str(),
                std::string(render::techniqueName(t)).c_str(), maxRel, compared);
    EXPECT_GT(compared, 300);
    EXPECT_LE(maxRel, 1e-4) << render::techniqueName(t);
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, DeltaZeroIdentity,
                         ::testing::Values(GlBackend::OSMesa, GlBackend::Egl),
                         [](const auto& p) { return std::string(render::glBackendName(p.param)); });

// gltf-aniso with the export's per-texel glTF map (PreviewSetup::gltfMap, as
// scratch::MaterialMaps::gltf holds it): a map of the material's own lobe (its direction
// turned into tangent space by the brushing angle) renders the image without a map within
// 1e-5; a map of another roughness, strength and direction is shaded as libmdf shades
// that material, within the tolerance above.
class GltfMap : public ::testing::TestWithParam<GlBackend> {};

render::FloatImage constantGltfMap(float roughness, float strength, float angle) {
  render::FloatImage m;
  m.width = m.height = 8;
  m.channels = 4;
  for (int k = 0; k < 64; ++k)
    m.pixels.insert(m.pixels.end(), {roughness, strength, std::cos(angle), std::sin(angle)});
  return m;
}

TEST_P(GltfMap, ShadesTheMaterialOfTheMap) {
  MDF_GL_CONTEXT_OR_SKIP(ctx, GetParam());
  const render::FloatImage nmap = testgl::bumpNormalMap(64);
  render::PreviewSetup s = testgl::sphereSetup(kSize);
  s.normalMap = &nmap;
  s.tiling = {3, 2};
  s.debugOutputs = true;
  render::FloatImage plainImage;
  {
    render::PreviewRenderer r(*ctx, s);
    r.render(Technique::GltfAniso);
    plainImage = r.readColor();
  }
  const auto own = mdf::GltfAnisotropy<float>::fromLobe({s.ex, s.ey});
  const render::FloatImage ownMap =
      constantGltfMap(std::sqrt(own.alphaRoughness), own.strength,
                      std::atan2(own.direction.y, own.direction.x) + s.brushing);
  s.gltfMap = &ownMap;
  {
    render::PreviewRenderer r(*ctx, s);
    r.render(Technique::GltfAniso);
    const render::FloatImage img = r.readColor();
    double peak = 0, worst = 0;
    for (float x : plainImage.pixels) peak = std::max(peak, double(x));
    ASSERT_GT(peak, 0);
    for (size_t k = 0; k < img.pixels.size(); ++k)
      worst = std::max(worst, std::abs(double(img.pixels[k]) - plainImage.pixels[k]) /
                                  std::max(double(plainImage.pixels[k]), 1e-3 * peak));
    std::printf("[gltf-map] the lobe's own map against no map: max rel %.3g\n", worst);
    EXPECT_LE(worst, 1e-5);
  }
  const float angle = 0.9f;  // tangent space
  const render::FloatImage otherMap = constantGltfMap(0.6f, 0.7f, angle);
  s.gltfMap = &otherMap;
  render::PreviewRenderer r(*ctx, s);
  r.render(Technique::GltfAniso);
  const render::FloatImage color = r.readColor();
  const auto dbg = r.readDebug();
  mdf::GltfAnisotropy<float> g;
  g.alphaRoughness = 0.6f * 0.6f;
  g.strength = 0.7f;
  g.direction = {std::cos(angle - s.brushing), std::sin(angle - s.brushing)};
  const mdf::Vec3<float> f0(s.f0.x, s.f0.y, s.f0.z);
  const size_t pixels = size_t(kSize) * kSize;
  std::vector<CpuShade> cpu(pixels);
  std::vector<char> use(pixels, 0);
  double peakD = 0, peakF = 0, differs = 0;
  for (size_t p = 0; p < pixels; ++p) {
    const float* n = &dbg.normal.pixels[p * 4];
    const float* l = &dbg.light.pixels[p * 4];
    const float* v = &dbg.view.pixels[p * 4];
    if (l[3] != 1.0f) continue;
    const mdf::Vec3<float> nn(n[0], n[1], n[2]), ll(l[0], l[1], l[2]), vv(v[0], v[1], v[2]);
    if (vv.z < 0.1f || std::abs(glm::dot(nn, ll)) < 1e-3f || std::abs(glm::dot(nn, vv)) < 1e-3f)
      continue;
    const auto tilt = mdf::Tilt<float>::fromNormal(nn);
    use[p] = 1;
    cpu[p].f = mdf::gltfAnisoBrdf(g, f0, tilt, ll, vv, &cpu[p].d);
    peakD = std::max(peakD, double(cpu[p].d));
    peakF = std::max({peakF, double(cpu[p].f.x), double(cpu[p].f.y), double(cpu[p].f.z)});
  }
  ASSERT_GT(peakD, 0);
  testgl::ErrorStats statD, statF;
  for (size_t p = 0; p < pixels; ++p) {
    if (!use[p]) continue;
    statD.add(dbg.normal.pixels[p * 4 + 3], cpu[p].d, 1e-3 * peakD, peakD);
    for (int c = 0; c < 3; ++c) {
      statF.add(color.pixels[p * 3 + c], cpu[p].f[c], 1e-3 * peakF, peakF);
      differs = std::max(
          differs,
          std::abs(double(color.pixels[p * 3 + c]) - plainImage.pixels[p * 3 + c]) / peakF);
    }
  }
  std::printf(
      "[gltf-map] another map against libmdf: D max rel %.3g over %ld px, f_s %.3g; differs from "
      "the lobe's image by %.3g of the peak\n",
      statD.maxRel, statD.compared, statF.maxRel, differs);
  EXPECT_TRUE(statD.finite && statF.finite);
  EXPECT_GT(statD.compared, 500);
  EXPECT_LE(statD.maxRel, kTolerance);
  EXPECT_LE(statF.maxRel, kTolerance);
  EXPECT_LE(statD.maxAbsSmall, kTolerance);
  EXPECT_GT(differs, 0.1) << "the map changed nothing";
}

INSTANTIATE_TEST_SUITE_P(Backends, GltfMap, ::testing::Values(GlBackend::OSMesa, GlBackend::Egl),
                         [](const auto& p) { return std::string(render::glBackendName(p.param)); });

// gltf-aniso's environment sampler (preview.frag sampleGgxHalfVector, MATH.md section 11:
// the dual basis of the extension's frame, pdf D (ñ·h) ñ.z) under a uniform white
// environment with F0 = 1: each pixel is the white furnace W(v) = ∫ f_s (ñ·l) dω_l of its
// ñ and v, which the CPU integrates on a grid over ñ's hemisphere from libmdf's BRDF,
// with no sampler at all. A pdf without the factor ñ.z would be off by 1/ñ.z (the bump
// map's tilts reach ñ.z = 0.53); only tilted texels are compared.
class GltfEnvironment : public ::testing::TestWithParam<GlBackend> {};

TEST_P(GltfEnvironment, UniformWhiteEnvironmentGivesTheFurnace) {
  MDF_GL_CONTEXT_OR_SKIP(ctx, GetParam());
  constexpr int kSide = 48;
  const render::FloatImage nmap = testgl::bumpNormalMap(64);
  render::FloatImage env;
  env.width = 16;
  env.height = 8;
  env.channels = 3;
  env.pixels.assign(16 * 8 * 3, 1.0f);
  render::PreviewSetup s = testgl::sphereSetup(kSide);
  s.lights.clear();
  s.ex = 30;
  s.ey = 8;
  s.f0 = {1, 1, 1};
  s.normalMap = &nmap;
  s.environment = &env;
  s.environmentSamples = 1024;
  render::FloatImage color;
  {
    render::PreviewRenderer r(*ctx, s);
    r.render(Technique::GltfAniso);
    color = r.readColor();
  }
  s.debugOutputs = true;
  render::PreviewRenderer r(*ctx, s);
  r.render(Technique::GltfAniso);
  const auto dbg = r.readDebug();
  const mdf::Material<double> m{mdf::Variant::GltfAniso, {30, 8}, mdf::Vec3<double>(1)};
  // W(v) on a midpoint grid in (cos θ, φ) about ñ: dω = d(cos θ) dφ.
  const auto furnace = [&](mdf::Vec3<double> n, mdf::Vec3<double> v) {
    const auto tilt = mdf::Tilt<double>::fromNormal(n);
    const mdf::Vec3<double> nn = tilt.normal();
    const mdf::Vec3<double> a =
        std::abs(nn.x) < 0.9 ? mdf::Vec3<double>(1, 0, 0) : mdf::Vec3<double>(0, 1, 0);
    const mdf::Vec3<double> e1 = glm::normalize(glm::cross(a, nn)), e2 = glm::cross(nn, e1);
    constexpr int kU = 768, kPhi = 1536;
    double sum = 0;
    for (int i = 0; i < kU; ++i) {
      const double c = (i + 0.5) / kU, sn = std::sqrt((1 - c) * (1 + c));
      for (int j = 0; j < kPhi; ++j) {
        const double phi = 2 * M_PI * (j + 0.5) / kPhi;
        const mdf::Vec3<double> l = sn * std::cos(phi) * e1 + sn * std::sin(phi) * e2 + c * nn;
        sum += mdf::specularBrdf(m, tilt, l, v).x * c;
      }
    }
    return sum * (2 * M_PI) / (double(kU) * kPhi);
  };
  double worst = 0, meanRel = 0;
  int compared = 0;
  const size_t pixels = size_t(kSide) * kSide;
  for (size_t p = 0; p < pixels && compared < 40; p += 7) {
    const float* n = &dbg.normal.pixels[p * 4];
    const float* v = &dbg.view.pixels[p * 4];
    const mdf::Vec3<double> nn(n[0], n[1], n[2]), vv(v[0], v[1], v[2]);
    if (glm::length(nn) < 0.5 || nn.z > 0.9 || vv.z < 0.3 || glm::dot(nn, vv) < 0.3) continue;
    const double cpu = furnace(glm::normalize(nn), glm::normalize(vv));
    if (cpu < 0.05) continue;
    const double gpu = color.pixels[p * 3];
    const double rel = std::abs(gpu / cpu - 1);
    worst = std::max(worst, rel);
    meanRel += rel;
    ++compared;
  }
  meanRel /= std::max(compared, 1);
  std::printf(
      "[gltf-env] backend=%s: uniform environment against the CPU furnace over %d tilted "
      "pixels: max rel %.3g, mean %.3g\n",
      std::string(render::glBackendName(GetParam())).c_str(), compared, worst, meanRel);
  EXPECT_GE(compared, 20);
  // Measured: max 1.5e-3, mean 6.3e-4 (1024 quasi-random samples a pixel); without the
  // pdf's ñ.z, max 0.33, mean 0.20.
  EXPECT_LE(worst, 1e-2);
  EXPECT_LE(meanRel, 3e-3);
}

INSTANTIATE_TEST_SUITE_P(Backends, GltfEnvironment,
                         ::testing::Values(GlBackend::OSMesa, GlBackend::Egl),
                         [](const auto& p) { return std::string(render::glBackendName(p.param)); });

}  // namespace
