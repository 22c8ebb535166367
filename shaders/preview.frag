// Fragment stage of the per-pixel techniques (MATH.md section 3): the specular BRDF of
// brdf.glsl with the MDF of the technique, summed over the lights, plus the environment
// map when the scene has one.
//
// From the assembler: MDF_VARIANT, MDF_NUM_LIGHTS, and optionally MDF_HAS_NORMAL_MAP,
// MDF_HAS_ENVIRONMENT (with MDF_ENV_SAMPLES), MDF_HAS_GLTF_MAP (gltf-aniso's material per
// texel), MDF_HAS_LUT (lut.glsl is then included,
// MDF_LUT_WARP for content warp), MDF_FILTERED (the filtered form: the footprint's
// moments widen the lobe, MATH.md section 16), MDF_DEBUG_OUTPUTS (the tests' extra
// attachments).

in vec3 vPosition;
in vec3 vNormal;
in vec3 vTangent;
in float vBitangentSign;  // +1 where n × t is +v, -1 on mirrored UVs
in vec2 vUv;

layout(location = 0) out vec4 outColor;
#ifdef MDF_DEBUG_OUTPUTS
layout(location = 1) out vec4 outNormal;  // ñ in the material frame, D of the first light
layout(location = 2) out vec4 outLight;   // l of the first light in the material frame
layout(location = 3) out vec4 outView;    // v in the material frame
#endif

uniform vec3 uCameraPosition;
uniform vec2 uBrushing;  // (cos θ, sin θ): the brushing direction in texture space

#if MDF_NUM_LIGHTS > 0
uniform vec4 uLightPosition[MDF_NUM_LIGHTS];  // w = 0: direction towards the light; 1: point
uniform vec3 uLightRadiance[MDF_NUM_LIGHTS];  // irradiance at normal incidence (point: at 1)
#endif

#ifdef MDF_HAS_NORMAL_MAP
uniform sampler2D uNormalMap;  // RGB = (n + 1)/2, tangent space of the texture
uniform float uGreenSign;      // +1: OpenGL convention (y to +v); -1: DirectX
#endif

#if defined(MDF_HAS_NORMAL_MAP) || defined(MDF_HAS_GLTF_MAP)
uniform vec2 uTiling;
#endif

#ifdef MDF_HAS_GLTF_MAP
// scratch::MaterialMaps::gltf: roughness, anisotropy strength, the unit anisotropy
// direction (cos, sin) in tangent space; with the normal map's tiling.
uniform sampler2D uGltfMap;
#endif

#ifdef MDF_HAS_ENVIRONMENT
uniform sampler2D uEnvironment;  // lat-long, row 0 = straight up
uniform float uEnvIntensity;
uniform float uEnvTexelSolidAngle;  // 4π / (width · height)
#endif

#ifdef MDF_HAS_ENVIRONMENT
// The sampler whose pdf is closest to the shading MDF: the variant itself when it is a
// density (mdf::isDensity), else frame for nmap and mdf-jacobian for mdf; gltf-aniso
// samples GGX's slopes (sampleGgxHalfVector), whose pdf is D (ñ·h) ñ.z, not D.
const int kSamplerVariant = MDF_VARIANT == MDF_VARIANT_NMAP  ? MDF_VARIANT_FRAME
                            : MDF_VARIANT == MDF_VARIANT_MDF ? MDF_VARIANT_MDF_JACOBIAN
                                                             : MDF_VARIANT;

#ifdef MDF_HAS_LUT
const bool kExactWeight = false;  // the table's MDF is close to, not equal to, the sampler's
#else
const bool kExactWeight = kSamplerVariant == MDF_VARIANT && MDF_VARIANT != MDF_VARIANT_GLTF_ANISO;  // D / pdf = 1
#endif

// GGX's half vector in the extension's frame (t, b, ñ), with pdf D (ñ·h) ñ.z over solid
// angle (MATH.md section 11): the slope (α_t r cos φ, α_b r sin φ), φ = 2π u.x and
// r² = u.y / (1 - u.y) (the inverse of GGX's radial slope CDF r² / (1 + r²)), taken along
// the dual basis (b × ñ, ñ × t, z) of the frame. The AS lobe's sampler would leave GGX's
// longer tail with unbounded weights D / pdf.
vec3 sampleGgxHalfVector(Tilt tilt, vec2 u) {
  GltfAnisotropy g = gltfMaterial();
  ShadingFrame fr = ggxFrameFromTilt(tilt, g.direction);
  float phi = 2.0 * kPi * u.x;
  float r = sqrt(u.y / (1.0 - u.y));
  vec2 slope = r * vec2(gltfAlphaT(g) * cos(phi), g.alphaRoughness * sin(phi));
#ifdef MDF_GLTF_CORE
  // An orthonormal frame is its own dual basis; t × b = ñ.
  return normalize(slope.x * fr.t + slope.y * fr.b + fr.n);
#else
  return normalize(slope.x * cross(fr.b, fr.n) + slope.y * cross(fr.n, fr.t) + vec3(0.0, 0.0, 1.0));
#endif
}

// mdf::sampleMdf (sampling.h) for kSamplerVariant.
vec3 sampleHalfVector(Tilt tilt, vec2 u) {
  if (kSamplerVariant == MDF_VARIANT_GLTF_ANISO) return sampleGgxHalfVector(tilt, u);
  vec3 h0 = sampleAnisoMdf(u);
  if (kSamplerVariant == MDF_VARIANT_FRAME) return normalize(frameToBase(shadingFrameFromTilt(tilt), h0));
  if (kSamplerVariant == MDF_VARIANT_MDF_JACOBIAN) {
    vec2 q = radialWarp(h0.xy, tilt);
    return vec3(q, diskZ(q));
  }
  if (kSamplerVariant == MDF_VARIANT_MOBIUS) {
    vec2 q = mobiusWarp(h0.xy, tilt);
    return vec3(q, diskZ(q));
  }
  return h0;
}

// The pdf of sampleHalfVector over solid angle.
float samplerPdf(Tilt tilt, vec3 h) {
#ifdef MDF_GLTF_CORE
  // a |det A| = ñ·(t × b) = 1 in an orthonormal frame.
  if (kSamplerVariant == MDF_VARIANT_GLTF_ANISO) return gltfAnisoVariantMdf(tilt, h) * dot(h, tiltNormal(tilt));
#else
  if (kSamplerVariant == MDF_VARIANT_GLTF_ANISO) return gltfAnisoVariantMdf(tilt, h) * dot(h, tiltNormal(tilt)) * tilt.nz;
#endif
  return deformedMdf(kSamplerVariant, tilt, h);
}

vec3 environment(vec3 dir, float lod) {
  vec2 uv = vec2(0.5 + atan(dir.x, -dir.z) / (2.0 * kPi), acos(clamp(dir.y, -1.0, 1.0)) / kPi);
  return textureLod(uEnvironment, uv, lod).rgb;
}

// ∫ f_s L cos dl by importance sampling the half vector: with pdf_l = pdf_h / (4 v·h)
// the estimator is L · F · (ñ·l)/max(ñ·l, ñ·v) · D/pdf_h (gltf-aniso: L · F · 4 (v·h)
// (ñ·l) V · D/pdf_h). Filtered importance sampling:
// the mip level matches the solid angle of one sample. gltf-aniso shades a v below ñ's
// horizon as the BRDF does (ñ·v clamped at 0, MATH.md section 11), over the half vectors
// its sampler draws (ñ·h > 0).
vec3 environmentLighting(Tilt tilt, vec3 v, vec3 tm, vec3 bm, vec3 nm) {
  vec3 n = tiltNormal(tilt);
  float nv = dot(n, v);
#if MDF_VARIANT != MDF_VARIANT_GLTF_ANISO
  if (!(nv > 0.0)) return vec3(0.0);
#endif
  // Cranley-Patterson rotation per pixel (deterministic: a hash of the pixel).
  vec2 shift = fract(sin(vec2(dot(gl_FragCoord.xy, vec2(12.9898, 78.233)),
                              dot(gl_FragCoord.xy, vec2(39.3468, 11.135)))) * 43758.5453);
  vec3 sum = vec3(0.0);
  for (int k = 0; k < MDF_ENV_SAMPLES; ++k) {
    vec2 u = fract(vec2((float(k) + 0.5) / float(MDF_ENV_SAMPLES),
                        float(bitfieldReverse(uint(k))) * 2.3283064365386963e-10) + shift);
    u.y = min(u.y, 0.99999);
    vec3 h = sampleHalfVector(tilt, u);
    float vh = dot(v, h);
    if (!(vh > 0.0)) continue;
    vec3 l = 2.0 * vh * h - v;
    float nl = dot(n, l);
    if (!(nl > 0.0)) continue;
    float pdf = samplerPdf(tilt, h);
    if (!(pdf > 0.0)) continue;
    float weight = kExactWeight ? 1.0 : shadingMdf(tilt, h) / pdf;
    float lod = max(0.5 * log2((4.0 * vh / (float(MDF_ENV_SAMPLES) * pdf)) / uEnvTexelSolidAngle) + 1.0, 0.0);
    vec3 world = l.x * tm + l.y * bm + l.z * nm;
#if MDF_VARIANT == MDF_VARIANT_GLTF_ANISO
    float cosine = 4.0 * vh * nl * gltfVisibility(tilt, l, v);
#else
    float cosine = nl / max(nl, nv);
#endif
    sum += environment(world, lod) * schlickFresnel(uF0, vh) * (cosine * weight);
  }
  return sum * (uEnvIntensity / float(MDF_ENV_SAMPLES));
}
#endif

void main() {
  // The tangent frame of the surface (t along dP/du), turned by the brushing angle into
  // the material frame (tm = the e_x direction).
  vec3 n = normalize(vNormal);
  vec3 t = normalize(vTangent - dot(vTangent, n) * n);
  vec3 b = (vBitangentSign < 0.0 ? -1.0 : 1.0) * cross(n, t);
  vec3 tm = uBrushing.x * t + uBrushing.y * b;
  vec3 bm = -uBrushing.y * t + uBrushing.x * b;

  vec3 nt = vec3(0.0, 0.0, 1.0);
#ifdef MDF_HAS_NORMAL_MAP
  // Image row 0 is texel row 0 (t = 0) but holds the top of the texture, v = 1
  // (MATH.md section 1): t = 1 - v, which REPEAT makes -v for any tiling.
  vec2 st = vUv * uTiling;
  vec3 m = texture(uNormalMap, vec2(st.x, -st.y)).rgb * 2.0 - 1.0;
  m.y *= uGreenSign;
  m.z = max(m.z, 1e-3);  // a normal at or below the surface (8-bit rounding): keep c > 0
  m = normalize(m);
  nt = vec3(uBrushing.x * m.x + uBrushing.y * m.y, -uBrushing.y * m.x + uBrushing.x * m.y, m.z);
#endif
#ifdef MDF_FILTERED
  vec3 cov;
  filteredFootprint(st, uBrushing, nt, cov);
  vec3 ntMaterial = nt;
  vec3 tmMaterial = tm, bmMaterial = bm;
#if MDF_VARIANT != MDF_VARIANT_GLTF_ANISO
  // The widened lobe in the material frame turned by ψ about z (mdf::filteredSpecularBrdf).
  vec2 turn = filteredLobe(tiltFromNormal(nt), cov);
  float cp = turn.x, sp = turn.y;
  nt = vec3(cp * nt.x + sp * nt.y, -sp * nt.x + cp * nt.y, nt.z);
  vec3 tmTurned = cp * tm + sp * bm;
  bm = -sp * tm + cp * bm;
  tm = tmTurned;
#else
  uLobe = uBaseLobe;
  uLogNorm = uBaseLogNorm;
#endif
#endif
  Tilt tilt = tiltFromNormal(nt);
#ifdef MDF_HAS_GLTF_MAP
  // The texel's material (MATH.md section 11): α = roughness², the direction turned from
  // tangent space into the material frame as the normal is.
  vec2 gst = vUv * uTiling;
  vec4 gm = texture(uGltfMap, vec2(gst.x, -gst.y));
  vec2 gd = dot(gm.zw, gm.zw) > 0.0 ? normalize(gm.zw) : vec2(1.0, 0.0);
  gGltfTexel = GltfAnisotropy(gm.x * gm.x, clamp(gm.y, 0.0, 1.0),
                              vec2(uBrushing.x * gd.x + uBrushing.y * gd.y, -uBrushing.y * gd.x + uBrushing.x * gd.y));
#endif
#if defined(MDF_FILTERED) && MDF_VARIANT == MDF_VARIANT_GLTF_ANISO
#ifndef MDF_HAS_GLTF_MAP
  gGltfTexel = gltfAnisotropyFromLobe();
#endif
  gGltfTexel = widenedGltf(gGltfTexel, cov);
#endif

  vec3 V = normalize(uCameraPosition - vPosition);
  vec3 v = vec3(dot(V, tm), dot(V, bm), dot(V, n));
  vec3 color = vec3(0.0);
#ifdef MDF_DEBUG_OUTPUTS
  outColor = vec4(0.0, 0.0, 0.0, 1.0);
#ifdef MDF_FILTERED
  // In the material frame before the turn, as mdf::filteredSpecularBrdf takes them.
  outNormal = vec4(ntMaterial, 0.0);
  outView = vec4(dot(V, tmMaterial), dot(V, bmMaterial), dot(V, n), 0.0);
#else
  outNormal = vec4(nt, 0.0);
  outView = vec4(v, 0.0);
#endif
  outLight = vec4(0.0);
#endif
#if MDF_NUM_LIGHTS > 0
  for (int k = 0; k < MDF_NUM_LIGHTS; ++k) {
    vec3 L = uLightPosition[k].xyz;
    vec3 radiance = uLightRadiance[k];
    if (uLightPosition[k].w != 0.0) {
      L -= vPosition;
      radiance /= dot(L, L);
    }
    L = normalize(L);
    vec3 l = vec3(dot(L, tm), dot(L, bm), dot(L, n));
    float d;
    vec3 f = specularBrdf(tilt, l, v, d);
    color += f * radiance * max(dot(nt, l), 0.0);
#ifdef MDF_DEBUG_OUTPUTS
    if (k == 0) {
      outNormal.w = d;
#ifdef MDF_FILTERED
      outLight = vec4(dot(L, tmMaterial), dot(L, bmMaterial), dot(L, n), 1.0);
#else
      outLight = vec4(l, 1.0);
#endif
      outColor = vec4(f, 1.0);
    }
#endif
  }
#endif
#ifdef MDF_HAS_ENVIRONMENT
  color += environmentLighting(tilt, v, tm, bm, n);
#endif
#ifndef MDF_DEBUG_OUTPUTS
  outColor = vec4(color, 1.0);
#endif
}
