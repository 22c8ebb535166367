// The AVX2 kernel of deformedMdfBatch() (batch.h): the formulas of variants.h, aniso.h and
// warp.h, lane by lane, 8 floats or 4 doubles at a time, with SLEEF's vector log and exp
// (1.0 ulp) in place of libm's.
//
// Built with -mavx2 -mfma -ffp-contract=off: every operation other than the log and the
// exp rounds as the scalar code does (same operations in the same order, no fused
// multiply-add), so that the batch differs from deformedMdf() by the log and the exp only.
// A branch of the scalar code becomes a select between lanes; the cases that the scalar
// code sends out of line (q within a few ulps of Δ, a t past the rim for mdf-jacobian's
// factor, frame's horizontal normal) are flagged and left to the scalar path.
//
// It includes no libmdf header (batch_kernel.h says why). GCC's vector extensions carry
// the arithmetic and the selects; intrinsics only the square root, the gathers and the
// movemask.
#include <immintrin.h>
#include <sleef.h>

#include <algorithm>
#include <cstdint>

#include "batch_kernel.h"

namespace mdf::detail {
namespace {

// The operations of one AVX2 register of T, as a GCC vector V (lanes) and its mask M: one
// register a step, since GCC 12 lowers wider vectors through spills and 128-bit moves.
template <class T>
struct Simd;
template <>
struct Simd<float> {
  typedef float V __attribute__((vector_size(32)));
  typedef int32_t M __attribute__((vector_size(32)));
  static constexpr int kLanes = 8;
  static V log(V x) { return V(Sleef_logf8_u10avx2(__m256(x))); }
  static V exp(V x) { return V(Sleef_expf8_u10avx2(__m256(x))); }
  static V sqrt(V x) { return V(_mm256_sqrt_ps(__m256(x))); }
  static uint64_t bits(M m) { return uint64_t(_mm256_movemask_ps(__m256(m))); }  // lane k: bit k
  // x[0], x[stride], ..., x[7·stride] (the masked form: the plain one's undefined source
  // trips -Wmaybe-uninitialized in GCC 12's header).
  static V gather(const float* x, int stride) {
    const __m256i idx =
        _mm256_mullo_epi32(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), _mm256_set1_epi32(stride));
    const __m256 all = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
    return V(_mm256_mask_i32gather_ps(_mm256_setzero_ps(), x, idx, all, 4));
  }
};
template <>
struct Simd<double> {
  typedef double V __attribute__((vector_size(32)));
  typedef int64_t M __attribute__((vector_size(32)));
  static constexpr int kLanes = 4;
  static V log(V x) { return V(Sleef_logd4_u10avx2(__m256d(x))); }
  static V exp(V x) { return V(Sleef_expd4_u10avx2(__m256d(x))); }
  static V sqrt(V x) { return V(_mm256_sqrt_pd(__m256d(x))); }
  static uint64_t bits(M m) { return uint64_t(_mm256_movemask_pd(__m256d(m))); }
  static V gather(const double* x, int stride) {
    const __m128i idx = _mm_mullo_epi32(_mm_setr_epi32(0, 1, 2, 3), _mm_set1_epi32(stride));
    const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
    return V(_mm256_mask_i32gather_pd(_mm256_setzero_pd(), x, idx, all, 8));
  }
};

// The lanes of one step: the inputs of up to kLanes evaluations, the last one repeated
// into the lanes past n, so that a lane's value never depends on its position.
template <class T>
struct Lanes {
  using V = typename Simd<T>::V;
  V hx, hy, hz;     // h
  V dx, dy, c, nz;  // the tilt
};

template <class T>
[[gnu::always_inline]] inline Lanes<T> load(const BatchKernelArgs<T>& a, size_t first) {
  using S = Simd<T>;
  Lanes<T> l;
  if (first + S::kLanes <= a.n) {  // a whole step: gathers (vector inserts would stall)
    const T* h = a.h + 3 * first;
    l.hx = S::gather(h, 3), l.hy = S::gather(h + 1, 3), l.hz = S::gather(h + 2, 3);
    const T* t = a.tilt + a.tiltStride * first;
    if (a.tiltStride == 0) {
      using V = typename S::V;
      l.dx = V{} + t[0], l.dy = V{} + t[1], l.c = V{} + t[2], l.nz = V{} + t[3];
    } else {
      l.dx = S::gather(t, 4), l.dy = S::gather(t + 1, 4);
      l.c = S::gather(t + 2, 4), l.nz = S::gather(t + 3, 4);
    }
    return l;
  }
  for (int k = 0; k < Simd<T>::kLanes; ++k) {
    const size_t i = std::min(first + size_t(k), a.n - 1);
    const T* h = a.h + 3 * i;
    const T* t = a.tilt + a.tiltStride * i;
    l.hx[k] = h[0], l.hy[k] = h[1], l.hz[k] = h[2];
    l.dx[k] = t[0], l.dy[k] = t[1], l.c[k] = t[2], l.nz[k] = t[3];
  }
  return l;
}

// The kernel, each variant in three parts around its one log and its one exp: pre()
// returns the argument of the log, mid() that of the exp from the log, post() the value
// from the exp, each keeping what the next needs in the variant's St. The driver runs
// each part over all the steps of a chunk, so that the steps are independent work for
// the core, where one pass would leave it idle on each step's chain (a division, the log
// and the exp in series, every vector register spilled around each call).
template <class T>
struct Kernel {
  using S = Simd<T>;
  using V = typename S::V;
  using M = typename S::M;

  const BatchKernelArgs<T>& a;
  V zero = V{} + T(0), one = V{} + T(1), half = V{} + T(0.5);

  static V sel(M m, V x, V y) { return m ? x : y; }
  // x where `use`, 1 elsewhere: the log's argument in a lane that is masked out later
  // (else a log of a negative number, of 0 or of a NaN).
  V logArg(M use, V x) const { return sel(use, x, one); }

  // anisoMdf(lobe, h): logAnisoMdf with logDiskZ, 0 for h.z < 0.
  struct Aniso {
    struct St {
      V e, u, w, z, weight;
      M small;
    };
    [[gnu::always_inline]] static V preAt(const Kernel& k, V x, V y, V z, St& st) {
      const V x2 = x * x, y2 = y * y;
      st.weight = k.a.ex * x2 + k.a.ey * y2;
      st.u = x2 + y2;
      st.e = st.weight / st.u;
      st.small = st.u < k.half;
      st.w = k.one - st.u;
      st.z = z;
      return k.logArg(st.small | (z > k.zero), sel(st.small, st.w, z));
    }
    [[gnu::always_inline]] static V pre(const Kernel& k, const Lanes<T>& l, St& st, M&) {
      return preAt(k, l.hx, l.hy, l.hz, st);
    }
    [[gnu::always_inline]] static V mid(const Kernel& k, const St& st, V lg) {
      const V logZ = sel(st.small, k.half * (lg + ((k.one - st.w) - st.u)), lg);
      return k.a.logNorm + st.e * logZ;
    }
    [[gnu::always_inline]] static V post(const Kernel& k, const St& st, V d) {
      return sel(st.z < k.zero, k.zero,
                 sel(st.weight == k.zero, k.a.norm + k.zero, sel(st.z <= k.zero, k.zero, d)));
    }
  };

  // aniso in the frame (t', b', ñ) of ShadingFrame::fromTilt; len2 = 0 is rare.
  struct Frame : Aniso {
    [[gnu::always_inline]] static V pre(const Kernel& k, const Lanes<T>& l, typename Aniso::St& st,
                                        M& rare) {
      const V len2 = l.dy * l.dy + l.c;
      rare |= ~(len2 > k.zero);
      const V root = S::sqrt(len2);
      const V tx = len2 / root, ty = (-l.dx * l.dy) / root, tz = (-l.dx * l.nz) / root;
      const V bx = l.dy * tz - ty * l.nz, by = l.nz * tx - tz * l.dx, bz = l.dx * ty - tx * l.dy;
      const V x = l.hx * tx + l.hy * ty + l.hz * tz;
      const V y = l.hx * bx + l.hy * by + l.hz * bz;
      const V z = l.hx * l.dx + l.hy * l.dy + l.hz * l.nz;
      return Aniso::preAt(k, x, y, z, st);
    }
  };

  // detail::nmapMdf.
  struct Nmap {
    struct St {
      V e, sin2, w, hn;
      M fromSin;
    };
    [[gnu::always_inline]] static V pre(const Kernel& k, const Lanes<T>& l, St& st, M&) {
      const auto& a = k.a;
      st.hn = l.hx * l.dx + l.hy * l.dy + l.hz * l.nz;
      const V u = l.hx * l.hx + l.hy * l.hy;
      const V weight = a.ex * l.hx * l.hx + a.ey * l.hy * l.hy;
      st.e = sel(u > k.zero, weight / u, k.zero + T(0.5) * (a.ex + a.ey));
      // s = h × ñ, as glm::cross(h, n).
      const V sx = l.hy * l.nz - l.dy * l.hz;
      const V sy = l.hz * l.dx - l.nz * l.hx;
      const V sz = l.hx * l.dy - l.dx * l.hy;
      st.sin2 = sx * sx + sy * sy + sz * sz;
      st.w = k.one - st.sin2;
      st.fromSin = (st.hn > k.half) & (st.w > k.zero);
      return k.logArg(st.fromSin | (st.hn > k.zero), sel(st.fromSin, st.w, st.hn));
    }
    [[gnu::always_inline]] static V mid(const Kernel& k, const St& st, V lg) {
      const V logCos = sel(st.fromSin, k.half * (lg + ((k.one - st.w) - st.sin2)), lg);
      return k.a.logNorm + st.e * logCos;
    }
    [[gnu::always_inline]] static V post(const Kernel& k, const St& st, V d) {
      return sel(st.hn <= k.zero, k.zero, sel(st.e == k.zero, k.a.norm + k.zero, d));
    }
  };

  // radialPreimage + radialMdf, and radialJacobianFactor for mdf-jacobian.
  template <bool kJacobian>
  struct Radial {
    struct St {
      V weight, coef, w, hz, jacobian;
    };
    [[gnu::always_inline]] static V pre(const Kernel& k, const Lanes<T>& l, St& st, M& rare) {
      const auto& a = k.a;
      const V vx = l.hx - l.dx, vy = l.hy - l.dy;
      const V ell = vx * vx + vy * vy;
      rare |= (ell < a.tinyEll) & (l.hz >= k.zero);  // h.z < 0: 0, rare or not
      const V beta = l.dx * vx + l.dy * vy;
      const V rho = S::sqrt(beta * beta + l.c * ell);
      const M pos = beta > k.zero;
      const V tRaw = sel(pos, beta + rho, ell) / sel(pos, l.c, rho - beta);
      const V t = sel(tRaw > k.one, k.one, tRaw);
      const V px = l.hx - (k.one - t) * l.dx, py = l.hy - (k.one - t) * l.dy;
      st.w = (k.one - t) * (k.one + t);
      st.weight = a.ex * px * px + a.ey * py * py;
      st.coef = T(-0.5) / (st.w - k.one);
      st.hz = l.hz;
      if constexpr (kJacobian) {
        rare |= (tRaw > k.one) & (l.hz >= k.zero);
        const V onePlusT = k.one + tRaw;
        st.jacobian = T(2) * tRaw * S::sqrt(tRaw * (ell + l.c * tRaw) * onePlusT) /
                      (onePlusT * (ell + l.c * tRaw * tRaw));
      }
      return k.logArg(l.hz >= k.zero, st.w);
    }
    [[gnu::always_inline]] static V mid(const Kernel& k, const St& st, V lg) {
      const V lz = sel(st.w == k.one, k.zero - T(0.5), st.coef * lg);
      return sel(st.weight == k.zero, k.zero + k.a.logNorm, k.a.logNorm + st.weight * lz);
    }
    [[gnu::always_inline]] static V post(const Kernel& k, const St& st, V d) {
      if constexpr (kJacobian) d = d * st.jacobian;
      return sel(st.hz < k.zero, k.zero, d);
    }
  };

  // inverseMobiusWarpWithJacobian + detail::mobiusMdf.
  struct Mobius {
    struct St {
      V e, u, w, coef, factor, hz;
      M big;
    };
    [[gnu::always_inline]] static V pre(const Kernel& k, const Lanes<T>& l, St& st, M&) {
      const auto& a = k.a;
      const V vx = l.hx - l.dx, vy = l.hy - l.dy;
      const V denX = l.c - (l.dx * vx + l.dy * vy), denY = -(l.dx * vy - l.dy * vx);
      const V invK2 = k.one / (denX * denX + denY * denY);
      const V px = (vx * denX + vy * denY) * invK2, py = (vy * denX - vx * denY) * invK2;
      const V s2 = l.c * invK2;
      const V s = S::sqrt(s2);
      const V pzRaw = s * l.hz;
      const V pz = sel(pzRaw < k.one, pzRaw, k.one);
      st.factor = s2 * s;
      const V x2 = px * px, y2 = py * py;
      st.u = x2 + y2;
      st.e = (a.ex * x2 + a.ey * y2) / st.u;
      st.w = pz * pz;
      st.big = st.w >= k.half;
      st.coef = T(-0.5) / (st.w - k.one);
      st.hz = l.hz;
      return k.logArg(l.hz >= k.zero, sel(st.big, st.w, pz));
    }
    [[gnu::always_inline]] static V mid(const Kernel& k, const St& st, V lg) {
      const V lz = sel(st.w == k.one, k.zero - T(0.5), st.coef * lg);
      const V logZ = sel(st.big, st.u * lz, lg);
      return k.a.logNorm + st.e * logZ;
    }
    [[gnu::always_inline]] static V post(const Kernel& k, const St& st, V d) {
      return sel(st.hz < k.zero, k.zero, sel(st.e > k.zero, d, k.a.norm + k.zero) * st.factor);
    }
  };

  // The three parts of variant P over the chunk, with the log, expOrZero (aniso.h) and
  // the stores between them.
  template <class P>
  bool staged() const {
    constexpr size_t kSteps = (kBatchChunk + S::kLanes - 1) / S::kLanes;
    const size_t steps = (a.n + S::kLanes - 1) / S::kLanes;
    typename P::St st[kSteps];
    V val[kSteps];
    M rare[kSteps];
    for (size_t k = 0; k < steps; ++k) {
      rare[k] = M{} & 0;
      val[k] = P::pre(*this, load(a, k * S::kLanes), st[k], rare[k]);
    }
    for (size_t k = 0; k < steps; ++k) val[k] = S::log(val[k]);
    for (size_t k = 0; k < steps; ++k) val[k] = P::mid(*this, st[k], val[k]);
    // expOrZero: the lanes that give 0 take exp(0) instead of a large negative argument,
    // which keeps SLEEF's exp off its slow path.
    for (size_t k = 0; k < steps; ++k) {
      const M under = val[k] < a.zeroBelow;
      val[k] = sel(under, zero, S::exp(sel(under, zero, val[k])));
    }
    bool anyRare = false;
    for (size_t k = 0; k < steps; ++k) {
      const V d = P::post(*this, st[k], val[k]);
      const size_t first = k * S::kLanes, count = std::min(size_t(S::kLanes), a.n - first);
      if (count == S::kLanes)
        __builtin_memcpy(a.out + first, &d, sizeof d);
      else
        for (size_t i = 0; i < count; ++i) a.out[first + i] = d[i];
      const uint64_t bits = S::bits(rare[k]) & (~uint64_t(0) >> (64 - count));
      anyRare |= bits != 0;
      for (size_t i = 0; i < count; ++i) a.rare[first + i] = uint8_t((bits >> i) & 1);
    }
    return anyRare;
  }

  bool run() const {
    if (a.n == 0 || a.n > kBatchChunk) return false;  // batch.cpp never asks for these
    switch (a.variant) {
      case 0:
        return staged<Aniso>();
      case 1:
        return staged<Nmap>();
      case 2:
        return staged<Frame>();
      case 3:
        return staged<Radial<false>>();
      case 4:
        return staged<Radial<true>>();
      default:
        return staged<Mobius>();
    }
  }
};

}  // namespace

bool batchKernelAvx2(const BatchKernelArgs<float>& args) {
  return Kernel<float>{args}.run();
}
bool batchKernelAvx2(const BatchKernelArgs<double>& args) {
  return Kernel<double>{args}.run();
}

}  // namespace mdf::detail
