// The specular BRDF of a per-pixel technique (mdf::specularBrdf, brdf.h): the MDF of the
// technique (analytic, or from a LUT with lut.glsl) in Ashikhmin-Shirley's BRDF, or in
// glTF's F · V · D for gltf-aniso (MATH.md sections 2, 11). What preview.frag shades with
// and what a shader include (render/shader_include.h) holds.
//
// From the assembler: MDF_VARIANT, MDF_VARIANT_FUNCTION (the variant's function of
// mdf.glsl), and with a LUT MDF_HAS_LUT (MDF_LUT_WARP for content warp).

uniform vec3 uF0;  // linear RGB reflectance at normal incidence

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

// f_s for a unit shading normal n and unit l, v (towards the light and the eye), all in
// the material's tangent frame (x along e_x, z the surface normal); 0 below n's horizon
// (gltf-aniso: below n's horizon of l).
vec3 mdfbakeSpecular(vec3 n, vec3 l, vec3 v) {
  float d;
  return specularBrdf(tiltFromNormal(n), l, v, d);
}
