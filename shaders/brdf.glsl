// The specular BRDF of a per-pixel technique (mdf::specularBrdf, brdf.h): the MDF of the
// technique (analytic, or from a LUT with lut.glsl) in Ashikhmin-Shirley's BRDF, or in
// glTF's F · V · D for gltf-aniso (MATH.md sections 2, 11). What preview.frag shades with
// and what a shader include (render/shader_include.h) holds.
//
// From the assembler: MDF_VARIANT, MDF_VARIANT_FUNCTION (the variant's function of
// mdf.glsl), and with a LUT MDF_HAS_LUT (MDF_LUT_WARP for content warp).

uniform vec3 uF0;  // linear RGB reflectance at normal incidence

#ifdef MDF_FILTERED
// The mips of the map's LEAN moments (MATH.md sections 10.5, 16), the OpenGL convention,
// with the normal map's tiling: (E[sx], E[sy], E[sx²], E[sy²]) and E[sx sy].
uniform sampler2D uMoments;
uniform sampler2D uMomentsXy;

// The footprint of the map's coordinates st (mdf::footprintFromMoments; t = -v, as the
// normal map is read): the GL's filtering averages the moments over it; its mean slope
// gives nt, E[s sᵀ] - E[s] E[s]ᵀ the covariance cov (xx, yy, xy), both turned by
// brushing = (cos, sin) into the material frame (s_m = R s, C_m = R C Rᵀ).
void filteredFootprint(vec2 st, vec2 brushing, out vec3 nt, out vec3 cov) {
  vec4 mo = texture(uMoments, vec2(st.x, -st.y));
  float mxy = texture(uMomentsXy, vec2(st.x, -st.y)).r;
  vec3 mt = normalize(vec3(mo.xy, 1.0));
  vec3 cf = vec3(max(mo.z - mo.x * mo.x, 0.0), max(mo.w - mo.y * mo.y, 0.0), 0.0);
  cf.z = clamp(mxy - mo.x * mo.y, -sqrt(cf.x * cf.y), sqrt(cf.x * cf.y));
  // Magnified (λ < 0): the GL's bilinear mix of level 0 adds the spread between the texels
  // it mixes, which a footprint smaller than a texel does not cover: scaled by the
  // footprint's area against a texel's, 4^λ (MATH.md section 16).
  // λ is the GL's isotropic level (the longer axis), not textureQueryLod's, which an
  // anisotropic filter lowers.
  vec2 texels = vec2(textureSize(uMoments, 0));
  vec2 fx = dFdx(st) * texels, fy = dFdy(st) * texels;
  float footprint2 = max(dot(fx, fx), dot(fy, fy));  // 4^λ
  if (footprint2 < 1.0) cf *= footprint2;
  nt = vec3(brushing.x * mt.x + brushing.y * mt.y, -brushing.y * mt.x + brushing.x * mt.y, mt.z);
  cov = congruence(vec4(brushing.x, brushing.y, -brushing.y, brushing.x), cf);
}
#endif

// The MDF the technique shades with.
float shadingMdf(Tilt tilt, vec3 h) {
#if defined(MDF_HAS_LUT) && !defined(MDF_LUT_WARP)
  // content mdf: the table holds D̃(q; Δ) of MDF_VARIANT.
  if (h.z < 0.0) return 0.0;
  return lookupLut(h.xy, tilt.delta);
#elif defined(MDF_HAS_LUT)
  // content warp: T^-1(q; Δ) and the Jacobian factor; D evaluated at the preimage.
  if (h.z < 0.0) return 0.0;
  vec3 w = lookupLut(h.xy, tilt.delta);
  float d = exp(logAnisoMdf(w.x, w.y, diskZ(w.xy)));
  return MDF_VARIANT == MDF_VARIANT_MDF_JACOBIAN ? d * w.z : d;
#else
  return MDF_VARIANT_FUNCTION(tilt, h);
#endif
}

// mdf::specularBrdf (brdf.h); d receives the MDF value (0 where the BRDF is 0).
vec3 specularBrdf(Tilt tilt, vec3 l, vec3 v, out float d) {
  d = 0.0;
  vec3 n = tiltNormal(tilt);
  float nl = dot(n, l);
  float nv = dot(n, v);
#if MDF_VARIANT == MDF_VARIANT_GLTF_ANISO
  // The extension's sample implementation: 0 only below ñ's horizon of l, ñ·v and ñ·h
  // clamped at 0 (mdf::gltfAnisoBrdf, MATH.md section 11).
  if (!(nl > 0.0)) return vec3(0.0);
#else
  if (!(nl > 0.0) || !(nv > 0.0)) return vec3(0.0);
#endif
  vec3 sum = l + v;
  float len = length(sum);
  if (!(len > 0.0)) return vec3(0.0);
  vec3 h = sum / len;
  float hk = dot(h, l);
  if (!(hk > 0.0)) return vec3(0.0);
#if MDF_VARIANT == MDF_VARIANT_GLTF_ANISO
  // glTF's F · V · D (mdf::gltfAnisoBrdf).
  d = gltfBrdfD(tilt, h);
  return schlickFresnel(uF0, hk) * (d * gltfVisibility(tilt, l, v));
#else
  d = shadingMdf(tilt, h);
  return schlickFresnel(uF0, hk) * (d / (4.0 * hk * max(nl, nv)));
#endif
}

#if defined(MDF_FILTERED) && defined(MDF_SHADER_INCLUDE)
// The filtered f_s (mdf::filteredSpecularBrdf, MATH.md section 16) at the normal map's
// coordinates st (uv times its tiling) and unit l, v in the material's tangent frame:
// the lobe widened by the footprint's slope covariance, read from uMoments and
// uMomentsXy. n receives the footprint's normal ñ in the same frame: a light adds
// f * radiance * max(dot(n, l), 0).
vec3 mdfbakeSpecularFiltered(vec2 st, vec3 l, vec3 v, out vec3 n) {
  vec3 cov;
  filteredFootprint(st, kMdfbakeBrushing, n, cov);
  float d;
#if MDF_VARIANT == MDF_VARIANT_GLTF_ANISO
  uLobe = uBaseLobe;
  uLogNorm = uBaseLogNorm;
  gGltfTexel = widenedGltf(gltfAnisotropyFromLobe(), cov);
  return specularBrdf(tiltFromNormal(n), l, v, d);
#else
  // The widened lobe's frame: the material frame turned by ψ about z.
  vec2 cs = filteredLobe(tiltFromNormal(n), cov);
  mat2 turn = mat2(cs.x, -cs.y, cs.y, cs.x);
  return specularBrdf(tiltFromNormal(vec3(turn * n.xy, n.z)), vec3(turn * l.xy, l.z),
                      vec3(turn * v.xy, v.z), d);
#endif
}
#endif

// f_s for a unit shading normal n and unit l, v (towards the light and the eye), all in
// the material's tangent frame (x along e_x, z the surface normal); 0 below n's horizon
// (gltf-aniso: below n's horizon of l).
vec3 mdfbakeSpecular(vec3 n, vec3 l, vec3 v) {
  float d;
  return specularBrdf(tiltFromNormal(n), l, v, d);
}
