// The MDF mathematics of libmdf (MATH.md sections 1-6, 11) in GLSL, for the preview.
// Each function carries the name of the C++ function it mirrors; tests/render holds the
// two together (CPU against GLSL, per technique, at most 1e-3 relative error).
//
// Needs, from the assembler (render/shader_include.cpp, techniqueDefines): MDF_VARIANT (an
// index in the order of mdf::Variant) and the uniforms uLobe = (e_x, e_y) and uLogNorm;
// optionally MDF_HAS_GLTF_MAP (gltf-aniso's material per texel, set by preview.frag) and
// MDF_FILTERED (the filtered form, MATH.md section 16: uLobe and uLogNorm are then the
// pixel's widened lobe, which preview.frag sets from uBaseLobe and the footprint).

const float kPi = 3.14159265358979323846;

#define MDF_VARIANT_ANISO 0
#define MDF_VARIANT_NMAP 1
#define MDF_VARIANT_FRAME 2
#define MDF_VARIANT_MDF 3
#define MDF_VARIANT_MDF_JACOBIAN 4
#define MDF_VARIANT_MOBIUS 5
#define MDF_VARIANT_GLTF_ANISO 6

#ifdef MDF_FILTERED
uniform vec2 uBaseLobe;      // (e_x, e_y): mdf::Lobe, before the widening
uniform float uBaseLogNorm;  // its mdf::logNormalization
vec2 uLobe;                  // the lobe widened by the pixel's footprint (filteredLobe)
float uLogNorm;
#else
uniform vec2 uLobe;       // (e_x, e_y): mdf::Lobe
uniform float uLogNorm;   // mdf::logNormalization(lobe), in float on the CPU (log1p)
#endif

// mdf::Tilt (warp.h): Δ = (ñ.x, ñ.y), c = ñ.z² = 1 - |Δ|², kept apart because
// 1 - dot(Δ, Δ) loses every digit as |Δ| -> 1, and nz = ñ.z.
struct Tilt {
  vec2 delta;
  float c;
  float nz;
};

// mdf::Tilt::kMinC: c of |Δ| = 1 - 1e-7, the most extreme tilt of MATH.md section 8.
const float kMinC = 2e-7 - 1e-14;

// a·a = hi + lo exactly (Dekker's product with Veltkamp's split: GLSL's fma may be
// evaluated unfused). `precise` keeps the compiler from reassociating.
void twoSquare(float a, out float hi, out float lo) {
  precise float p = a * 4097.0;
  precise float ah = p - (p - a);
  precise float al = a - ah;
  precise float h = a * a;
  precise float l = ((ah * ah - h) + 2.0 * ah * al) + al * al;
  hi = h;
  lo = l;
}

// a - b = s + err exactly (Knuth's TwoSum).
float twoDiff(float a, float b, out float err) {
  precise float s = a - b;
  precise float bb = s - a;
  precise float e = (a - (s - bb)) - (b + bb);
  err = e;
  return s;
}

// mdf::Tilt::fromDelta: c = 1 - |Δ|² to the last bits, whatever its size.
Tilt tiltFromDelta(vec2 d) {
  float hx, lx, hy, ly, e1, e2;
  twoSquare(d.x, hx, lx);
  twoSquare(d.y, hy, ly);
  precise float s1 = twoDiff(1.0, hx, e1);
  precise float s2 = twoDiff(s1, hy, e2);
  precise float c = s2 + ((e1 + e2) - (lx + ly));
  return Tilt(d, c, sqrt(c));
}

// mdf::Tilt::fromNormal: a normal with ñ.z² < kMinC (horizontal, or below the horizon
// by rounding) is raised to c = kMinC in its own azimuth, with c = 1 - |Δ|² for the
// rounded Δ (the warps rely on it: c = kMinC as it stands is 30% off 1 - |Δ|² there).
// No azimuth: the flat tilt. Never taken for the preview's maps (ñ.z >= 1e-3).
Tilt tiltFromNormal(vec3 n) {
  if (n.z > 0.0 && n.z * n.z >= kMinC) return Tilt(n.xy, n.z * n.z, n.z);
  float r = length(n.xy);
  if (!(r > 0.0)) return Tilt(vec2(0.0), 1.0, 1.0);
  vec2 d = n.xy * (sqrt(1.0 - kMinC) / r);
  Tilt t = tiltFromDelta(d);
  for (int k = 0; k < 8 && !(t.c >= 0.5 * kMinC); ++k) {  // rounding put |Δ| too close to 1
    d *= 1.0 - 1.1920929e-7;
    t = tiltFromDelta(d);
  }
  return t;
}

// mdf::Tilt::normal
vec3 tiltNormal(Tilt tilt) { return vec3(tilt.delta, tilt.nz); }

// mdf::diskZ (disk.h): sqrt((1 - r)(1 + r)), 0 outside the disk.
float diskZ(vec2 p) {
  float r = length(p);
  float z2 = (1.0 - r) * (1.0 + r);
  return z2 > 0.0 ? sqrt(z2) : 0.0;
}

// mdf::logZOverU (aniso.h): L(u) = log(z)/u. GLSL has no log1p: below kSeriesSwitch the
// series L(u) = -sum_{k>=1} u^(k-1)/(2k), truncated after u^6 (next term < 1.2e-8
// relative at the switch), and log(z)/u above it, where z = sqrt(1 - u) is far enough
// from 1 that log keeps its digits (MATH.md section 2; the switch is tested).
const float kSeriesSwitch = 0.1;
float logZOverUSeries(float u) {
  return -(1.0 / 2.0 + u * (1.0 / 4.0 + u * (1.0 / 6.0 + u * (1.0 / 8.0 +
           u * (1.0 / 10.0 + u * (1.0 / 12.0 + u * (1.0 / 14.0)))))));
}
float logZOverU(float u, float z) {
  if (u < kSeriesSwitch) return logZOverUSeries(u);
  return log(z) / u;
}

// mdf::logAnisoMdf (aniso.h): log D at the disk point (x, y) of height z. -inf (here the
// most negative float, whose exp is 0) where D is 0.
float logAnisoMdf(float x, float y, float z) {
  float weight = uLobe.x * x * x + uLobe.y * y * y;
  if (weight == 0.0) return uLogNorm;
  if (z <= 0.0) return -3.0e38;
  float u = x * x + y * y;
  return uLogNorm + weight * logZOverU(u, z);
}

// mdf::anisoMdf(lobe, Vec3) (aniso.h): D(h), 0 below the horizon.
float anisoMdf(vec3 h) {
  if (h.z < 0.0) return 0.0;
  return exp(logAnisoMdf(h.x, h.y, h.z));
}

// mdf::radialWarp (warp.h): T(p; Δ) = p + (1 - |p|) Δ (eq. 3).
vec2 radialWarp(vec2 p, Tilt tilt) { return p + (1.0 - length(p)) * tilt.delta; }

// Branches: on llvmpipe (and on a GPU, for a warp that diverges) a branch whose condition
// differs between the pixels of a SIMD group runs both sides, so the warps below take
// the rare cases of libmdf (q next to Δ, q outside the disk by rounding) with selects
// and one formula valid in both, at the cost of a few multiplications, not with a second
// path of square roots and divisions.

// mdf::RadialPreimageCore (warp.h): T^-1 reduced to what the two radial variants read.
// p = T^-1(q) = t R' itself is not needed: mdf takes its direction R' and its length t.
struct RadialPreimageCore {
  float t;   // |p| = |v|/s, clamped to <= 1
  float s2;  // s² = ℓ/t², s the distance from Δ to the circle along v (t before the clamp)
  vec2 rim;  // R' = Δ + v/t (t before the clamp), on the circle: the direction of p
};

// Where ℓ = |q - Δ|² is below this (q within 1e-10 of Δ, which float holds only where
// |Δ| < 1e-3) v is scaled up first: by 2^64, or by 2^100 where ℓ underflows to 0 (|v| <
// 1.1e-19), so that the scaled |v| lies in [1.5e-8, 2e9]. libmdf's kTinyEll (FLT_MIN/eps²,
// 8.3e-25) is where β², cℓ and t² lose their digits; this form also multiplies ℓ by the
// divisor (|v|³), which must stay in float's range, hence the higher threshold and the
// second scale.
const float kTinyEll = 1e-20;

// mdf::radialPreimage (warp.h): T^-1 by eq. 4 without normalising d (MATH.md section 4):
// v = q - Δ, β = Δ·v, ℓ = v·v, ρ = sqrt(β² + cℓ); t = (β + ρ)/c for β > 0, ℓ/(ρ - β)
// otherwise (the root that never subtracts nearly equal numbers); T^-1(q) = t R'.
// t = a/b with a, b selected, and 1/t = b/a, both from one reciprocal r = 1/(ab):
// t = a·(a r), 1/t = b·(b r), which gives R' = Δ + v/t and s² = ℓ/t² without a second
// division. At q = Δ (ab = 0) r is 1/FLT_MIN, which gives t = 0 and 1/t = 0, not NaN.
// Where ℓ < kTinyEll libmdf takes the normalised form. With nextToDelta (a constant at
// each call) v is scaled instead (exact; t is homogeneous of degree 1 in v, s² and R' of
// degree 0) and t scaled back: the same values, no second path; mdf-jacobian needs this,
// its factor depends on s² however close q is to Δ. Without it t is taken as 0 there,
// which is what mdf needs: D(T^-1(q)) = N·exp(-O(e t²)) with t < 1e-10/s, N to 1e-14
// relative for exponents up to 1e6, and R' then only needs to be finite.
RadialPreimageCore radialPreimage(vec2 q, Tilt tilt, bool nextToDelta) {
  vec2 v = q - tilt.delta;
  float ell0 = dot(v, v);
  bool under = ell0 < 1.17549435e-38, tiny = ell0 < kTinyEll;
  if (nextToDelta) v *= under ? 1.2676506002282294e30 : tiny ? 18446744073709551616.0 : 1.0;  // 2^100, 2^64
  float ell = nextToDelta ? dot(v, v) : ell0;
  float beta = dot(tilt.delta, v);
  float rho = sqrt(beta * beta + tilt.c * ell);
  bool ahead = beta > 0.0;
  float a = ahead ? beta + rho : ell;
  float b = ahead ? tilt.c : rho - beta;
  float r = 1.0 / max(a * b, 1.17549435e-38);
  float tScaled = a * (a * r);
  float invT = b * (b * r);  // 1/tScaled
  float tRaw = nextToDelta ? tScaled * (under ? 7.888609052210118e-31 : tiny ? 5.42101086242752217e-20 : 1.0)
                           : (tiny ? 0.0 : tScaled);
  float t = min(tRaw, 1.0);  // q on the rim by rounding: stay on the circle
  // At q = Δ the direction of v, and with it s, is undefined: libmdf's det = 1 there (its
  // value across Δ) is s² = 2 - c.
  float s2 = ell == 0.0 ? 2.0 - tilt.c : ell * invT * invT;
  return RadialPreimageCore(t, s2, tilt.delta + v * invT);
}

// mdf::radialJacobianFactor (warp.h): (q.z/p.z)/det J_T with det = (s² + c)/2 and
// (q.z/p.z)² = (2t·det + (1 - t)c)/(1 + t) at the clamped t (libmdf's form for its rare
// cases, taken here everywhere: its one-division form would be a second path, see
// above): J = 2 sqrt((t s² + c)(1 + t)) / ((1 + t)(s² + c)), sums of terms >= 0, no
// cancellation at the rim or next to Δ. At q = Δ (t = 0, s² = 2 - c) it is sqrt(c), as
// in libmdf.
float radialJacobianFactor(RadialPreimageCore pre, Tilt tilt) {
  float onePlusT = 1.0 + pre.t, sc = pre.s2 + tilt.c;
  return 2.0 * sqrt((pre.t * pre.s2 + tilt.c) * onePlusT) / (onePlusT * sc);
}

// mdf::detail::radialMdf (variants.h): D(T^-1(h; Δ)) (eq. 5) as log N + e·log p.z, the
// exponent e = e_x R'x² + e_y R'y² taken at R' (p's direction: libmdf's weight/t²),
// p.z² = (1 - t)(1 + t), and log p.z = t²·L(t²) by the series below the switch, ½ log(w)
// above it: no division (libmdf divides by 1 - w). log(0) at the rim is held at the most
// negative float, so that e = 0 (a lobe of exponent 0) gives D = N there, not NaN.
float radialMdf(RadialPreimageCore pre) {
  float w = (1.0 - pre.t) * (1.0 + pre.t);
  float u = pre.t * pre.t;
  float e = uLobe.x * pre.rim.x * pre.rim.x + uLobe.y * pre.rim.y * pre.rim.y;
  float logZ = u < kSeriesSwitch ? u * logZOverUSeries(u) : max(0.5 * log(w), -3.0e38);
  return exp(uLogNorm + e * logZ);
}

// mdf::detail::cmul, cdiv, conj (warp.h): complex numbers as vec2.
vec2 cmul(vec2 a, vec2 b) { return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }
vec2 cdiv(vec2 a, vec2 b) {
  float n = b.x * b.x + b.y * b.y;
  return vec2((a.x * b.x + a.y * b.y) / n, (a.y * b.x - a.x * b.y) / n);
}
vec2 cconj(vec2 a) { return vec2(a.x, -a.y); }

// mdf::detail::mobiusDenominator, inverseMobiusDenominator (warp.h): 1 + conj(a) z and
// 1 - conj(a) w from the numerators u = z + a, v = w - a, as (c + a·u) + i (a × u) and
// (c - a·v) - i (a × v): written 1 ± a·z they cancel where |a| -> 1 and z -> -+a^.
vec2 mobiusDenominator(vec2 u, Tilt tilt) {
  vec2 a = tilt.delta;
  return vec2(tilt.c + dot(a, u), a.x * u.y - a.y * u.x);
}
vec2 inverseMobiusDenominator(vec2 v, Tilt tilt) {
  vec2 a = tilt.delta;
  return vec2(tilt.c - dot(a, v), -(a.x * v.y - a.y * v.x));
}

// mdf::detail::clampToDisk (warp.h): a result a few ulps outside the disk back on the circle.
vec2 clampToDisk(vec2 p) {
  float r2 = dot(p, p);
  return r2 > 1.0 ? p * inversesqrt(r2) : p;
}

// mdf::mobiusWarp (warp.h): M(z) = (z + a)/(1 + conj(a) z).
vec2 mobiusWarp(vec2 z, Tilt tilt) {
  vec2 u = z + tilt.delta;
  return clampToDisk(cdiv(u, mobiusDenominator(u, tilt)));
}

// mdf::MobiusPreimage (warp.h)
struct MobiusPreimage {
  vec2 p;
  float pz;      // z over p, from 1 - |M^-1(q)|² = c (1 - |q|²)/k², at most 1
  float factor;  // (q.z/p.z) |dM^-1/dq|² = (c/k²)^(3/2)
};

// mdf::inverseMobiusWarpWithJacobian(q, qz, tilt) (warp.h): one division, one square root;
// qz is the caller's h.z (it knows it to more digits than sqrt(1 - |q|²) near the rim);
// p.z capped at 1, which a c that is 1 - |Δ|² only to the rounding of a float normal can
// exceed next to Δ (log p.z > 0 made D = inf for a narrow lobe).
MobiusPreimage inverseMobiusWarpWithJacobian(vec2 q, float qz, Tilt tilt) {
  vec2 v = q - tilt.delta;
  vec2 den = inverseMobiusDenominator(v, tilt);
  float invK2 = 1.0 / dot(den, den);
  vec2 p = vec2(v.x * den.x + v.y * den.y, v.y * den.x - v.x * den.y) * invK2;
  float s2 = tilt.c * invK2;  // (p.z/q.z)²
  float sq = sqrt(s2);
  return MobiusPreimage(p, min(sq * qz, 1.0), s2 * sq);
}

// mdf::detail::mobiusMdf (variants.h): D(M^-1(h; Δ)) (q.z/p.z) |dM^-1/dq|², h.z >= 0.
float mobiusMdf(Tilt tilt, vec3 h) {
  MobiusPreimage pre = inverseMobiusWarpWithJacobian(h.xy, h.z, tilt);
  // L from w (p.z is what carries the digits: next to Δ at |Δ| -> 1, |p| from the
  // division is far less accurate); towards the rim log(p.z)/|p|², where w could
  // underflow for h at a grazing angle while D is not yet 0 (e < 1).
  // One log for both sides (see "Branches" above): ½ log(w)/(1 - w) or log(p.z)/|p|²,
  // the series where 1 - w is below the switch.
  float w = pre.pz * pre.pz;
  float weight = uLobe.x * pre.p.x * pre.p.x + uLobe.y * pre.p.y * pre.p.y;
  float uw = 1.0 - w;
  bool fromW = w >= 0.5;
  float L = fromW && uw < kSeriesSwitch ? logZOverUSeries(uw)
                                        : log(fromW ? w : pre.pz) / (fromW ? 2.0 * uw : dot(pre.p, pre.p));
  float logD = weight == 0.0 ? uLogNorm : (!fromW && pre.pz <= 0.0 ? -3.0e38 : uLogNorm + weight * L);
  return exp(logD) * pre.factor;
}

// mdf::ShadingFrame (variants.h): (t', b', ñ), t' = x made orthogonal to ñ.
struct ShadingFrame {
  vec3 t, b, n;
};

// mdf::ShadingFrame::fromTilt
// (ñ = (±1, 0, 0) exactly, c = 0, which tiltFromNormal does not give: t' = (0, 0, -+1).)
ShadingFrame shadingFrameFromTilt(Tilt tilt) {
  vec3 n = tiltNormal(tilt);
  float len2 = n.y * n.y + tilt.c;
  vec3 t = len2 > 0.0 ? vec3(len2, -n.x * n.y, -n.x * n.z) * inversesqrt(len2)
                      : vec3(0.0, 0.0, n.x > 0.0 ? -1.0 : 1.0);
  return ShadingFrame(t, cross(n, t), n);
}

// mdf::ShadingFrame::toLocal / toBase
vec3 frameToLocal(ShadingFrame f, vec3 v) { return vec3(dot(v, f.t), dot(v, f.b), dot(v, f.n)); }
vec3 frameToBase(ShadingFrame f, vec3 v) { return v.x * f.t + v.y * f.b + v.z * f.n; }

// mdf::ggxAlphaFromAsExponent (gltf_aniso.h): sqrt(2 / (e - 1)), at most 1 (MATH.md 10.2).
float ggxAlphaFromAsExponent(float e) { return min(sqrt(2.0 / (max(e, 1.0001) - 1.0)), 1.0); }

// mdf::GltfAnisotropy (gltf_aniso.h): KHR_materials_anisotropy's alphaRoughness, strength
// and direction; alphaT = mix(alphaRoughness, 1, strength²), alphaB = alphaRoughness.
struct GltfAnisotropy {
  float alphaRoughness;
  float strength;
  vec2 direction;
};

// mdf::GltfAnisotropy::fromLobe: α per axis of uLobe, the rougher axis the direction.
GltfAnisotropy gltfAnisotropyFromLobe() {
  float ax = ggxAlphaFromAsExponent(uLobe.x), ay = ggxAlphaFromAsExponent(uLobe.y);
  float lo = min(ax, ay), hi = max(ax, ay);
  float s = lo < 1.0 ? sqrt(clamp((hi - lo) / (1.0 - lo), 0.0, 1.0)) : 0.0;
  return GltfAnisotropy(lo, s, ax >= ay ? vec2(1.0, 0.0) : vec2(0.0, 1.0));
}
// The material gltf-aniso shades with: from uLobe, or per pixel from the glTF map of
// the export (MDF_HAS_GLTF_MAP: preview.frag sets gGltfTexel before shading).
#if defined(MDF_HAS_GLTF_MAP) || defined(MDF_FILTERED)
GltfAnisotropy gGltfTexel;
GltfAnisotropy gltfMaterial() { return gGltfTexel; }
#else
GltfAnisotropy gltfMaterial() { return gltfAnisotropyFromLobe(); }
#endif

float gltfAlphaT(GltfAnisotropy g) { return g.alphaRoughness + (1.0 - g.alphaRoughness) * (g.strength * g.strength); }

// mdf::GgxFrame::fromTilt (gltf_aniso.h): the extension's frame (MATH.md section 11),
// t = (d, 0) in the geometric tangent plane, b = n_geometric × t, n = ñ (not orthonormal).
ShadingFrame ggxFrameFromTilt(Tilt tilt, vec2 d) {
  vec2 u = dot(d, d) > 0.0 ? normalize(d) : vec2(1.0, 0.0);
#ifdef MDF_GLTF_CORE
  // Core glTF (the extension left out, MATH.md section 17.4): t made orthogonal to ñ.
  vec3 n = tiltNormal(tilt);
  vec3 t = normalize(vec3(u, 0.0) - dot(vec3(u, 0.0), n) * n);
  return ShadingFrame(t, cross(n, t), n);
#else
  return ShadingFrame(vec3(u, 0.0), vec3(-u.y, u.x, 0.0), tiltNormal(tilt));
#endif
}

// mdf::ggxAnisoD (gltf_aniso.h): the extension's D_GGX_anisotropic.
float ggxAnisoD(float at, float ab, float th, float bh, float nh) {
  float a2 = at * ab;
  vec3 f = vec3(ab * th, at * bh, a2 * nh);
  float w2 = a2 / dot(f, f);
  return a2 * w2 * w2 / kPi;
}

// mdf::clampedCosine (gltf_aniso.h): a cosine clamped to [0, 1], as the extension's
// sample implementation takes ñ·l, ñ·v and ñ·h (MATH.md section 11, the horizon).
float clampedCosine(vec3 a, vec3 b) { return clamp(dot(a, b), 0.0, 1.0); }

// mdf::ggxAnisoV (gltf_aniso.h): the extension's V_GGX_anisotropic, ñ·l and ñ·v clamped.
float ggxAnisoV(float at, float ab, ShadingFrame fr, vec3 l, vec3 v) {
  float nl = clampedCosine(fr.n, l), nv = clampedCosine(fr.n, v);
  float gv = nl * length(vec3(at * dot(fr.t, v), ab * dot(fr.b, v), nv));
  float gl = nv * length(vec3(at * dot(fr.t, l), ab * dot(fr.b, l), nl));
  return clamp(0.5 / (gv + gl), 0.0, 1.0);
}

// mdf::gltfAnisoMdf (gltf_aniso.h): D in the extension's frame, 0 where h·ñ <= 0.
float gltfAnisoMdf(GltfAnisotropy g, Tilt tilt, vec3 h) {
  ShadingFrame fr = ggxFrameFromTilt(tilt, g.direction);
  float nh = dot(h, fr.n);
  if (!(nh > 0.0)) return 0.0;
  return ggxAnisoD(gltfAlphaT(g), g.alphaRoughness, dot(h, fr.t), dot(h, fr.b), nh);
}

// D of the material as the BRDF takes it, at the clamped ñ·h (mdf::gltfAnisoVD's d): > 0
// where ñ·h <= 0, which only a v below ñ's horizon reaches.
float gltfBrdfD(Tilt tilt, vec3 h) {
  GltfAnisotropy g = gltfMaterial();
  ShadingFrame fr = ggxFrameFromTilt(tilt, g.direction);
  return ggxAnisoD(gltfAlphaT(g), g.alphaRoughness, dot(h, fr.t), dot(h, fr.b), clampedCosine(h, fr.n));
}

// V of the material for l and v (mdf::gltfAnisoVD without D).
float gltfVisibility(Tilt tilt, vec3 l, vec3 v) {
  GltfAnisotropy g = gltfMaterial();
  return ggxAnisoV(gltfAlphaT(g), g.alphaRoughness, ggxFrameFromTilt(tilt, g.direction), l, v);
}

// mdf::detail::nmapMdf (variants.h): N (h·ñ)^(e_x cos²φ_h + e_y sin²φ_h) (eq. 2).
// log(h·ñ) as ½ log1p(-sin²θ), sin²θ = |h × ñ|², as libmdf takes it: log(hn) rounds
// 1 - h·ñ ≈ 1/e to eps (2e-3 of D at e = 1e4, measured), while the cross product keeps
// sin²θ to relative precision. libmdf's ½ log1p(-u) is ½ logOneMinus(u, 1 - u); here
// u·logZOverU(u, cos θ), whose series below the switch needs no log1p. Towards ñ's
// horizon cos θ carries the digits.
float nmapMdf(Tilt tilt, vec3 h) {
  float hn = dot(h, tiltNormal(tilt));
  if (hn <= 0.0) return 0.0;
  float u = h.x * h.x + h.y * h.y;
  float e = u > 0.0 ? (uLobe.x * h.x * h.x + uLobe.y * h.y * h.y) / u : 0.5 * (uLobe.x + uLobe.y);
  if (e == 0.0) return exp(uLogNorm);
  vec3 s = cross(h, tiltNormal(tilt));
  float sin2 = dot(s, s);
  float logCos = hn > 0.5 && sin2 < 1.0 ? sin2 * logZOverU(sin2, hn) : log(hn);
  return exp(uLogNorm + e * logCos);
}

// The cases of mdf::deformedMdf(Variant, Lobe, Tilt, Vec3) (variants.h), one function a
// variant: the assembler names the technique's in MDF_VARIANT_FUNCTION (brdf.glsl calls
// it), so that a shader include holds that variant's functions alone.
float anisoVariantMdf(Tilt tilt, vec3 h) { return anisoMdf(h); }
float nmapVariantMdf(Tilt tilt, vec3 h) { return nmapMdf(tilt, h); }
float frameVariantMdf(Tilt tilt, vec3 h) { return anisoMdf(frameToLocal(shadingFrameFromTilt(tilt), h)); }
float mdfVariantMdf(Tilt tilt, vec3 h) {
  if (h.z < 0.0) return 0.0;
  return radialMdf(radialPreimage(h.xy, tilt, false));
}
float mdfJacobianVariantMdf(Tilt tilt, vec3 h) {
  if (h.z < 0.0) return 0.0;
  RadialPreimageCore pre = radialPreimage(h.xy, tilt, true);
  return radialMdf(pre) * radialJacobianFactor(pre, tilt);
}
float mobiusVariantMdf(Tilt tilt, vec3 h) {
  if (h.z < 0.0) return 0.0;
  return mobiusMdf(tilt, h);
}
float gltfAnisoVariantMdf(Tilt tilt, vec3 h) { return gltfAnisoMdf(gltfMaterial(), tilt, h); }

// mdf::deformedMdf(Variant, Lobe, Tilt, Vec3) (variants.h). `variant` is a compile-time
// constant at every call, so only its case is compiled.
float deformedMdf(int variant, Tilt tilt, vec3 h) {
  if (variant == MDF_VARIANT_ANISO) return anisoVariantMdf(tilt, h);
  if (variant == MDF_VARIANT_NMAP) return nmapVariantMdf(tilt, h);
  if (variant == MDF_VARIANT_FRAME) return frameVariantMdf(tilt, h);
  if (variant == MDF_VARIANT_GLTF_ANISO) return gltfAnisoVariantMdf(tilt, h);
  if (variant == MDF_VARIANT_MDF) return mdfVariantMdf(tilt, h);
  if (variant == MDF_VARIANT_MDF_JACOBIAN) return mdfJacobianVariantMdf(tilt, h);
  return mobiusVariantMdf(tilt, h);  // MDF_VARIANT_MOBIUS
}

// mdf::schlickFresnel (brdf.h)
vec3 schlickFresnel(vec3 f0, float c) {
  float m = clamp(1.0 - c, 0.0, 1.0);
  float m2 = m * m;
  return f0 + (vec3(1.0) - f0) * (m2 * m2 * m);
}

// mdf::sampleAnisoMdf (sampling.h): Ashikhmin-Shirley half-vector sampling (eq. 9, 10).
vec3 sampleAnisoMdf(vec2 u) {
  float ratio = sqrt((uLobe.x + 1.0) / (uLobe.y + 1.0));
  float x4 = 4.0 * u.x;
  int quadrant = min(3, int(x4));
  float f = x4 - float(quadrant);
  float s = (quadrant == 1 || quadrant == 3) ? 1.0 - f : f;
  float first = atan(ratio * tan(0.5 * kPi * s));
  float phi = quadrant == 0 ? first : quadrant == 1 ? kPi - first : quadrant == 2 ? kPi + first
                                                                                   : 2.0 * kPi - first;
  float cp = cos(phi), sp = sin(phi);
  float e = uLobe.x * cp * cp + uLobe.y * sp * sp;
  float lg = log(1.0 - u.y) / (e + 1.0);  // log1p(-u.y): u.y is a sample, not near 0 in value
  float cosTheta = exp(lg);
  float sinTheta = sqrt(max(0.0, (1.0 - cosTheta) * (1.0 + cosTheta)));
  return vec3(sinTheta * cp, sinTheta * sp, cosTheta);
}

#ifdef MDF_FILTERED
// The filtered form (mdf/filtered.h, MATH.md section 16). A covariance is a vec3 (xx, yy, xy).

// mdf::congruence: G C Gᵀ for G = [g.x g.y; g.z g.w].
vec3 congruence(vec4 g, vec3 c) {
  vec2 a = vec2(g.x * c.x + g.y * c.z, g.x * c.z + g.y * c.y);
  vec2 b = vec2(g.z * c.x + g.w * c.z, g.z * c.z + g.w * c.y);
  return vec3(a.x * g.x + a.y * g.y, b.x * g.z + b.y * g.w, a.x * g.z + a.y * g.w);
}

// mdf::covarianceInLobeDomain for MDF_VARIANT.
vec3 covarianceInLobeDomain(Tilt tilt, vec3 c) {
  vec2 d = tilt.delta;
  if (MDF_VARIANT == MDF_VARIANT_NMAP || MDF_VARIANT == MDF_VARIANT_FRAME) {
    ShadingFrame f = shadingFrameFromTilt(tilt);
    return congruence(tilt.nz * vec4(f.t.xy, f.b.xy), c);
  }
  if (MDF_VARIANT == MDF_VARIANT_MDF || MDF_VARIANT == MDF_VARIANT_MDF_JACOBIAN ||
      MDF_VARIANT == MDF_VARIANT_MOBIUS) {
    float k = MDF_VARIANT == MDF_VARIANT_MOBIUS ? 1.0 / tilt.nz : tilt.nz;
    return congruence(k * vec4(1.0 - d.x * d.x, -d.x * d.y, -d.x * d.y, 1.0 - d.y * d.y), c);
  }
  return c;
}

// mdf::principalAxes: (along, across, cos ψ, sin ψ), the rotation ψ in [-π/4, π/4] by the
// half angle of 2θ = atan2(2 m.xy, m.xx - m.yy) (no atan, cos or sin: the filtered
// forms' cost, docs/benchmarks.md), each of cos θ, sin θ from the larger of 1 ± cos 2θ.
vec4 principalAxes(vec3 m) {
  float mean = 0.5 * (m.x + m.y), halfDiff = 0.5 * (m.x - m.y);
  float r = length(vec2(halfDiff, m.z));
  float hi = mean + r;
  float lo = hi > 0.0 ? max((m.x * m.y - m.z * m.z) / hi, 0.0) : 0.0;
  if (!(r > 0.0)) return vec4(hi, lo, 1.0, 0.0);
  float c2 = halfDiff / r, s2 = m.z / r;
  if (c2 >= 0.0) {  // |θ| <= π/4: ψ = θ
    float c = sqrt(0.5 * (1.0 + c2));
    return vec4(hi, lo, c, s2 / (2.0 * c));
  }
  float s = (s2 < 0.0 ? -1.0 : 1.0) * sqrt(0.5 * (1.0 - c2));  // cos θ >= 0
  float c = s2 / (2.0 * s);
  // ψ = θ - π/2 (θ > 0) or θ + π/2: the other axis.
  return s > 0.0 ? vec4(lo, hi, s, -c) : vec4(lo, hi, -s, c);
}

// mdf::lobeSlopeVariance, mdf::lobeExponentFromVariance (MATH.md 10.1).
float lobeSlopeVariance(float e) { return 1.0 / (max(e, 1.0001) - 1.0); }
float lobeExponentFromVariance(float v) { return 1.0 + 1.0 / min(v, 1.0 / (1.0001 - 1.0)); }

// mdf::widenedLobe with mdf::covarianceInLobeDomain: sets uLobe and uLogNorm, returns
// (cos ψ, sin ψ). c is the footprint's covariance of macro slopes in the material frame.
vec2 filteredLobe(Tilt tilt, vec3 c) {
  uLobe = uBaseLobe;
  uLogNorm = uBaseLogNorm;
  if (c == vec3(0.0)) return vec2(1.0, 0.0);
  vec3 d = covarianceInLobeDomain(tilt, c);
  float vx = lobeSlopeVariance(uBaseLobe.x), vy = lobeSlopeVariance(uBaseLobe.y);
  vec4 a = principalAxes(vec3(vx + d.x, vy + d.y, d.z));
  float least = min(vx, vy);
  uLobe = vec2(lobeExponentFromVariance(max(a.x, least)), lobeExponentFromVariance(max(a.y, least)));
  uLogNorm = 0.5 * log((uLobe.x + 1.0) * (uLobe.y + 1.0)) - log(2.0 * kPi);
  return a.zw;
}

// mdf::widenedGltf: α² + 2 C in the geometric plane.
GltfAnisotropy widenedGltf(GltfAnisotropy g, vec3 c) {
  if (c == vec3(0.0)) return g;
  float at2 = gltfAlphaT(g) * gltfAlphaT(g), ab2 = g.alphaRoughness * g.alphaRoughness;
  vec2 d = dot(g.direction, g.direction) > 0.0 ? normalize(g.direction) : vec2(1.0, 0.0);
  vec4 p = principalAxes(vec3(at2 * d.x * d.x + ab2 * d.y * d.y + 2.0 * c.x,
                              at2 * d.y * d.y + ab2 * d.x * d.x + 2.0 * c.y,
                              (at2 - ab2) * d.x * d.y + 2.0 * c.z));
  float hiA = min(sqrt(max(p.x, p.y)), 1.0), loA = min(sqrt(min(p.x, p.y)), 1.0);
  vec2 direction = p.x >= p.y ? p.zw : vec2(-p.w, p.z);  // ψ, or ψ + π/2
  float s = loA < 1.0 ? sqrt(clamp((hiA - loA) / (1.0 - loA), 0.0, 1.0)) : 0.0;
  return GltfAnisotropy(loA, s, direction);
}
#endif
