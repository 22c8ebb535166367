// fourier.h: the integration here, the transforms behind oiio_backend.h.
#include "oiio/fourier.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "oiio_backend.h"

namespace render {

std::vector<float> integrateNormals(int width, int height, const std::vector<float>& normals,
                                    double maxSlope) {
  const size_t texels = size_t(width) * size_t(height);
  if (width < 1 || height < 1 || normals.size() != 3 * texels)
    throw std::invalid_argument("integrateNormals: a size of at least 1 and 3 floats a texel");
  // The slopes along u and along the rows (tile units): dH/du = -n.x / n.z, and as the
  // rows run along -v, dH/drow = n.y / n.z.
  std::vector<float> p(texels), q(texels);
  for (size_t t = 0; t < texels; ++t) {
    const float* n = &normals[3 * t];
    // A normal in the plane (n.z = 0) has the limit's slope along its direction; a zero
    // normal, none.
    const double z = std::max(double(n[2]), 0.0);
    double sx = -double(n[0]), sy = double(n[1]);
    const double s = std::hypot(sx, sy);
    if (s > maxSlope * z) {
      const double k = s > 0 ? maxSlope / s : 0;
      sx *= k;
      sy *= k;
    } else if (z > 0) {
      sx /= z;
      sy /= z;
    }
    p[t] = float(sx);
    q[t] = float(sy);
  }
  const oiio::Backend& b = oiio::backend();
  const std::vector<float> fp = b.fft(p, width, height), fq = b.fft(q, width, height);
  // Ĥ = -i (ku P̂ + kv Q̂) / (2π (ku² + kv²)), k the signed frequency in cycles a tile; the
  // mean (k = 0) is free, a Nyquist frequency's derivative is undefined: both left out.
  std::vector<float> fh(2 * texels, 0.0f);
  for (int j = 0; j < height; ++j) {
    const int kv = j <= height / 2 ? j : j - height;
    const bool nyV = height % 2 == 0 && j == height / 2;
    for (int i = 0; i < width; ++i) {
      const int ku = i <= width / 2 ? i : i - width;
      const bool nyU = width % 2 == 0 && i == width / 2;
      const double u = nyU ? 0 : ku, v = nyV ? 0 : kv, d = u * u + v * v;
      if (d == 0) continue;
      const size_t t = size_t(j) * size_t(width) + size_t(i);
      const double re = u * fp[2 * t] + v * fq[2 * t], im = u * fp[2 * t + 1] + v * fq[2 * t + 1];
      const double scale = 1 / (2 * std::numbers::pi * d);
      fh[2 * t] = float(im * scale);  // -i (re + i im) = im - i re
      fh[2 * t + 1] = float(-re * scale);
    }
  }
  std::vector<float> heights = b.ifft(fh, width, height);
  const float top = *std::max_element(heights.begin(), heights.end());
  for (float& z : heights) z -= top;
  return heights;
}

}  // namespace render
