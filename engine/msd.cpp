#include "engine/msd.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "engine/statistics.hpp"

namespace shearfarm {

Snapshot unwrap_snapshot(const Snapshot& previous, const Snapshot& wrapped, const Box& box) {
  if (previous.size() != wrapped.size())
    throw std::invalid_argument("unwrap_snapshot: snapshots of different particle counts");
  Snapshot out(wrapped.size());
  for (std::size_t i = 0; i < wrapped.size(); ++i) {
    int k_z = 0;
    out[i] = previous[i] + box.min_image(previous[i], wrapped[i], k_z);
  }
  return out;
}

namespace {

// Sums of squared displacements per group and lag, before normalisation.
struct GroupSums {
  int lags = 0;
  std::vector<int> members;                        // particles per group
  std::vector<std::vector<std::array<double, 3>>> sum;   // [group][lag - 1][direction]
  std::vector<int> origins;                        // [lag - 1]
};

GroupSums accumulate(const std::vector<Snapshot>& snapshots, int max_lag, int groups) {
  GroupSums g;
  const int n = static_cast<int>(snapshots.size());
  if (n < 2 || groups < 1) return g;
  const int particles = static_cast<int>(snapshots[0].size());
  for (const Snapshot& s : snapshots)
    if (static_cast<int>(s.size()) != particles)
      throw std::invalid_argument("msd: snapshots of different particle counts");

  g.lags = max_lag < 0 ? n / 2 : std::min(max_lag, n - 1);
  groups = std::min(groups, std::max(particles, 1));
  g.members.assign(groups, 0);
  for (int i = 0; i < particles; ++i) ++g.members[i % groups];
  g.sum.assign(groups, std::vector<std::array<double, 3>>(g.lags, {0.0, 0.0, 0.0}));
  g.origins.assign(g.lags, 0);

  for (int lag = 1; lag <= g.lags; ++lag) {
    g.origins[lag - 1] = n - lag;
    for (int t0 = 0; t0 + lag < n; ++t0) {
      const Snapshot& a = snapshots[t0];
      const Snapshot& b = snapshots[t0 + lag];
      for (int i = 0; i < particles; ++i) {
        const Vec3 dr = (b[i] - a[i]) / msd_diameter;
        std::array<double, 3>& s = g.sum[i % groups][lag - 1];
        for (int k = 0; k < 3; ++k) s[k] += dr[k] * dr[k];
      }
    }
  }
  return g;
}

std::vector<MsdPoint> to_curve(const GroupSums& g, double strain_per_cycle,
                               const std::vector<int>& group_set) {
  std::vector<MsdPoint> curve(g.lags);
  int members = 0;
  for (int grp : group_set) members += g.members[grp];
  for (int lag = 1; lag <= g.lags; ++lag) {
    std::array<double, 3> s{0.0, 0.0, 0.0};
    for (int grp : group_set)
      for (int k = 0; k < 3; ++k) s[k] += g.sum[grp][lag - 1][k];
    const double samples = double(members) * g.origins[lag - 1];
    MsdPoint& p = curve[lag - 1];
    p.lag = lag;
    p.strain = lag * strain_per_cycle;
    p.x = s[0] / samples;
    p.y = s[1] / samples;
    p.z = s[2] / samples;
    p.msd = p.x + p.y + p.z;
  }
  return curve;
}

std::vector<int> all_groups(const GroupSums& g) {
  std::vector<int> set;
  for (int grp = 0; grp < static_cast<int>(g.members.size()); ++grp)
    if (g.members[grp] > 0) set.push_back(grp);
  return set;
}

std::vector<std::vector<MsdPoint>> group_curves(const GroupSums& g, double strain_per_cycle) {
  std::vector<std::vector<MsdPoint>> out;
  for (int grp : all_groups(g)) out.push_back(to_curve(g, strain_per_cycle, {grp}));
  return out;
}

// Least-squares slopes through the origin of (total, x, y, z) against strain over [first, last].
std::array<double, 4> origin_fit(const std::vector<MsdPoint>& curve, int first, int last) {
  double sgg = 0;
  std::array<double, 4> smg{0, 0, 0, 0};
  for (const MsdPoint& p : curve) {
    if (p.lag < first || p.lag > last) continue;
    sgg += p.strain * p.strain;
    smg[0] += p.msd * p.strain;
    smg[1] += p.x * p.strain;
    smg[2] += p.y * p.strain;
    smg[3] += p.z * p.strain;
  }
  std::array<double, 4> slope;
  for (int k = 0; k < 4; ++k) slope[k] = sgg > 0 ? smg[k] / sgg : unknown;
  return slope;
}

double log_log_slope(const std::vector<MsdPoint>& curve, int first, int last) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (const MsdPoint& p : curve) {
    if (p.lag < first || p.lag > last) continue;
    if (!(p.msd >= msd_floor) || !(p.strain > 0)) return unknown;
    const double lx = std::log(p.strain), ly = std::log(p.msd);
    n += 1;
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  const double var = sxx - sx * sx / n;
  if (n < 2 || !(var > 0)) return unknown;
  return (sxy - sx * sy / n) / var;
}

}  // namespace

std::vector<MsdPoint> msd_curve(const std::vector<Snapshot>& snapshots, double strain_per_cycle,
                                int max_lag) {
  // One group: the whole ensemble.
  const GroupSums g = accumulate(snapshots, max_lag, 1);
  return to_curve(g, strain_per_cycle, all_groups(g));
}

std::vector<std::vector<MsdPoint>> msd_group_curves(const std::vector<Snapshot>& snapshots,
                                                    double strain_per_cycle, int max_lag,
                                                    int groups) {
  return group_curves(accumulate(snapshots, max_lag, groups), strain_per_cycle);
}

Diffusivity fit_diffusivity(const std::vector<MsdPoint>& curve,
                            const std::vector<std::vector<MsdPoint>>& group_curves_in,
                            int first_lag, int last_lag) {
  Diffusivity d;
  if (curve.empty()) return d;
  int max_lag = 0;
  for (const MsdPoint& p : curve) max_lag = std::max(max_lag, p.lag);
  d.last_lag = last_lag < 0 ? max_lag : last_lag;
  // Leave out the first tenth of the lags (see the header); integer division keeps lag 1 for
  // curves shorter than 20 lags.
  d.first_lag = first_lag < 0 ? std::max(1, d.last_lag / 10) : first_lag;

  // MSD = 6 D_eff gamma_t in total, 2 D_k gamma_t per direction.
  constexpr std::array<double, 4> dims{6.0, 2.0, 2.0, 2.0};
  const std::array<double, 4> all = origin_fit(curve, d.first_lag, d.last_lag);
  std::array<Estimate*, 4> out{&d.D_eff, &d.D_x, &d.D_y, &d.D_z};
  for (int k = 0; k < 4; ++k) out[k]->value = all[k] / dims[k];

  const int groups = static_cast<int>(group_curves_in.size());
  if (groups >= 2) {
    std::vector<std::array<double, 4>> D(groups);
    for (int grp = 0; grp < groups; ++grp) {
      D[grp] = origin_fit(group_curves_in[grp], d.first_lag, d.last_lag);
      for (int k = 0; k < 4; ++k) D[grp][k] /= dims[k];
    }
    for (int k = 0; k < 4; ++k) {
      double mean = 0;
      for (const auto& Dg : D) mean += Dg[k];
      mean /= groups;
      double ss = 0;
      for (const auto& Dg : D) ss += (Dg[k] - mean) * (Dg[k] - mean);
      out[k]->err = std::sqrt(ss / (groups - 1) / groups);
    }
  }
  d.slope = log_log_slope(curve, d.first_lag, d.last_lag);
  return d;
}

std::array<double, 4> cycle_scatter(const std::vector<Snapshot>& snapshots) {
  std::array<double, 4> rel;
  rel.fill(unknown);
  const int cycles = static_cast<int>(snapshots.size()) - 1;
  if (cycles < 1 || snapshots[0].empty()) return rel;
  // Mean squared one-cycle displacement of each cycle, total and per direction.
  std::array<std::vector<double>, 4> m;
  for (auto& v : m) v.assign(cycles, 0.0);
  const double particles = static_cast<double>(snapshots[0].size());
  for (int c = 0; c < cycles; ++c) {
    for (std::size_t i = 0; i < snapshots[c].size(); ++i) {
      const Vec3 dr = (snapshots[c + 1][i] - snapshots[c][i]) / msd_diameter;
      for (int k = 0; k < 3; ++k) m[1 + k][c] += dr[k] * dr[k];
    }
    for (int k = 1; k < 4; ++k) m[k][c] /= particles;
    m[0][c] = m[1][c] + m[2][c] + m[3][c];
  }
  for (int k = 0; k < 4; ++k) {
    const Estimate e = batch_means(m[k], 0);
    if (e.value > 0) rel[k] = e.err / e.value;
  }
  return rel;
}

MsdAnalysis analyse_msd(const std::vector<Snapshot>& snapshots, double strain_per_cycle,
                        int max_lag) {
  MsdAnalysis a;
  const GroupSums g = accumulate(snapshots, max_lag, msd_groups);
  a.curve = to_curve(g, strain_per_cycle, all_groups(g));
  a.fit = fit_diffusivity(a.curve, group_curves(g, strain_per_cycle));
  // The scatter between cycles holds what all particles share, which the groups miss: the larger.
  const std::array<double, 4> rel = cycle_scatter(snapshots);
  std::array<Estimate*, 4> out{&a.fit.D_eff, &a.fit.D_x, &a.fit.D_y, &a.fit.D_z};
  for (int k = 0; k < 4; ++k)
    if (std::isfinite(rel[k]) && std::isfinite(out[k]->value) && !(out[k]->err >= rel[k] * out[k]->value))
      out[k]->err = rel[k] * out[k]->value;
  return a;
}

}  // namespace shearfarm
