// Lookup in a table of `mdfbake lut` (layout v1, docs/lut-format.md), exactly as
// mdf::lookupLut (lut.h) does it: bilinear inside each of the four tiles around Δ (texel
// centres clamped to the tile), then bilinear across the tiles. The filtering is done
// here with texelFetch, not by the sampler: llvmpipe's hardware-style bilinear weights
// have 8 bits, 4e-3 of a texel step, too coarse for the 1e-3 the tests ask.
//
// Needs MDF_LUT_M (tiles per side), MDF_LUT_N (texels per tile side) and MDF_LUT_TYPE
// (float for content mdf, vec3 for content warp) from the assembler.

uniform sampler2D uLut;

// mdf::inverseConcentric (disk.h)
vec2 inverseConcentric(vec2 p) {
  float r = length(p);
  if (r == 0.0) return vec2(0.0);
  if (abs(p.x) >= abs(p.y)) {
    float a = p.x < 0.0 ? -r : r;
    return vec2(a, a * (4.0 / kPi) * atan(p.y / p.x));
  }
  float b = p.y < 0.0 ? -r : r;
  return vec2(b * (4.0 / kPi) * atan(p.x / p.y), b);
}

MDF_LUT_TYPE lutTexel(int x, int y) {
#if MDF_LUT_CHANNELS == 1
  return texelFetch(uLut, ivec2(x, y), 0).r;
#else
  return texelFetch(uLut, ivec2(x, y), 0).rgb;
#endif
}

// mdf::tileBilinear (lut.cpp)
MDF_LUT_TYPE tileBilinear(int i, int j, float fx, float fy) {
  const int N = MDF_LUT_N;
  float x = clamp(fx - 0.5, 0.0, float(N - 1));
  float y = clamp(fy - 0.5, 0.0, float(N - 1));
  int x0 = min(int(x), N - 1), y0 = min(int(y), N - 1);
  int x1 = min(x0 + 1, N - 1), y1 = min(y0 + 1, N - 1);
  float wx = x - float(x0), wy = y - float(y0);
  int ox = i * N, oy = j * N;
  MDF_LUT_TYPE v00 = lutTexel(ox + x0, oy + y0), v10 = lutTexel(ox + x1, oy + y0);
  MDF_LUT_TYPE v01 = lutTexel(ox + x0, oy + y1), v11 = lutTexel(ox + x1, oy + y1);
  return (v00 * (1.0 - wx) + v10 * wx) * (1.0 - wy) + (v01 * (1.0 - wx) + v11 * wx) * wy;
}

// mdf::lookupLut (lut.cpp), all channels at once.
MDF_LUT_TYPE lookupLut(vec2 q, vec2 delta) {
  const int M = MDF_LUT_M, N = MDF_LUT_N;
  vec2 sq = inverseConcentric(q);
  float fx = (sq.x + 1.0) * 0.5 * float(N), fy = (1.0 - sq.y) * 0.5 * float(N);
  vec2 sd = inverseConcentric(delta);
  float dx = clamp((sd.x + 1.0) * 0.5 * float(M) - 0.5, 0.0, float(M - 1));
  float dy = clamp((1.0 - sd.y) * 0.5 * float(M) - 0.5, 0.0, float(M - 1));
  int i0 = min(int(dx), M - 1), j0 = min(int(dy), M - 1);
  int i1 = min(i0 + 1, M - 1), j1 = min(j0 + 1, M - 1);
  float wx = dx - float(i0), wy = dy - float(j0);
  MDF_LUT_TYPE a = tileBilinear(i0, j0, fx, fy);
  MDF_LUT_TYPE b = M > 1 ? tileBilinear(i1, j0, fx, fy) : a;
  MDF_LUT_TYPE c = M > 1 ? tileBilinear(i0, j1, fx, fy) : a;
  MDF_LUT_TYPE d = M > 1 ? tileBilinear(i1, j1, fx, fy) : a;
  return (a * (1.0 - wx) + b * wx) * (1.0 - wy) + (c * (1.0 - wx) + d * wx) * wy;
}
