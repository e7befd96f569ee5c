#pragma once
// The implicit solve's vector work: the block-Jacobi preconditioner, and one conjugate-gradient
// iteration's updates and sums in one pass (cg_update). Vectors hold six components per particle,
// two triples (translation, rotation); the inverse blocks are six columns (xx, yy, zz, xy, xz, yz)
// over the triples.
#include <cstddef>

#include "engine/reduction.hpp"
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace shearfarm {

// z = D^-1 r over triples [first, last) of `triples` (the inverse columns' stride), in a loop
// that vectorises across them.
inline void block_jacobi(std::size_t first, std::size_t last, std::size_t triples, const double* inv, const double* r,
                         double* z) {
  const std::size_t c = triples;
#pragma GCC ivdep
  for (std::size_t t = first; t < last; ++t) {
    const double r0 = r[3 * t], r1 = r[3 * t + 1], r2 = r[3 * t + 2];
    const double xx = inv[t], yy = inv[c + t], zz = inv[2 * c + t], xy = inv[3 * c + t], xz = inv[4 * c + t],
                 yz = inv[5 * c + t];
    z[3 * t] = (xx * r0 + xy * r1) + xz * r2;
    z[3 * t + 1] = (xy * r0 + yy * r1) + yz * r2;
    z[3 * t + 2] = (xz * r0 + yz * r1) + zz * r2;
  }
}
// The same over all the triples.
inline void block_jacobi(std::size_t triples, const double* inv, const double* r, double* z) {
  block_jacobi(0, triples, triples, inv, r, z);
}

// One iteration's vector work in one pass over n components (n a multiple of 3), where the build
// has AVX-512: x += alpha p, r -= alpha ap, z = D^-1 r (block_jacobi), and rz = r.z, rr = r.r,
// each element and each sum with the operations and in the order of the separate loops (the
// updates x + (alpha p) and r - (alpha ap), block_jacobi, fixed_order_dot and
// fixed_order_squared_norm, whose two packets of four over blocks of eight are the lanes of one
// 8-wide vector), so the bits are theirs. A group of 24 components (eight triples) is three
// vectors; permutes take its residual to the triples' three columns, where the inverse blocks'
// columns apply as in block_jacobi, and z back. Returns false, and leaves everything alone, where
// it does not apply (no AVX-512, or fewer than 24 components): the caller runs the separate loops.
inline bool cg_update(std::size_t n, double alpha, const double* p, const double* ap, const double* inv, double* x,
                      double* r, double* z, double& rz_out, double& rr_out) {
#if defined(__AVX512F__)
  const std::size_t groups = n / 24;
  if (groups == 0) return false;
  const std::size_t c = n / 3;   // triples: the inverse columns' stride
  const __m512d a = _mm512_set1_pd(alpha);
  auto idx = [](long long l0, long long l1, long long l2, long long l3, long long l4, long long l5, long long l6,
                long long l7) { return _mm512_setr_epi64(l0, l1, l2, l3, l4, l5, l6, l7); };
  // Component q of the group's eight triples (element 3t + q) from the vectors R0, R1
  // (permutex2var) and R2 (the masked lanes).
  const __m512i col_lo[3] = {idx(0, 3, 6, 9, 12, 15, 0, 0), idx(1, 4, 7, 10, 13, 0, 0, 0), idx(2, 5, 8, 11, 14, 0, 0, 0)};
  const __m512i col_hi[3] = {idx(0, 0, 0, 0, 0, 0, 2, 5), idx(0, 0, 0, 0, 0, 0, 3, 6), idx(0, 0, 0, 0, 0, 1, 4, 7)};
  const __mmask8 col_mask[3] = {0xC0, 0xE0, 0xE0};
  // Vector q of the group's elements from the columns Z0, Z1 (permutex2var) and Z2 (the masked lanes).
  const __m512i row_lo[3] = {idx(0, 8, 0, 1, 9, 0, 2, 10), idx(0, 3, 11, 0, 4, 12, 0, 5), idx(13, 0, 6, 14, 0, 7, 15, 0)};
  const __m512i row_hi[3] = {idx(0, 0, 0, 0, 0, 1, 0, 0), idx(2, 0, 0, 3, 0, 0, 4, 0), idx(0, 5, 0, 0, 6, 0, 0, 7)};
  const __mmask8 row_mask[3] = {0x24, 0x49, 0x92};
  __m512d rz = _mm512_setzero_pd(), rr = _mm512_setzero_pd();
  for (std::size_t g = 0; g < groups; ++g) {
    const std::size_t k = 24 * g, t = 8 * g;
    __m512d R[3];
    for (std::size_t q = 0; q < 3; ++q) {
      const std::size_t e = k + 8 * q;
      _mm512_storeu_pd(x + e, _mm512_add_pd(_mm512_loadu_pd(x + e), _mm512_mul_pd(a, _mm512_loadu_pd(p + e))));
      R[q] = _mm512_sub_pd(_mm512_loadu_pd(r + e), _mm512_mul_pd(a, _mm512_loadu_pd(ap + e)));
      _mm512_storeu_pd(r + e, R[q]);
    }
    __m512d r3[3];
    for (std::size_t q = 0; q < 3; ++q)
      r3[q] = _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(R[0], col_lo[q], R[1]), col_mask[q], col_hi[q], R[2]);
    const __m512d xx = _mm512_loadu_pd(inv + t), yy = _mm512_loadu_pd(inv + c + t), zz = _mm512_loadu_pd(inv + 2 * c + t),
                  xy = _mm512_loadu_pd(inv + 3 * c + t), xz = _mm512_loadu_pd(inv + 4 * c + t),
                  yz = _mm512_loadu_pd(inv + 5 * c + t);
    auto row = [&](__m512d u, __m512d v, __m512d w) {   // (u r0 + v r1) + w r2
      return _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(u, r3[0]), _mm512_mul_pd(v, r3[1])), _mm512_mul_pd(w, r3[2]));
    };
    const __m512d z3[3] = {row(xx, xy, xz), row(xy, yy, yz), row(xz, yz, zz)};
    for (std::size_t q = 0; q < 3; ++q) {
      const __m512d Z =
          _mm512_mask_permutexvar_pd(_mm512_permutex2var_pd(z3[0], row_lo[q], z3[1]), row_mask[q], row_hi[q], z3[2]);
      _mm512_storeu_pd(z + k + 8 * q, Z);
      const __m512d pz = _mm512_mul_pd(R[q], Z), pr = _mm512_mul_pd(R[q], R[q]);
      if (g == 0 && q == 0) {   // fixed_order_sum starts its lanes with the first products
        rz = pz;
        rr = pr;
      } else {
        rz = _mm512_add_pd(rz, pz);
        rr = _mm512_add_pd(rr, pr);
      }
    }
  }
  // The components after the groups (fewer than 24, whole triples): the same updates one by one.
  const std::size_t done = 24 * groups;
  for (std::size_t k = done; k < n; ++k) {
    x[k] = x[k] + alpha * p[k];
    r[k] = r[k] - alpha * ap[k];
  }
  block_jacobi(done / 3, c, c, inv, r, z);
  // The sums' lanes on from the blocks after the groups, as fixed_order_sum takes them.
  alignas(64) double lz[8], lr[8];
  _mm512_store_pd(lz, rz);
  _mm512_store_pd(lr, rr);
  rz_out = fixed_order_finish(lz, done, n, [&](std::size_t k) { return r[k] * z[k]; });
  rr_out = fixed_order_finish(lr, done, n, [&](std::size_t k) { return r[k] * r[k]; });
  return true;
#else
  (void)n, (void)alpha, (void)p, (void)ap, (void)inv, (void)x, (void)r, (void)z, (void)rz_out, (void)rr_out;
  return false;
#endif
}

}  // namespace shearfarm
