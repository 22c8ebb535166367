// The MDF mathematics of libmdf (MATH.md sections 1-6) in GLSL, for the preview.
// Each function carries the name of the C++ function it mirrors; tests/render holds the
// two together (CPU against GLSL, per technique, at most 1e-3 relative error).
//
// Needs, from the assembler (render/preview_renderer.cpp): MDF_VARIANT (an index in the
// order of mdf::Variant) and the uniforms uLobe = (e_x, e_y) and uLogNorm.

const float kPi = 3.14159265358979323846;

#define MDF_VARIANT_ANISO 0
#define MDF_VARIANT_NMAP 1
#define MDF_VARIANT_FRAME 2
#define MDF_VARIANT_MDF 3
#define MDF_VARIANT_MDF_JACOBIAN 4
#define MDF_VARIANT_MOBIUS 5

uniform vec2 uLobe;       // (e_x, e_y): mdf::Lobe
uniform float uLogNorm;   // mdf::logNormalization(lobe), in float on the CPU (log1p)

// mdf::Tilt (warp.h): Δ = (ñ.x, ñ.y) and c = ñ.z² = 1 - |Δ|², kept apart because
// 1 - dot(Δ, Δ) loses every digit as |Δ| -> 1.
struct Tilt {
  vec2 delta;
  float c;
};

// mdf::Tilt::fromNormal
Tilt tiltFromNormal(vec3 n) { return Tilt(n.xy, n.z * n.z); }

// mdf::Tilt::normal
vec3 tiltNormal(Tilt tilt) { return vec3(tilt.delta, sqrt(tilt.c)); }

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
float logZOverU(float u, float z) {
  if (u < kSeriesSwitch)
    return -(1.0 / 2.0 + u * (1.0 / 4.0 + u * (1.0 / 6.0 + u * (1.0 / 8.0 +
             u * (1.0 / 10.0 + u * (1.0 / 12.0 + u * (1.0 / 14.0)))))));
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

// mdf::RadialPreimage (warp.h)
struct RadialPreimage {
  vec2 p;     // T^-1(q)
  float t;    // |p|
  float det;  // det J_T(p)
};

// mdf::inverseRadialWarp (warp.h): eq. 4 without normalising d (MATH.md section 4):
// one square root, one division, and the root that never subtracts nearly equal numbers.
RadialPreimage inverseRadialWarp(vec2 q, Tilt tilt) {
  vec2 v = q - tilt.delta;
  float ell = dot(v, v);
  if (ell == 0.0) return RadialPreimage(vec2(0.0), 0.0, 1.0);
  float beta = dot(tilt.delta, v);
  float rho = sqrt(beta * beta + tilt.c * ell);
  float t = beta > 0.0 ? (beta + rho) / tilt.c : ell / (rho - beta);
  t = min(t, 1.0);  // q on the rim by rounding: stay on the circle
  vec2 p = q - (1.0 - t) * tilt.delta;
  float det = 0.5 * (ell / (t * t) + tilt.c);
  return RadialPreimage(p, t, det);
}

// mdf::radialJacobianFactor (warp.h): (q.z / p.z) / det J_T(p), with the rim limit.
float radialJacobianFactor(vec2 q, RadialPreimage pre) {
  float pz = sqrt((1.0 - pre.t) * (1.0 + pre.t));
  if (pz == 0.0) return 1.0 / sqrt(pre.det);
  return diskZ(q) / (pz * pre.det);
}

// mdf::detail::cmul, cdiv, conj (warp.h): complex numbers as vec2.
vec2 cmul(vec2 a, vec2 b) { return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }
vec2 cdiv(vec2 a, vec2 b) {
  float n = b.x * b.x + b.y * b.y;
  return vec2((a.x * b.x + a.y * b.y) / n, (a.y * b.x - a.x * b.y) / n);
}
vec2 cconj(vec2 a) { return vec2(a.x, -a.y); }

// mdf::mobiusWarp (warp.h): M(z) = (z + a)/(1 + conj(a) z).
vec2 mobiusWarp(vec2 z, Tilt tilt) {
  vec2 a = tilt.delta;
  return cdiv(z + a, vec2(1.0, 0.0) + cmul(cconj(a), z));
}

// mdf::MobiusPreimage (warp.h)
struct MobiusPreimage {
  vec2 p;
  float pz;
  float factor;  // (q.z/p.z) |dM^-1/dq|^2 = c^(3/2) / k^3
};

// mdf::inverseMobiusWarpWithJacobian (warp.h)
MobiusPreimage inverseMobiusWarpWithJacobian(vec2 q, Tilt tilt) {
  vec2 a = tilt.delta;
  vec2 den = vec2(1.0, 0.0) - cmul(cconj(a), q);
  float k = length(den);
  vec2 p = cdiv(q - a, den);
  float sc = sqrt(tilt.c);
  return MobiusPreimage(p, sc * diskZ(q) / k, sc * tilt.c / (k * k * k));
}

// mdf::ShadingFrame (variants.h): (t', b', ñ), t' = x made orthogonal to ñ.
struct ShadingFrame {
  vec3 t, b, n;
};

// mdf::ShadingFrame::fromTilt
ShadingFrame shadingFrameFromTilt(Tilt tilt) {
  vec3 n = tiltNormal(tilt);
  float len = sqrt(n.y * n.y + tilt.c);
  vec3 t = vec3(n.y * n.y + tilt.c, -n.x * n.y, -n.x * n.z) / len;
  return ShadingFrame(t, cross(n, t), n);
}

// mdf::ShadingFrame::toLocal / toBase
vec3 frameToLocal(ShadingFrame f, vec3 v) { return vec3(dot(v, f.t), dot(v, f.b), dot(v, f.n)); }
vec3 frameToBase(ShadingFrame f, vec3 v) { return v.x * f.t + v.y * f.b + v.z * f.n; }

// mdf::deformedMdf(Variant, Lobe, Tilt, Vec3) (variants.h). `variant` is a compile-time
// constant at every call, so only its case is compiled.
float deformedMdf(int variant, Tilt tilt, vec3 h) {
  if (variant == MDF_VARIANT_ANISO) return anisoMdf(h);
  if (variant == MDF_VARIANT_NMAP) {
    float hn = dot(h, tiltNormal(tilt));
    if (hn <= 0.0) return 0.0;
    float u = h.x * h.x + h.y * h.y;
    float e = u > 0.0 ? (uLobe.x * h.x * h.x + uLobe.y * h.y * h.y) / u : 0.5 * (uLobe.x + uLobe.y);
    if (e == 0.0) return exp(uLogNorm);
    return exp(uLogNorm + e * log(hn));
  }
  if (variant == MDF_VARIANT_FRAME) return anisoMdf(frameToLocal(shadingFrameFromTilt(tilt), h));
  if (variant == MDF_VARIANT_MDF) {
    if (h.z < 0.0) return 0.0;
    RadialPreimage pre = inverseRadialWarp(h.xy, tilt);
    float pz = sqrt((1.0 - pre.t) * (1.0 + pre.t));
    return exp(logAnisoMdf(pre.p.x, pre.p.y, pz));
  }
  if (variant == MDF_VARIANT_MDF_JACOBIAN) {
    if (h.z < 0.0) return 0.0;
    RadialPreimage pre = inverseRadialWarp(h.xy, tilt);
    float pz = sqrt((1.0 - pre.t) * (1.0 + pre.t));
    return exp(logAnisoMdf(pre.p.x, pre.p.y, pz)) * radialJacobianFactor(h.xy, pre);
  }
  // MDF_VARIANT_MOBIUS
  if (h.z < 0.0) return 0.0;
  MobiusPreimage pre = inverseMobiusWarpWithJacobian(h.xy, tilt);
  return exp(logAnisoMdf(pre.p.x, pre.p.y, pre.pz)) * pre.factor;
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
