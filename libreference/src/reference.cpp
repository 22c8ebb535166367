// The reference renderer (reference.h): Ashikhmin & Shirley 2000 in the local frame of
// the analytic height-field normal, direct and environment light, one bounce.
#include "reference/reference.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "mdf/sampling.h"
#include "reference_curved.h"

namespace render {

namespace {

constexpr int kMaxCellsPerTile = 32768;

// SplitMix64 (Steele, Lea, Flood 2014; Vigna's constants): a counter-based stream, so a
// pixel's numbers depend on (seed, pixel) only.
uint64_t mix64(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

struct PixelRng {
  uint64_t state;
  PixelRng(uint64_t seed, uint64_t pixel)
      : state(mix64(mix64(seed + 0x9e3779b97f4a7c15ull) ^ pixel)) {}
  uint64_t next() { return mix64(state += 0x9e3779b97f4a7c15ull); }
  // In [0, 1): 53 random bits.
  double uniform() { return double(next() >> 11) * 0x1.0p-53; }
  // In [0, n).
  uint32_t below(uint32_t n) { return uint32_t((next() >> 32) * n >> 32); }
};

// Everything a sample needs, derived once from the scene.
struct Context {
  const ReferenceScene* scene;
  const RayScene* rays;
  mdf::Material<double> material;
  double epsilon;  // offset of secondary ray origins along the geometric normal
  bool shadows;
  std::vector<Vec3d> lightDirections;            // directional lights, unit
  double brushCos = 1, brushSin = 0;             // the brushing angle
  std::optional<detail::CurvedGeometry> curved;  // a sphere or torus
  bool smooth = false;  // curved without a height: hits refined onto the shape

  // World (surface frame) to the material frame, whose +x is the lobe's e_x direction:
  // the preview's tm = cos θ t + sin θ b, bm = -sin θ t + cos θ b.
  Vec3d toMaterial(Vec3d a) const {
    return Vec3d(brushCos * a.x + brushSin * a.y, -brushSin * a.x + brushCos * a.y, a.z);
  }
  Vec3d fromMaterial(Vec3d a) const {
    return Vec3d(brushCos * a.x - brushSin * a.y, brushSin * a.x + brushCos * a.y, a.z);
  }

  Context(const ReferenceScene& s, const RayScene& r, bool withShadows)
      : scene(&s), rays(&r), material{mdf::Variant::Frame, s.lobe, s.f0}, shadows(withShadows) {
    const PlaneSurface& surf = s.surface;
    double extent = surf.tileSize * std::max(surf.tilesX, surf.tilesY);
    double spacing = surf.tileSize / surf.cells();
    if (s.curved) {
      curved.emplace(*s.curved);
      smooth = !s.curved->field.height;
      extent = curved->extent();
      spacing = s.curved->tileLength() / double(s.curved->grid()[1]) * s.curved->tilingV;
    }
    // Far above float rounding of the coordinates (about 6e-8 of the extent), far below
    // a cell (so that a ray leaving a pit wall does not skip the opposite wall).
    epsilon = std::max(std::min(1e-5 * extent, 0.05 * spacing), 1e-6 * extent);
    // A smooth shape's hits lie on the shape, up to a sagitta off its flat cells.
    if (smooth) epsilon = std::max(epsilon, 4 * curved->sagitta());
    if (!std::isfinite(s.brushing)) throw std::invalid_argument("brushing: not finite");
    brushCos = std::cos(s.brushing);
    brushSin = std::sin(s.brushing);
    for (const DirectionalLight& l : s.directionalLights) {
      const double len = glm::length(l.direction);
      if (!(len > 0) || !std::isfinite(len))
        throw std::invalid_argument("directional light: direction is zero or not finite");
      lightDirections.push_back(l.direction / len);
    }
  }

  // The analytic normal at world (x, y) of the plane, made safe for Tilt (c > 0).
  Vec3d normalAt(double x, double y) const {
    const PlaneSurface& surf = scene->surface;
    if (!surf.field.normal) return Vec3d(0, 0, 1);
    const double u = (x - surf.originX()) / surf.tileSize;
    const double v = (y - surf.originY()) / surf.tileSize;
    return safeForTilt(surf.field.normal(u - std::floor(u), v - std::floor(v)));
  }

  static Vec3d safeForTilt(Vec3d n) {
    // A hemisphere's rim has a horizontal normal (|Δ| -> 1, MATH.md section 7): keep
    // ñ.z >= 1e-6 so that Tilt's c = ñ.z² stays positive; the lobe is then half below the
    // horizon, and the BRDF is 0 there, as it should.
    constexpr double kMinZ = 1e-6;
    if (!(n.z >= kMinZ)) {
      const double r = std::hypot(n.x, n.y);
      if (!(r > 0)) return Vec3d(0, 0, 1);
      const double s = std::sqrt((1 - kMinZ) * (1 + kMinZ)) / r;
      n = Vec3d(n.x * s, n.y * s, kMinZ);
    }
    return n;
  }
};

Ray makeRay(Vec3d org, Vec3d dir, double tFar) {
  Ray r;
  for (int k = 0; k < 3; ++k) {
    r.org[k] = float(org[k]);
    r.dir[k] = float(dir[k]);
  }
  r.tNear = 0;
  r.tFar = float(tFar);
  return r;
}

Vec3d trace(const Context& c, const Ray& camera, double u0, double u1, ReferenceStats& stats) {
  const ReferenceScene& s = *c.scene;
  ++stats.cameraRays;
  const RayHit hit = c.rays->intersect(camera);
  const Vec3d dir(camera.dir[0], camera.dir[1], camera.dir[2]);
  const Vec3d v = -glm::normalize(dir);
  if (!hit.hit) {
    if (s.background) return *s.background;
    if (s.environment && s.environmentVisible) return environmentRadiance(*s.environment, -v);
    return Vec3d(0);
  }
  const Vec3d org(camera.org[0], camera.org[1], camera.org[2]);
  const double t = c.smooth ? c.curved->refine(org, dir, hit.t) : double(hit.t);
  const Vec3d p = org + t * dir;
  // The frame the BRDF and the field's normal live in: the world's for the plane, the
  // shape's tangent frame at the hit for a sphere or torus (MATH.md section 13).
  detail::SurfaceFrame frame;
  Vec3d n;  // the shading normal, in `frame`
  if (c.curved) {
    const auto [u, w] = c.curved->parameters(p);
    frame = c.curved->frame(u, w);
    n = Context::safeForTilt(c.curved->normal(u, w));
  } else {
    n = c.normalAt(p.x, p.y);
  }
  Vec3d ng(hit.ng[0], hit.ng[1], hit.ng[2]);
  const double ngLen = glm::length(ng);
  ng = ngLen > 0 ? ng / ngLen : frame.n;
  if (glm::dot(ng, v) < 0) ng = -ng;  // the side the camera sees
  const Vec3d origin = p + c.epsilon * ng;

  // The BRDF is evaluated in the material frame (brushing) of the local frame.
  const Vec3d vl = c.curved ? frame.toLocal(v) : v;
  const Vec3d nm = c.toMaterial(n), vm = c.toMaterial(vl);
  const mdf::Tilt<double> tilt{mdf::Vec2<double>(nm.x, nm.y), n.z * n.z};
  Vec3d sum(0);

  auto direct = [&](Vec3d l, Vec3d e, double tFar, Vec3d toLight) {
    const Vec3d ll = c.curved ? frame.toLocal(l) : l;
    const Vec3d f = mdf::specularBrdf(c.material, tilt, c.toMaterial(ll), vm);
    if (!(f.x > 0 || f.y > 0 || f.z > 0)) return;
    if (c.shadows) {
      ++stats.shadowRays;
      if (c.rays->occluded(makeRay(origin, toLight, tFar))) return;
    }
    sum += f * glm::dot(n, ll) * e;
  };
  for (size_t k = 0; k < s.directionalLights.size(); ++k) {
    const Vec3d l = c.lightDirections[k];
    direct(l, s.directionalLights[k].irradiance, 1e30, l);
  }
  for (const PointLight& light : s.pointLights) {
    const Vec3d toLight = light.position - origin;
    const double d2 = glm::dot(toLight, toLight);
    if (!(d2 > 0)) continue;
    direct(toLight / std::sqrt(d2), light.intensity / d2, 1 - 1e-4, toLight);
  }

  if (s.environment) {
    const auto sample =
        mdf::sampleMdf(mdf::Variant::Frame, s.lobe, tilt, mdf::Vec2<double>(u0, u1));
    if (sample && sample->pdf > 0) {
      const Vec3d hl = c.fromMaterial(sample->h);
      const Vec3d h = c.curved ? frame.fromLocal(hl) : hl;
      const double hv = glm::dot(h, v);
      if (hv > 0) {
        const Vec3d l = 2 * hv * h - v;
        const double nl = glm::dot(n, c.curved ? frame.toLocal(l) : l);
        const double nv = glm::dot(n, vl);
        if (nl > 0 && nv > 0) {
          // f·cos/pdf_l with pdf_l = pdf_h/(4 h·v) (the h -> l Jacobian) and pdf_h = D(h)
          // (the sampler is exact): D F / (4 (h·l) max(ñ·l, ñ·v)) · ñ·l · 4 (h·v) / D
          // = F(h·l) · ñ·l / max(ñ·l, ñ·v), since h·l = h·v. D cancels exactly, so it is
          // not evaluated twice (and no ratio of two tiny densities is formed).
          const Vec3d weight = mdf::schlickFresnel(s.f0, hv) * (nl / std::max(nl, nv));
          {
            bool visible = true;
            if (c.shadows) {
              ++stats.environmentRays;
              visible = !c.rays->occluded(makeRay(origin, l, 1e30));
            }
            if (visible) sum += weight * environmentRadiance(*s.environment, l);
          }
        }
      }
    }
  }
  return sum;
}

void validate(const ReferenceScene& scene, const ReferenceSettings& st) {
  if (st.width < 1 || st.height < 1 || st.width > 32768 || st.height > 32768)
    throw std::invalid_argument("image size " + std::to_string(st.width) + " x " +
                                std::to_string(st.height) + ": each side must be 1 to 32768");
  if (st.spp < 1)
    throw std::invalid_argument("spp " + std::to_string(st.spp) + ": at least 1 sample per pixel");
  if (st.tileSize < 1) throw std::invalid_argument("tileSize: at least 1 pixel");
  if (!(scene.lobe.ex >= 0) || !(scene.lobe.ey >= 0) || !std::isfinite(scene.lobe.ex) ||
      !std::isfinite(scene.lobe.ey))
    throw std::invalid_argument("lobe exponents must be finite and >= 0");
  if (scene.environment) {
    const FloatImage& im = scene.environment->image;
    if (im.width < 1 || im.height < 1 || im.channels < 3 ||
        im.pixels.size() != size_t(im.width) * im.height * im.channels)
      throw std::invalid_argument(
          "environment: a lat-long image with at least 3 channels is needed");
  }
}

}  // namespace

int tessellationCells(double smallestFeature) {
  if (!(smallestFeature > 0)) return 1;
  const double cells = std::ceil(8.0 / smallestFeature);
  return int(std::clamp(cells, 1.0, double(kMaxCellsPerTile)));
}

int PlaneSurface::cells() const {
  return cellsPerTile > 0 ? cellsPerTile : tessellationCells(field.smallestFeature);
}

std::unique_ptr<RayScene> buildReferenceRays(const ReferenceScene& scene) {
  return scene.curved ? buildCurvedScene(*scene.curved) : buildPlaneScene(scene.surface);
}

ReferenceScene shadingOnlyScene(const ReferenceScene& scene) {
  ReferenceScene flat = scene;
  if (flat.curved) {
    flat.curved->field.height = nullptr;  // the smooth shape; the normals stay
    flat.curved->cellsPerTile = 1;
  } else {
    flat.surface.field.height = nullptr;  // the plane z = 0; the normals stay
    flat.surface.cellsPerTile = 1;
  }
  return flat;
}

std::unique_ptr<RayScene> buildPlaneScene(const PlaneSurface& surface) {
  if (!(surface.tileSize > 0) || !std::isfinite(surface.tileSize))
    throw std::invalid_argument("surface: tileSize must be finite and > 0");
  const int cells = surface.cells();
  if (cells > kMaxCellsPerTile)
    throw std::invalid_argument("surface: " + std::to_string(cells) + " cells per tile; at most " +
                                std::to_string(kMaxCellsPerTile));
  if (!(surface.tilesX * cells >= 1) || !(surface.tilesY * cells >= 1) ||
      !std::isfinite(surface.tilesX) || !std::isfinite(surface.tilesY) || surface.tilesX > 1e6 ||
      surface.tilesY > 1e6)
    throw std::invalid_argument(
        "surface: tilesX and tilesY must be finite and cover at least one cell each way");
  // A fractional count ends at the next vertex (1e-9: 1.5 tiles of 64 cells is 96 cells, not 97).
  const int64_t vx = int64_t(std::ceil(cells * surface.tilesX - 1e-9)) + 1;
  const int64_t vy = int64_t(std::ceil(cells * surface.tilesY - 1e-9)) + 1;
  if (vx > (1 << 20) || vy > (1 << 20))
    throw std::invalid_argument("surface: " + std::to_string(vx) + " x " + std::to_string(vy) +
                                " vertices; at most 2^20 a side");
  HeightGrid grid;
  grid.originX = surface.originX();
  grid.originY = surface.originY();
  grid.spacingX = grid.spacingY = surface.tileSize / cells;
  grid.verticesX = int(vx);
  grid.verticesY = int(vy);
  const auto& height = surface.field.height;
  const double tile = surface.tileSize;
  if (height)
    grid.height = [&height, cells, tile](int i, int j) {
      // Vertex (i, j) of tile copy (i / cells, j / cells) at the same (u, v) as (i % cells, j %
      // cells).
      const double u = double(i % cells) / cells, v = double(j % cells) / cells;
      return float(height(u, v) * tile);
    };
  else
    grid.height = [](int, int) { return 0.0f; };
  return RayScene::fromHeightGrid(grid);
}

Vec3d environmentRadiance(const Environment& env, Vec3d d) {
  const FloatImage& im = env.image;
  const double len = glm::length(d);
  if (!(len > 0)) return Vec3d(0);
  // shaders/preview.frag, environment(): in the environment's frame, +y up.
  const Vec3d w = env.toEnvironment * (d / len);
  const double u = 0.5 + std::atan2(w.x, -w.z) / (2 * mdf::kPi<double>);
  const double v = std::acos(std::clamp(w.y, -1.0, 1.0)) / mdf::kPi<double>;
  const double fx = u * im.width - 0.5, fy = v * im.height - 0.5;
  const double x0f = std::floor(fx), y0f = std::floor(fy);
  const double ax = fx - x0f, ay = fy - y0f;
  auto wrapX = [&](int64_t x) { return int((x % im.width + im.width) % im.width); };
  auto clampY = [&](int64_t y) { return int(std::clamp<int64_t>(y, 0, im.height - 1)); };
  const int x0 = wrapX(int64_t(x0f)), x1 = wrapX(int64_t(x0f) + 1);
  const int y0 = clampY(int64_t(y0f)), y1 = clampY(int64_t(y0f) + 1);
  auto texel = [&](int x, int y) {
    const float* p = &im.pixels[(size_t(y) * im.width + x) * im.channels];
    return Vec3d(p[0], p[1], p[2]);
  };
  const Vec3d top = (1 - ax) * texel(x0, y0) + ax * texel(x1, y0);
  const Vec3d bottom = (1 - ax) * texel(x0, y1) + ax * texel(x1, y1);
  return ((1 - ay) * top + ay * bottom) * env.intensity;
}

Ray cameraRay(const Camera& cam, int width, int height, double x, double y) {
  const Vec3d forward = glm::normalize(cam.target - cam.position);
  const Vec3d right = glm::normalize(glm::cross(forward, cam.up));
  const Vec3d up = glm::cross(right, forward);
  const double aspect = double(width) / double(height);
  const double sx = 2 * x / width - 1;   // -1 left, +1 right
  const double sy = 1 - 2 * y / height;  // +1 top, -1 bottom
  if (cam.projection == Camera::Projection::Orthographic) {
    const double halfH = 0.5 * cam.orthoHeight, halfW = halfH * aspect;
    return makeRay(cam.position + right * (sx * halfW) + up * (sy * halfH), forward, 1e30);
  }
  const double tanHalf = std::tan(0.5 * cam.fovY * mdf::kPi<double> / 180);
  return makeRay(cam.position,
                 glm::normalize(forward + right * (sx * tanHalf * aspect) + up * (sy * tanHalf)),
                 1e30);
}

Vec3d traceReferenceRay(const ReferenceScene& scene, const RayScene& rays, const Ray& ray,
                        bool shadows, double u0, double u1, ReferenceStats* stats) {
  const Context c(scene, rays, shadows);
  ReferenceStats local;
  DenormalsOff ftz;
  const Vec3d L = trace(c, ray, u0, u1, local);
  if (stats) {
    stats->cameraRays += local.cameraRays;
    stats->shadowRays += local.shadowRays;
    stats->environmentRays += local.environmentRays;
  }
  return L;
}

ReferenceImage renderReference(const ReferenceScene& scene, const RayScene& rays,
                               const ReferenceSettings& st) {
  validate(scene, st);
  {
    const Vec3d f = scene.camera.target - scene.camera.position;
    if (!(glm::length(f) > 0) || !(glm::length(glm::cross(f, scene.camera.up)) > 0))
      throw std::invalid_argument(
          "camera: target equals position, or up is parallel to the view direction");
  }
  const Context c(scene, rays, st.shadows);
  const int W = st.width, H = st.height, spp = st.spp;
  ReferenceImage out;
  for (FloatImage* im : {&out.radiance, &out.variance}) {
    im->width = W;
    im->height = H;
    im->channels = 3;
    im->pixels.assign(size_t(W) * H * 3, 0.0f);
  }
  const int n = int(std::lround(std::sqrt(double(spp))));
  const bool square = n * n == spp;
  const int tilesX = (W + st.tileSize - 1) / st.tileSize,
            tilesY = (H + st.tileSize - 1) / st.tileSize;
  const int tiles = tilesX * tilesY;
  std::atomic<int> done{0};
  std::atomic<bool> cancel{false};
  std::atomic<uint64_t> cameraRays{0}, shadowRays{0}, envRays{0}, nonFinite{0};

  const auto t0 = std::chrono::steady_clock::now();
  tbb::parallel_for(
      tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int>& range) {
        DenormalsOff ftz;
        std::vector<uint32_t> perm(square ? 0 : size_t(spp));
        ReferenceStats local;
        for (int tile = range.begin(); tile != range.end(); ++tile) {
          if (cancel.load(std::memory_order_relaxed)) break;
          const int tx = tile % tilesX, ty = tile / tilesX;
          const int xEnd = std::min(W, (tx + 1) * st.tileSize),
                    yEnd = std::min(H, (ty + 1) * st.tileSize);
          for (int y = ty * st.tileSize; y < yEnd; ++y)
            for (int x = tx * st.tileSize; x < xEnd; ++x) {
              const size_t k = size_t(y) * W + x;
              PixelRng rng(st.seed, k);
              if (!square) {  // Latin hypercube: x stratum s, y stratum perm[s]
                for (int s = 0; s < spp; ++s) perm[s] = uint32_t(s);
                for (int s = spp - 1; s > 0; --s)
                  std::swap(perm[s], perm[rng.below(uint32_t(s + 1))]);
              }
              Vec3d mean(0), m2(0);
              for (int s = 0; s < spp; ++s) {
                double jx, jy;
                if (square) {
                  jx = ((s % n) + rng.uniform()) / n;
                  jy = ((s / n) + rng.uniform()) / n;
                } else {
                  jx = (s + rng.uniform()) / spp;
                  jy = (perm[s] + rng.uniform()) / spp;
                }
                const double u0 = rng.uniform(), u1 = rng.uniform();
                Vec3d L = trace(c, cameraRay(scene.camera, W, H, x + jx, y + jy), u0, u1, local);
                if (!(std::isfinite(L.x) && std::isfinite(L.y) && std::isfinite(L.z))) {
                  L = Vec3d(0);
                  ++local.nonFiniteSamples;
                }
                // Welford's update: stable for the variance of many samples.
                const Vec3d delta = L - mean;
                mean += delta / double(s + 1);
                m2 += delta * (L - mean);
              }
              const Vec3d var = spp > 1 ? m2 / (double(spp - 1) * spp) : Vec3d(0);
              for (int ch = 0; ch < 3; ++ch) {
                out.radiance.pixels[3 * k + ch] = float(mean[ch]);
                out.variance.pixels[3 * k + ch] = float(var[ch]);
              }
            }
          const int finished = ++done;
          if (st.progress && !st.progress(double(finished) / tiles)) cancel = true;
        }
        cameraRays += local.cameraRays;
        shadowRays += local.shadowRays;
        envRays += local.environmentRays;
        nonFinite += local.nonFiniteSamples;
      });
  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.stats.cameraRays = cameraRays;
  out.stats.shadowRays = shadowRays;
  out.stats.environmentRays = envRays;
  out.stats.nonFiniteSamples = nonFinite;
  out.cancelled = cancel.load();
  out.radiance.channelNames = {"R", "G", "B"};
  out.variance.channelNames = {"R", "G", "B"};
  return out;
}

}  // namespace render
