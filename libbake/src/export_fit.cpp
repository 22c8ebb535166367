// The export's maps fitted for a stock engine: MATH.md sections 17 and 17.6.
#include "export_fit.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "scratch/fit_mips.h"
#include "scratch/mips.h"

namespace bake {

std::vector<scratch::SurfaceMap> boxMipChain(scratch::SurfaceMap surface) {
  const int levels = scratch::boxMipLevels(surface.width, surface.height);
  std::vector<scratch::SurfaceMap> chain;
  chain.reserve(size_t(levels));
  chain.push_back(std::move(surface));
  const scratch::SurfaceMap& top = chain[0];
  // Above level 0 the fit reads the normals alone (scratch::levelFits).
  if (levels > 1) chain.push_back(scratch::downsample({top.width, top.height, top.normal, {}}));
  for (int l = 2; l < levels; ++l) chain.push_back(scratch::downsample(chain.back()));
  return chain;
}

scratch::FittedMaps gltfFit(const std::vector<scratch::SurfaceMap>& chain,
                            const scratch::AsLobe& base) {
  return scratch::fitMipConsistent(chain, base);
}

void fittedDirection(float c, float s, double rotation, float& x, float& y) {
  const double a = std::atan2(double(s), double(c)) - rotation, l = std::hypot(c, s);
  x = float(std::clamp(l * std::cos(a), -1.0, 1.0));
  y = float(std::clamp(l * std::sin(a), -1.0, 1.0));
}

void fitTargets(EngineTexels& t, const std::vector<TargetFile>& files,
                const std::vector<scratch::SurfaceMap>& chain, const scratch::AsLobe& base,
                const scratch::FittedMaps& gltf, double rotation) {
  std::array<bool, 4> wanted{};
  for (const TargetFile& f : files) wanted[size_t(targetLobe(f.target))] = true;
  const size_t texels = size_t(t.width) * size_t(t.height);
  if (wanted[size_t(TargetLobe::Gltf)]) {
    std::vector<float>& g = t.fitted[size_t(TargetLobe::Gltf)];
    g.resize(2 * texels);
    t.gltfDirection.resize(2 * texels);
    for (size_t k = 0; k < texels; ++k) {
      g[2 * k] = gltf.gltf[4 * k];
      g[2 * k + 1] = gltf.gltf[4 * k + 1];
      fittedDirection(gltf.gltf[4 * k + 2], gltf.gltf[4 * k + 3], rotation, t.gltfDirection[2 * k],
                      t.gltfDirection[2 * k + 1]);
    }
  }
  const TargetLobe about[] = {TargetLobe::Burley, TargetLobe::Isotropic, TargetLobe::KullaConty};
  if (std::none_of(std::begin(about), std::end(about),
                   [&](TargetLobe m) { return wanted[size_t(m)]; }))
    return;
  // Every level's lobe about its normal (section 17.6) as α_lo, α_hi (section 10.2).
  const std::vector<std::vector<float>> fits =
      scratch::levelFits(chain, base, scratch::LevelLobe::AboutNormal);
  std::vector<std::vector<float>> lo(fits.size()), hi(fits.size());
  for (size_t l = 0; l < fits.size(); ++l) {
    const std::vector<float>& g = fits[l];
    const size_t n = g.size() / 4;
    lo[l].resize(n);
    hi[l].resize(n);
    for (size_t k = 0; k < n; ++k) {
      const double a = double(g[4 * k]) * g[4 * k], s = g[4 * k + 1];
      lo[l][k] = float(a);
      hi[l][k] = float(a + (1 - a) * s * s);
    }
  }
  for (TargetLobe m : about) {
    if (!wanted[size_t(m)]) continue;
    // Each level in the target's channels: roughness sqrt(α) and the anisotropy.
    std::vector<std::vector<float>> targets(fits.size());
    for (size_t l = 0; l < fits.size(); ++l) {
      targets[l].resize(2 * lo[l].size());
      tbb::parallel_for(size_t(0), lo[l].size(), [&](size_t k) {
        double alpha = 0, a = 0;
        targetLobeOf(m, lo[l][k], hi[l][k], alpha, a);
        targets[l][2 * k] = float(std::sqrt(alpha));
        targets[l][2 * k + 1] = float(a);
      });
    }
    t.fitted[size_t(m)] =
        scratch::mipConsistentBase(targets, t.width, t.height, 2, {0, 1}, 0.0f, 1.0f);
  }
}

}  // namespace bake
