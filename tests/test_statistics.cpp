// Batch-means errors and transient detection against an AR(1) process, whose standard error of
// the mean is known in closed form.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "engine/statistics.hpp"

using namespace shearfarm;

namespace {

// x_t = a x_{t-1} + e_t, e_t ~ N(0, 1), started from the stationary law N(0, 1/(1-a^2)) so that
// the series carries no transient of its own.
std::vector<double> ar1(int n, double a, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> x(n);
  x[0] = noise(rng) / std::sqrt(1 - a * a);
  for (int t = 1; t < n; ++t) x[t] = a * x[t - 1] + noise(rng);
  return x;
}

constexpr double a = 0.8;
constexpr int n = 4000;
// Long-run variance of the AR(1) mean: var_e / (1 - a)^2, so SE = sqrt(var_e / (1-a)^2 / n).
const double analytic_se = std::sqrt(1.0 / ((1 - a) * (1 - a)) / n);

}  // namespace

TEST_CASE("batch means reproduce the analytic standard error of an AR(1) mean") {
  constexpr int series = 50;
  double sum_err = 0, sum_sq_dev = 0;
  for (int s = 0; s < series; ++s) {
    const Estimate e = batch_means(ar1(n, a, 1000 + s), 0);
    REQUIRE(std::isfinite(e.err));
    sum_err += e.err;
    sum_sq_dev += e.value * e.value;   // the true mean is 0
  }
  const double mean_err = sum_err / series;
  // The batch-means error has ~1/sqrt(2 (B-1)) ~ 9% scatter per series (B = 63 batches) and a
  // ~4% low bias from the finite batch size (63 against a correlation time (1+a)/(1-a) = 9), so
  // the mean of 50 is expected within a few percent; 20% is the brief's acceptance.
  CHECK(mean_err == Approx(analytic_se).epsilon(0.2));
  // The observed scatter of the means themselves must agree too (sanity of the generator: with
  // 50 series the RMS deviation is known to ~10%, so 25% is ~2.5 sigma).
  CHECK(std::sqrt(sum_sq_dev / series) == Approx(analytic_se).epsilon(0.25));
}

TEST_CASE("too few values leave the error unknown, never zero") {
  const std::vector<double> seven{1, 2, 3, 4, 5, 6, 7};
  const Estimate e7 = batch_means(seven, 0);
  CHECK(e7.value == Approx(4.0));
  CHECK(std::isnan(e7.err));

  const std::vector<double> eight{1, 2, 3, 4, 5, 6, 7, 8};
  CHECK(std::isfinite(batch_means(eight, 0).err));
  CHECK(std::isnan(batch_means(eight, 1).err));   // seven left after the transient

  const Estimate none = batch_means(seven, 7);
  CHECK(std::isnan(none.value));
  CHECK(std::isnan(none.err));
  CHECK(std::isnan(batch_means({}, 0).value));
  CHECK(std::isnan(batch_means(seven, 100).value));   // transient beyond the series

  // A long constant series has a measured zero error.
  const Estimate flat = batch_means(std::vector<double>(100, 3.5), 0);
  CHECK(flat.value == 3.5);
  CHECK(flat.err == 0.0);
}

TEST_CASE("values before the transient do not enter the estimate") {
  std::vector<double> x = ar1(400, a, 7);
  const Estimate clean = batch_means(x, 100);
  for (int t = 0; t < 100; ++t) x[t] = 1e6;
  const Estimate dirty = batch_means(x, 100);
  CHECK(dirty.value == clean.value);
  CHECK(dirty.err == clean.err);

  const SeriesSummary given = summarise(x, 100);
  CHECK(given.transient == 100);
  CHECK(given.est.value == clean.value);
}

TEST_CASE("an initial exponential transient is detected and removed") {
  // A decay of amplitude 20 (12 stationary standard deviations) and time 100 cycles; left in,
  // it biases the mean by ~20*100/4000 = 0.5, six analytic standard errors.
  constexpr double amplitude = 20, tau = 100;
  for (int s = 0; s < 10; ++s) {
    std::vector<double> x = ar1(n, a, 2000 + s);
    for (int t = 0; t < n; ++t) x[t] += amplitude * std::exp(-t / tau);
    INFO("seed " << 2000 + s);

    const Estimate raw = batch_means(x, 0);
    REQUIRE(std::abs(raw.value) > 4 * analytic_se);   // the transient matters

    const SeriesSummary sum = summarise(x);
    CHECK(sum.transient > 0);
    CHECK(sum.transient <= n / 2);
    // What remains of the bias is within the noise: the truncated mean agrees with the true
    // stationary mean 0 within 3 of its own standard errors.
    CHECK(std::abs(sum.est.value) < 3 * sum.est.err);
  }
}

TEST_CASE("a stationary series loses only a small transient") {
  // MSER-5 on a stationary AR(1) of 4000 values truncates nothing in most seeds and at most a
  // few percent (200 seeds: median 0, largest 240); a tenth of the series would be a failure.
  for (int s = 0; s < 20; ++s) {
    INFO("seed " << 3000 + s);
    CHECK(detect_transient(ar1(n, a, 3000 + s)) < n / 10);
  }
  // Short series: no rule.
  CHECK(detect_transient({5, 4, 3, 2, 1}) == 0);
  CHECK(detect_transient(std::vector<double>(19, 1.0)) == 0);
  // A constant series has nothing to discard.
  CHECK(detect_transient(std::vector<double>(500, 2.0)) == 0);
}

TEST_CASE("a step is cut at the step") {
  // 100 values at 10 then 300 at 0 (with a little noise): the rule must drop the first hundred.
  std::vector<double> x = ar1(400, 0.0, 11);
  for (double& v : x) v *= 0.1;
  for (int t = 0; t < 100; ++t) x[t] += 10;
  const int tr = detect_transient(x);
  CHECK(tr >= 100);
  CHECK(tr <= 105);   // within one MSER batch of the step
}
