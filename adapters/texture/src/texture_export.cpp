// KTX2 levels of normals and scalar maps (BC4/BC5 through libsquish).
#include "texture/texture_export.h"

#include <squish.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Imath/half.h>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace render {

namespace {

// x in [-1, 1] to an n-bit unorm of (x + 1) / 2, rounded to nearest.
template <class T>
T unormSigned(float x, float scale) {
  const float v = std::clamp(0.5f * (x + 1), 0.0f, 1.0f);
  return T(std::lround(v * scale));
}
template <class T>
T unorm(float x, float scale) {
  const float v = std::isnan(x) ? 0.0f : std::clamp(x, 0.0f, 1.0f);
  return T(std::lround(v * scale));
}

void put16(uint8_t* p, uint16_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
}

// A BC4 block's palette (DXGI BC4_UNORM, in units of 1/255, interpolated as a GPU does,
// without rounding): 8 values when a0 > a1, else 6 and the two ends 0 and 255.
void bc4Palette(int a0, int a1, float p[8]) {
  p[0] = float(a0);
  p[1] = float(a1);
  if (a0 > a1) {
    for (int i = 2; i < 8; ++i) p[i] = (float(8 - i) * float(a0) + float(i - 1) * float(a1)) / 7;
  } else {
    for (int i = 2; i < 6; ++i) p[i] = (float(6 - i) * float(a0) + float(i - 1) * float(a1)) / 5;
    p[6] = 0;
    p[7] = 255;
  }
}

// The nearest palette entry of each target (n of them; targets in [0, 255]) and the sum
// of the squared errors.
float bc4Fit(int a0, int a1, const float* v, int n, uint8_t* index) {
  float p[8];
  bc4Palette(a0, a1, p);
  float err = 0;
  for (int k = 0; k < n; ++k) {
    int best = 0;
    float e = (v[k] - p[0]) * (v[k] - p[0]);
    for (int i = 1; i < 8; ++i) {
      const float d = (v[k] - p[i]) * (v[k] - p[i]);
      if (d < e) {
        e = d;
        best = i;
      }
    }
    index[k] = uint8_t(best);
    err += e;
  }
  return err;
}

// squish's BC4 fit takes the block's extremes as the ends. Where that leaves an error
// above two 8-bit steps per texel, RMS (a block across a scratch's wall: values in
// clusters), the ends are refitted by least squares to the float targets, the indices
// chosen again, twice, and the better block kept. `at` holds the texels' positions in the
// block (k-th target at texel at[k]).
void refineBc4(uint8_t* block, const float* v, const int* at, int n) {
  uint8_t index[16];
  float bestErr = bc4Fit(block[0], block[1], v, n, index);
  if (bestErr <= 4.0f * float(n)) return;
  int b0 = block[0], b1 = block[1];
  bool improved = false;
  if (b0 <= b1) {  // squish chose the 6-value mode; start the 8-value fit from the extremes
    b0 = int(std::lround(*std::max_element(v, v + n)));
    b1 = int(std::lround(*std::min_element(v, v + n)));
  }
  for (int iteration = 0; iteration < 2 && b0 > b1; ++iteration) {
    bc4Fit(b0, b1, v, n, index);
    // v ≈ a0 (1 - t) + a1 t, t = 0 (index 0), 1 (index 1), (i - 1) / 7 (index i >= 2).
    double A = 0, B = 0, C = 0, D = 0, E = 0;
    for (int k = 0; k < n; ++k) {
      const double t = index[k] == 0 ? 0.0 : index[k] == 1 ? 1.0 : double(index[k] - 1) / 7;
      A += (1 - t) * (1 - t);
      B += (1 - t) * t;
      C += t * t;
      D += (1 - t) * v[k];
      E += t * v[k];
    }
    const double det = A * C - B * B;
    if (!(std::abs(det) > 1e-9)) break;
    const double a0 = (D * C - B * E) / det, a1 = (A * E - B * D) / det;
    const int f0 = int(std::floor(a0)), f1 = int(std::floor(a1));
    for (int c0 = f0; c0 <= f0 + 1; ++c0)
      for (int c1 = f1; c1 <= f1 + 1; ++c1) {
        const int hi = std::clamp(std::max(c0, c1), 0, 255),
                  lo = std::clamp(std::min(c0, c1), 0, 255);
        if (hi <= lo) continue;
        uint8_t idx[16];
        const float e = bc4Fit(hi, lo, v, n, idx);
        if (e < bestErr) {
          bestErr = e;
          b0 = hi;
          b1 = lo;
          improved = true;
        }
      }
  }
  if (!improved) return;
  bc4Fit(b0, b1, v, n, index);
  uint64_t bits = 0;
  for (int k = 0; k < n; ++k) bits |= uint64_t(index[k]) << (3 * at[k]);
  block[0] = uint8_t(b0);
  block[1] = uint8_t(b1);
  for (int i = 0; i < 6; ++i) block[2 + i] = uint8_t(bits >> (8 * i));
}

// BC4 (one channel) or BC5 (two): squish compresses each block's 8-bit values (it reads
// R, and G, of RGBA texels), refineBc4 refits the channels it fits badly against the
// float values; a block whose channels are each constant (a flat stretch of the map) is
// written directly, exactly. Block rows in parallel (TBB), one block per squish call:
// Debian's libsquish parallelises CompressImage with OpenMP, which would nest its thread
// team in ours. fetch(x, y, v) sets the channels' values in [0, 255].
template <class Fetch>
std::vector<uint8_t> compressBlocks(int width, int height, int flags, const Fetch& fetch) {
  const int blocksX = (width + 3) / 4, blocksY = (height + 3) / 4;
  const int channels = (flags & squish::kBc5) ? 2 : 1;
  const size_t blockBytes = 8 * size_t(channels);
  std::vector<uint8_t> out(size_t(blocksX) * size_t(blocksY) * blockBytes);
  tbb::parallel_for(tbb::blocked_range<int>(0, blocksY, 4), [&](const tbb::blocked_range<int>& r) {
    std::vector<float> values(size_t(width) * 4 * 2);
    for (int by = r.begin(); by != r.end(); ++by) {
      const int rows = std::min(4, height - 4 * by);
      for (int y = 0; y < rows; ++y)
        for (int x = 0; x < width; ++x) {
          float* v = &values[2 * (size_t(y) * size_t(width) + size_t(x))];
          v[1] = 0;
          fetch(x, 4 * by + y, v);
        }
      uint8_t* row = out.data() + size_t(by) * size_t(blocksX) * blockBytes;
      for (int bx = 0; bx < blocksX; ++bx) {
        uint8_t rgba[64] = {};
        float v[2][16];
        int at[16], n = 0, mask = 0;
        for (int y = 0; y < rows; ++y)
          for (int x = 4 * bx; x < std::min(4 * bx + 4, width); ++x) {
            const float* t = &values[2 * (size_t(y) * size_t(width) + size_t(x))];
            const int k = 4 * y + (x - 4 * bx);
            for (int c = 0; c < 2; ++c) {
              v[c][n] = t[c];
              rgba[4 * k + c] = uint8_t(std::lround(t[c]));
            }
            rgba[4 * k + 3] = 255;
            mask |= 1 << k;
            at[n++] = k;
          }
        uint8_t* block = row + size_t(bx) * blockBytes;
        bool constant = true;
        for (int c = 0; c < channels; ++c)
          for (int k = 1; k < n; ++k) constant &= rgba[4 * at[k] + c] == rgba[4 * at[0] + c];
        if (constant) {  // a0 = a1 = the value: every index 0 decodes to it exactly
          for (int c = 0; c < channels; ++c) block[8 * c] = block[8 * c + 1] = rgba[4 * at[0] + c];
          continue;
        }
        squish::CompressMasked(rgba, mask, block, flags);
        for (int c = 0; c < channels; ++c) refineBc4(block + 8 * size_t(c), v[c], at, n);
      }
    }
  });
  return out;
}

}  // namespace

ktx2::Format ktx2Format(NormalEncoding e) {
  switch (e) {
    case NormalEncoding::Rg8:
      return ktx2::Format::R8G8Unorm;
    case NormalEncoding::Rg16:
      return ktx2::Format::R16G16Unorm;
    case NormalEncoding::Rgba16f:
      return ktx2::Format::R16G16B16A16Sfloat;
    case NormalEncoding::Bc5:
      return ktx2::Format::Bc5UnormBlock;
  }
  throw std::invalid_argument("unknown normal encoding");
}

ktx2::Format ktx2Format(ScalarEncoding e) {
  switch (e) {
    case ScalarEncoding::R8:
      return ktx2::Format::R8Unorm;
    case ScalarEncoding::R16:
      return ktx2::Format::R16Unorm;
    case ScalarEncoding::Bc4:
      return ktx2::Format::Bc4UnormBlock;
  }
  throw std::invalid_argument("unknown scalar encoding");
}

std::vector<uint8_t> encodeNormals(const ImageView& im, NormalEncoding e, bool directXGreen) {
  checkImageView(im, "encodeNormals");
  if (im.channels < 3) throw std::invalid_argument("encodeNormals: normals need 3 channels");
  const size_t texels = size_t(im.width) * size_t(im.height), c = size_t(im.channels);
  const float g = directXGreen ? -1.0f : 1.0f;
  auto at = [&](size_t t) { return im.pixels + t * c; };
  std::vector<uint8_t> out;
  switch (e) {
    case NormalEncoding::Rg8:
      out.resize(2 * texels);
      tbb::parallel_for(tbb::blocked_range<size_t>(0, texels, 1 << 14), [&](const auto& r) {
        for (size_t t = r.begin(); t != r.end(); ++t) {
          out[2 * t] = unormSigned<uint8_t>(at(t)[0], 255);
          out[2 * t + 1] = unormSigned<uint8_t>(g * at(t)[1], 255);
        }
      });
      break;
    case NormalEncoding::Rg16:
      out.resize(4 * texels);
      tbb::parallel_for(tbb::blocked_range<size_t>(0, texels, 1 << 14), [&](const auto& r) {
        for (size_t t = r.begin(); t != r.end(); ++t) {
          put16(&out[4 * t], unormSigned<uint16_t>(at(t)[0], 65535));
          put16(&out[4 * t + 2], unormSigned<uint16_t>(g * at(t)[1], 65535));
        }
      });
      break;
    case NormalEncoding::Rgba16f:
      out.resize(8 * texels);
      tbb::parallel_for(tbb::blocked_range<size_t>(0, texels, 1 << 14), [&](const auto& r) {
        for (size_t t = r.begin(); t != r.end(); ++t) {
          const float v[4] = {at(t)[0], g * at(t)[1], at(t)[2], 1.0f};
          for (size_t k = 0; k < 4; ++k) put16(&out[8 * t + 2 * k], Imath::half(v[k]).bits());
        }
      });
      break;
    case NormalEncoding::Bc5:
      out = compressBlocks(im.width, im.height, squish::kBc5, [&](int x, int y, float* v) {
        const float* n = at(size_t(y) * size_t(im.width) + size_t(x));
        v[0] = 255 * std::clamp(0.5f * (n[0] + 1), 0.0f, 1.0f);
        v[1] = 255 * std::clamp(0.5f * (g * n[1] + 1), 0.0f, 1.0f);
      });
      break;
  }
  return out;
}

std::vector<uint8_t> encodeScalar(const ImageView& im, int channel, ScalarEncoding e) {
  checkImageView(im, "encodeScalar");
  if (channel < 0 || channel >= im.channels)
    throw std::invalid_argument("encodeScalar: channel " + std::to_string(channel) +
                                " of an image of " + std::to_string(im.channels));
  const size_t texels = size_t(im.width) * size_t(im.height), c = size_t(im.channels);
  auto at = [&](size_t t) { return im.pixels[t * c + size_t(channel)]; };
  std::vector<uint8_t> out;
  switch (e) {
    case ScalarEncoding::R8:
      out.resize(texels);
      for (size_t t = 0; t < texels; ++t) out[t] = unorm<uint8_t>(at(t), 255);
      break;
    case ScalarEncoding::R16:
      out.resize(2 * texels);
      for (size_t t = 0; t < texels; ++t) put16(&out[2 * t], unorm<uint16_t>(at(t), 65535));
      break;
    case ScalarEncoding::Bc4:
      out = compressBlocks(im.width, im.height, squish::kBc4, [&](int x, int y, float* v) {
        const float a = at(size_t(y) * size_t(im.width) + size_t(x));
        v[0] = 255 * (std::isnan(a) ? 0.0f : std::clamp(a, 0.0f, 1.0f));
      });
      break;
  }
  return out;
}

ktx2::Texture normalTexture(const MipChainView& levels, NormalEncoding e,
                            const ktx2::KeyValues& keyValues, bool directXGreen) {
  checkMipChain(levels, "normalTexture");
  ktx2::Texture t;
  t.format = ktx2Format(e);
  t.width = levels[0].width;
  t.height = levels[0].height;
  t.keyValues = keyValues;
  for (const ImageView& l : levels) t.levels.push_back(encodeNormals(l, e, directXGreen));
  return t;
}

ktx2::Texture scalarTexture(const MipChainView& levels, int channel, ScalarEncoding e,
                            const ktx2::KeyValues& keyValues) {
  checkMipChain(levels, "scalarTexture");
  ktx2::Texture t;
  t.format = ktx2Format(e);
  t.width = levels[0].width;
  t.height = levels[0].height;
  t.keyValues = keyValues;
  for (const ImageView& l : levels) t.levels.push_back(encodeScalar(l, channel, e));
  return t;
}

}  // namespace render
