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

// The order from the blocks of eight at `from` (a multiple of eight, at least eight) on, with
// the running lanes of the products before it: lanes[0..3] the first packet, lanes[4..7] the
// second (a vector loop that ran the first blocks hands its lanes over here).
template <class Product>
double fixed_order_finish(double* lanes, std::size_t from, std::size_t n, Product&& product) {
  constexpr std::size_t P = 4;
  const std::size_t end = n / P * P, end2 = n / (2 * P) * (2 * P);
  for (std::size_t k = from; k < end2; k += 2 * P)
    for (std::size_t l = 0; l < 2 * P; ++l) lanes[l] += product(k + l);
  for (std::size_t l = 0; l < P; ++l) lanes[l] += lanes[P + l];
  if (end > end2)
    for (std::size_t l = 0; l < P; ++l) lanes[l] += product(end2 + l);
  double res = (lanes[0] + lanes[2]) + (lanes[1] + lanes[3]);
  for (std::size_t k = end; k < n; ++k) res += product(k);
  return res;
}

template <class Product>
double fixed_order_sum(std::size_t n, Product&& product) {
  constexpr std::size_t P = 4;
  if (n < P) {
    if (n == 0) return 0.0;
    double res = product(0);
    for (std::size_t k = 1; k < n; ++k) res += product(k);
    return res;
  }
  if (n < 2 * P) {   // one packet, then the rest in turn
    double p0[P];
    for (std::size_t l = 0; l < P; ++l) p0[l] = product(l);
    double res = (p0[0] + p0[2]) + (p0[1] + p0[3]);
    for (std::size_t k = P; k < n; ++k) res += product(k);
    return res;
  }
  double lanes[2 * P];
  for (std::size_t l = 0; l < 2 * P; ++l) lanes[l] = product(l);
  return fixed_order_finish(lanes, 2 * P, n, product);
}

inline double fixed_order_dot(const double* a, const double* b, std::size_t n) {
  return fixed_order_sum(n, [&](std::size_t k) { return a[k] * b[k]; });
}
inline double fixed_order_squared_norm(const double* a, std::size_t n) {
  return fixed_order_sum(n, [&](std::size_t k) { return a[k] * a[k]; });
}

}  // namespace shearfarm
