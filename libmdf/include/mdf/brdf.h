// The full Ashikhmin–Shirley specular BRDF (Ashikhmin & Shirley 2000, MATH.md section 2)
// with Schlick's Fresnel and an RGB F0, for any MDF variant:
//
//   f_s(k1, k2) = D(h) · F(h·k) / (4 · (h·k) · max(ñ·k1, ñ·k2))
//
// The cosines use the perturbed normal ñ; the variants differ in D only, except gltf-aniso,
// which is glTF's f_s = F · V · D with the extension's visibility V (gltf_aniso.h).
#pragma once

#include <algorithm>
#include <cmath>

#include "mdf/variants.h"

namespace mdf {

template <class T>
struct Material {
  Variant variant = Variant::Aniso;
  Lobe<T> lobe;
  Vec3<T> f0{T(1), T(1), T(1)};  // linear RGB reflectance at normal incidence
};

// Schlick's approximation F(c) = F0 + (1 - F0)(1 - c)^5, c = cos of the angle to h.
template <class T>
Vec3<T> schlickFresnel(Vec3<T> f0, T c) {
  const T m = std::clamp(T(1) - c, T(0), T(1));
  const T m2 = m * m;
  const T m5 = m2 * m2 * m;
  return f0 + (Vec3<T>(T(1)) - f0) * m5;
}

// glTF's f_s = F · V · D of the material g (gltf_aniso.h) with the horizon of the
// extension's sample implementation (MATH.md section 11): 0 where ñ·l <= 0 (its factor
// ñ·l is 0 there) or l = -v, else ñ·v and ñ·h clamped at 0, so that a v below ñ's horizon
// is shaded as one on it. d, when given, receives the D used (0 where f_s is 0).
template <class T>
Vec3<T> gltfAnisoBrdf(const GltfAnisotropy<T>& g, Vec3<T> f0, const Tilt<T>& tilt, Vec3<T> l,
                      Vec3<T> v, T* d = nullptr) {
  if (d) *d = T(0);
  if (!(glm::dot(tilt.normal(), l) > T(0))) return Vec3<T>(0);
  const Vec3<T> sum = l + v;
  const T len = glm::length(sum);
  if (!(len > T(0))) return Vec3<T>(0);
  const Vec3<T> h = sum / len;
  const T hk = glm::dot(h, l);
  if (!(hk > T(0))) return Vec3<T>(0);
  T dh;
  const T vd = gltfAnisoVD(g, tilt, l, v, h, dh);
  if (d) *d = dh;
  return schlickFresnel(f0, hk) * vd;
}

// f_s for the light direction l and the view direction v, both unit vectors in the base
// tangent frame, pointing away from the surface. 0 (not NaN) when either is at or below
// the horizon of ñ or when l = -v; gltf-aniso only where l is (gltfAnisoBrdf).
template <class T>
Vec3<T> specularBrdf(const Material<T>& m, const Tilt<T>& tilt, Vec3<T> l, Vec3<T> v) {
  if (m.variant == Variant::GltfAniso)
    return gltfAnisoBrdf(GltfAnisotropy<T>::fromLobe(m.lobe), m.f0, tilt, l, v);
  const Vec3<T> n = tilt.normal();
  const T nl = glm::dot(n, l);
  const T nv = glm::dot(n, v);
  if (!(nl > T(0)) || !(nv > T(0))) return Vec3<T>(0);
  const Vec3<T> sum = l + v;
  const T len = glm::length(sum);
  if (!(len > T(0))) return Vec3<T>(0);
  const Vec3<T> h = sum / len;
  const T hk = glm::dot(h, l);
  if (!(hk > T(0))) return Vec3<T>(0);
  const T d = deformedMdf(m.variant, m.lobe, tilt, h);
  return schlickFresnel(m.f0, hk) * (d / (T(4) * hk * std::max(nl, nv)));
}

}  // namespace mdf
