#pragma once
// Sums of products in one fixed order, whatever the instruction set the build targets. Eigen's
// dynamic-size reductions (dot, norm) sum in the order of its packets, whose width is the
// vector width of the build (2 with SSE2, 4 with AVX, 8 with AVX-512), so that the implicit
// solve's bits would depend on the machine that built it. This is the order of Eigen 3.4 with
// AVX (redux_impl, LinearVectorizedTraversal, on aligned storage): products rounded one by one;
// two running packets of four lanes over blocks of eight, added; one more packet of four when it
// fits; the lanes as (l0 + l2) + (l1 + l3); then the remaining products in turn. Written with
// plain operations, which the compiler may put into vectors but not reorder (no -ffast-math), so
// every build gives these bits.
#include <cstddef>

namespace shearfarm {

template <class Product>
double fixed_order_sum(std::size_t n, Product&& product) {
  constexpr std::size_t P = 4;
  const std::size_t end = n / P * P, end2 = n / (2 * P) * (2 * P);
  if (end == 0) {
    if (n == 0) return 0.0;
    double res = product(0);
    for (std::size_t k = 1; k < n; ++k) res += product(k);
    return res;
  }
  double p0[P], p1[P];
  for (std::size_t l = 0; l < P; ++l) p0[l] = product(l);
  if (end > P) {
    for (std::size_t l = 0; l < P; ++l) p1[l] = product(P + l);
    for (std::size_t k = 2 * P; k < end2; k += 2 * P)
      for (std::size_t l = 0; l < P; ++l) {
        p0[l] += product(k + l);
        p1[l] += product(k + P + l);
      }
    for (std::size_t l = 0; l < P; ++l) p0[l] += p1[l];
    if (end > end2)
      for (std::size_t l = 0; l < P; ++l) p0[l] += product(end2 + l);
  }
  double res = (p0[0] + p0[2]) + (p0[1] + p0[3]);
  for (std::size_t k = end; k < n; ++k) res += product(k);
  return res;
}

inline double fixed_order_dot(const double* a, const double* b, std::size_t n) {
  return fixed_order_sum(n, [&](std::size_t k) { return a[k] * b[k]; });
}
inline double fixed_order_squared_norm(const double* a, std::size_t n) {
  return fixed_order_sum(n, [&](std::size_t k) { return a[k] * a[k]; });
}

}  // namespace shearfarm
