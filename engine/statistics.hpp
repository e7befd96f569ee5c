#pragma once
// Cycle-averaged means with standard errors from a correlated per-cycle series (DESIGN.md §3:
// "batch means over cycles, transient discarded").
#include <vector>

#include "engine/results.hpp"

namespace shearfarm {

// Transient rule: MSER-5, the marginal standard error rule of White (1997) applied to batches of
// five consecutive values. The series is averaged into m = n/5 batches Y_1..Y_m (a trailing
// partial batch is ignored by the rule), and for each candidate truncation k (in batches) the
// statistic MSER(k) = sum_{j>k} (Y_j - Ybar_k)^2 / (m - k)^2 is computed, Ybar_k being the mean of
// the batches kept; it estimates the squared standard error of the truncated mean, and so
// balances the bias of keeping an initial transient against the variance of throwing data away.
// The returned transient is 5 k*, k* the first minimiser over k in [0, m/2] (the cap at half the
// series guards against the rule's known tendency to truncate spuriously near the end, where the
// statistic rests on few batches). Series with fewer than min_transient_batches batches return 0.
int detect_transient(const std::vector<double>& x);

// Mean of x[first..] and its standard error by non-overlapping batch means. With n values kept,
// the number of batches is B = max(4, floor(sqrt n)) of size b = floor(n / B) each (the sqrt rule
// lets both the batch size, which must outgrow the correlation time for the batch means to be
// independent, and the batch count, which sets the precision of the error, grow with the run);
// the leftover n - B b values at the start of the kept range enter the mean but no batch. The
// error is sd(batch means) / sqrt(B). With fewer than min_batch_samples values (four batches of
// two) err is NaN (unknown); with no values at all both value and err are NaN. A constant series
// long enough gets err = 0, which is then a measured zero.
Estimate batch_means(const std::vector<double>& x, int first);

struct SeriesSummary {
  Estimate est;
  int transient = 0;   // leading values discarded
};

// Batch-means estimate after discarding `transient` leading values; transient = -1 detects it
// with detect_transient. A transient beyond the series length is clamped to it.
SeriesSummary summarise(const std::vector<double>& x, int transient = -1);

inline constexpr int mser_batch = 5;                // White's MSER-5 batch size
inline constexpr int min_transient_batches = 4;     // below this, no rule can separate a trend
inline constexpr int min_batches = 4;               // fewest batches giving a usable sd
inline constexpr int min_batch_samples = 2 * min_batches;   // batches of at least two values

}  // namespace shearfarm
