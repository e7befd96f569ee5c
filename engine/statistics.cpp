#include "engine/statistics.hpp"

#include <algorithm>
#include <cmath>

namespace shearfarm {

int detect_transient(const std::vector<double>& x) {
  const int m = static_cast<int>(x.size()) / mser_batch;
  if (m < min_transient_batches) return 0;

  std::vector<double> y(m, 0.0);
  for (int j = 0; j < m; ++j) {
    for (int t = 0; t < mser_batch; ++t) y[j] += x[static_cast<std::size_t>(j * mser_batch + t)];
    y[j] /= mser_batch;
  }

  // Suffix sums give every truncated mean and sum of squares in one backward pass; the sum of
  // squared deviations is formed about a shifted origin (the overall batch mean) so that a large
  // common offset does not cancel catastrophically.
  double shift = 0;
  for (double v : y) shift += v;
  shift /= m;
  std::vector<double> s1(m + 1, 0.0), s2(m + 1, 0.0);
  for (int j = m - 1; j >= 0; --j) {
    const double v = y[j] - shift;
    s1[j] = s1[j + 1] + v;
    s2[j] = s2[j + 1] + v * v;
  }

  int best = 0;
  double best_mser = 0;
  for (int k = 0; k <= m / 2; ++k) {
    const double kept = m - k;
    const double ss = std::max(0.0, s2[k] - s1[k] * s1[k] / kept);
    const double mser = ss / (kept * kept);
    if (k == 0 || mser < best_mser) {
      best = k;
      best_mser = mser;
    }
  }
  return best * mser_batch;
}

Estimate batch_means(const std::vector<double>& x, int first) {
  Estimate e;
  const int size = static_cast<int>(x.size());
  first = std::clamp(first, 0, size);
  const int n = size - first;
  if (n == 0) return e;

  double sum = 0;
  for (int t = first; t < size; ++t) sum += x[t];
  e.value = sum / n;
  if (n < min_batch_samples) return e;   // err stays unknown

  const int batches = std::max(min_batches, static_cast<int>(std::floor(std::sqrt(double(n)))));
  const int b = n / batches;
  const int start = size - batches * b;   // leftover values sit just after the transient
  std::vector<double> means(batches, 0.0);
  for (int k = 0; k < batches; ++k) {
    double s = 0;
    for (int t = 0; t < b; ++t) s += x[static_cast<std::size_t>(start + k * b + t)];
    means[k] = s / b;
  }
  double mu = 0;
  for (double v : means) mu += v;
  mu /= batches;
  double ss = 0;
  for (double v : means) ss += (v - mu) * (v - mu);
  const double var_batch = ss / (batches - 1);
  e.err = std::sqrt(var_batch / batches);
  return e;
}

SeriesSummary summarise(const std::vector<double>& x, int transient) {
  SeriesSummary s;
  s.transient = transient < 0 ? detect_transient(x)
                              : std::min(transient, static_cast<int>(x.size()));
  s.est = batch_means(x, s.transient);
  return s;
}

}  // namespace shearfarm
