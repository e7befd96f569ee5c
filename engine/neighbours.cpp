#include "engine/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shearfarm {

NeighbourList::NeighbourList(double h_out, double skin, bool keep_springs)
    : h_out_(h_out), skin_(skin), keep_springs_(keep_springs) {}

std::vector<PairIndex> NeighbourList::pairs_within(const State& s, double gap_cutoff) {
  const int n = s.size();
  double amax = 0;
  for (double a : s.radius) amax = std::max(amax, a);
  const double reach = 2.0 * amax + gap_cutoff;
  const double L = s.box.L;
  if (reach >= 0.5 * L) throw std::runtime_error("box too small: interaction reach exceeds half the box edge");
  std::vector<PairIndex> out;
  // Cells in fractional (lattice) coordinates. A face-to-face width of L/nc/sqrt(1 + 0.25) at
  // worst (|shift| <= L/2) must exceed the reach, so that 27 neighbouring cells suffice.
  const int nc = static_cast<int>(std::floor(L / (reach * std::sqrt(1.25))));
  auto accept = [&](int i, int j) {
    int kz;
    const Vec3 r = s.box.min_image(s.pos[i], s.pos[j], kz);
    const double lim = s.radius[i] + s.radius[j] + gap_cutoff;
    if (r.squaredNorm() < lim * lim) out.push_back(i < j ? PairIndex{i, j} : PairIndex{j, i});
  };
  if (nc < 3) {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) accept(i, j);
    return out;
  }
  std::vector<int> head(nc * nc * nc, -1), next(n, -1), cell_of(n);
  auto frac = [&](double v) { v -= std::floor(v); return v >= 1.0 ? 0.0 : v; };
  for (int i = 0; i < n; ++i) {
    const Vec3& p = s.pos[i];
    const double fz = p.z() / L;
    const double fx = frac((p.x() - s.box.shift_x * fz) / L);
    const double fy = frac((p.y() - s.box.shift_y * fz) / L);
    const int cx = std::min(nc - 1, static_cast<int>(fx * nc));
    const int cy = std::min(nc - 1, static_cast<int>(fy * nc));
    const int cz = std::min(nc - 1, static_cast<int>(frac(fz) * nc));
    const int c = (cz * nc + cy) * nc + cx;
    cell_of[i] = c;
    next[i] = head[c];
    head[c] = i;
  }
  for (int cz = 0; cz < nc; ++cz)
    for (int cy = 0; cy < nc; ++cy)
      for (int cx = 0; cx < nc; ++cx) {
        const int c = (cz * nc + cy) * nc + cx;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int c2 = (((cz + dz + nc) % nc) * nc + (cy + dy + nc) % nc) * nc + (cx + dx + nc) % nc;
              if (c2 < c) continue;   // each unordered cell pair once
              for (int i = head[c]; i >= 0; i = next[i])
                for (int j = head[c2]; j >= 0; j = next[j])
                  if (c2 != c || j < i) accept(i, j);
            }
      }
  std::sort(out.begin(), out.end(), [](PairIndex a, PairIndex b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  return out;
}

void NeighbourList::build(const State& s) {
  std::vector<PairIndex> fresh = pairs_within(s, h_out_ + skin_);
  if (keep_springs_) {
    // Carry the tangential springs of pairs that stay listed (both lists sorted by (i, j)).
    std::vector<Vec3> carried(fresh.size(), Vec3::Zero());
    std::size_t k = 0;
    for (std::size_t m = 0; m < fresh.size(); ++m) {
      while (k < pairs_.size() && (pairs_[k].i < fresh[m].i || (pairs_[k].i == fresh[m].i && pairs_[k].j < fresh[m].j))) ++k;
      if (k < pairs_.size() && pairs_[k].i == fresh[m].i && pairs_[k].j == fresh[m].j) carried[m] = springs_[k];
    }
    springs_ = std::move(carried);
  }
  pairs_ = std::move(fresh);
  ref_nonaffine_ = s.nonaffine;
  ref_strain_ = s.strain;
  double amax = 0;
  for (double a : s.radius) amax = std::max(amax, a);
  max_reach_ = 2.0 * amax + h_out_ + skin_;
  built_ = true;
  ++rebuilds_;
}

bool NeighbourList::update(const State& s, bool force) {
  if (!force && built_) {
    // Relative displacement of a listed-range pair: its non-affine parts plus the affine
    // shear of its separation, |d gamma| * |dz| <= |d gamma| * reach.
    double dmax2 = 0;
    for (int i = 0; i < s.size(); ++i) dmax2 = std::max(dmax2, (s.nonaffine[i] - ref_nonaffine_[i]).squaredNorm());
    const double dg = std::hypot(s.strain[0] - ref_strain_[0], s.strain[1] - ref_strain_[1]);
    if (2.0 * std::sqrt(dmax2) + dg * max_reach_ < skin_) return false;
  }
  build(s);
  return true;
}

void NeighbourList::load_springs(const std::vector<TangentialSpring>& in) {
  if (!keep_springs_) return;
  springs_.assign(pairs_.size(), Vec3::Zero());
  std::size_t k = 0;
  for (std::size_t m = 0; m < pairs_.size() && k < in.size(); ++m) {
    while (k < in.size() && (in[k].i < pairs_[m].i || (in[k].i == pairs_[m].i && in[k].j < pairs_[m].j))) ++k;
    if (k < in.size() && in[k].i == pairs_[m].i && in[k].j == pairs_[m].j) springs_[m] = in[k].xi;
  }
}

void NeighbourList::store_springs(std::vector<TangentialSpring>& out) const {
  out.clear();
  if (!keep_springs_) return;
  for (std::size_t m = 0; m < pairs_.size(); ++m)
    if (springs_[m].squaredNorm() > 0) out.push_back({pairs_[m].i, pairs_[m].j, springs_[m]});
}

}  // namespace shearfarm
