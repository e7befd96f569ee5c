#include "engine/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace shearfarm {

namespace {

// A counting sort: the stable order of items 0..n-1 by their bucket key(k) in [0, nb), with each
// bucket's start in it (nb + 1 offsets into `start`).
template <class Key>
std::vector<int> bucket_order(int n, int nb, Key&& key, std::vector<int>& start) {
  start.assign(nb + 1, 0);
  for (int k = 0; k < n; ++k) ++start[key(k) + 1];
  for (int b = 0; b < nb; ++b) start[b + 1] += start[b];
  std::vector<int> order(n), fill(start.begin(), start.end() - 1);
  for (int k = 0; k < n; ++k) order[fill[key(k)]++] = k;
  return order;
}

// Every pair by brute force, for a box of fewer than three cells a side: already in (i, j) order.
std::vector<PairIndex> all_pairs_within(const State& s, double gap_cutoff) {
  const int n = s.size();
  std::vector<PairIndex> out;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      int kz;
      const Vec3 r = s.box.min_image(s.pos[i], s.pos[j], kz);
      const double lim = s.radius[i] + s.radius[j] + gap_cutoff;
      if (r.squaredNorm() < lim * lim) out.push_back(PairIndex{i, j});
    }
  return out;
}

// Particles sorted by cell (counting sort, ascending index within a cell), their positions and
// radii copied in that order, so that each cell's members are contiguous.
struct CellList {
  int nc = 0, ncell = 0;                // cells a side, cells
  std::vector<int> start;               // cell c's members: sorted positions [start[c], start[c + 1])
  std::vector<int> order;               // sorted position -> particle
  std::vector<double> px, py, pz, pr;   // positions and radii, by sorted position
};

CellList sort_into_cells(const State& s, int nc) {
  const int n = s.size();
  const double L = s.box.L;
  CellList g;
  g.nc = nc;
  g.ncell = nc * nc * nc;
  std::vector<int> cell_of(n);
  auto frac = [&](double v) { v -= std::floor(v); return v >= 1.0 ? 0.0 : v; };
  for (int i = 0; i < n; ++i) {
    const Vec3& p = s.pos[i];
    const double fz = p.z() / L;
    const double fx = frac((p.x() - s.box.shift_x * fz) / L);
    const double fy = frac((p.y() - s.box.shift_y * fz) / L);
    const int cx = std::min(nc - 1, static_cast<int>(fx * nc));
    const int cy = std::min(nc - 1, static_cast<int>(fy * nc));
    const int cz = std::min(nc - 1, static_cast<int>(frac(fz) * nc));
    cell_of[i] = (cz * nc + cy) * nc + cx;
  }
  g.order = bucket_order(n, g.ncell, [&](int i) { return cell_of[i]; }, g.start);
  g.px.resize(n), g.py.resize(n), g.pz.resize(n), g.pr.resize(n);
  for (int k = 0; k < n; ++k) {
    const int i = g.order[k];
    g.px[k] = s.pos[i].x(), g.py[k] = s.pos[i].y(), g.pz[k] = s.pos[i].z(), g.pr[k] = s.radius[i];
  }
  return g;
}

// The scratch of the search, allocated once per call: a cell's candidates (sorted positions), their
// positions and radii, and per candidate whether it is a hit.
struct Candidates {
  explicit Candidates(int n) : qx(n), qy(n), qz(n), qr(n), hit(n), found(n) {}
  std::vector<int> cand;
  std::vector<double> qx, qy, qz, qr;   // per candidate (at most n)
  std::vector<int> hit, found;
};

// Cell c's candidates: its own members, then those of the neighbouring cells after it (each
// unordered cell pair once), gathered once per cell.
void gather_candidates(const CellList& g, int c, Candidates& q) {
  const int nc = g.nc;
  // Periodic cell coordinates without integer divisions (which dominated the build when each
  // cell's 27 neighbours took three each).
  auto wrap = [nc](int v) { return v < 0 ? v + nc : (v >= nc ? v - nc : v); };
  const int cx = c % nc, cy = (c / nc) % nc, cz = c / (nc * nc);
  q.cand.clear();
  for (int k = g.start[c]; k < g.start[c + 1]; ++k) q.cand.push_back(k);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int c2 = (wrap(cz + dz) * nc + wrap(cy + dy)) * nc + wrap(cx + dx);
        if (c2 <= c) continue;
        for (int k = g.start[c2]; k < g.start[c2 + 1]; ++k) q.cand.push_back(k);
      }
  const int nk = static_cast<int>(q.cand.size());
  for (int m = 0; m < nk; ++m) {
    const int kb = q.cand[m];
    q.qx[m] = g.px[kb], q.qy[m] = g.py[kb], q.qz[m] = g.pz[kb], q.qr[m] = g.pr[kb];
  }
}

// The pairs of cell c's members with their candidates (gathered), appended to out. The test is
// Box::min_image's (reduce_to_min_image) over arrays, so that it vectorises with the same bits
// and finds the same pairs.
void cell_pairs(const CellList& g, int c, const Box box, double gap_cutoff, Candidates& q, std::vector<PairIndex>& out) {
  const int own = g.start[c + 1] - g.start[c];
  const int nk = static_cast<int>(q.cand.size());
  for (int a = 0; a < own; ++a) {
    const int ka = g.start[c] + a;
    const double xi = g.px[ka], yi = g.py[ka], zi = g.pz[ka], ai = g.pr[ka];
    int* hp = q.hit.data();
    const double *qxp = q.qx.data(), *qyp = q.qy.data(), *qzp = q.qz.data(), *qrp = q.qr.data();
    // Candidates: the own cell's members before a, then the later cells' (from own on). The
    // test is flagged for all of them in a loop that vectorises, the hits then gathered
    // without a branch per candidate.
#pragma GCC ivdep
    for (int m = 0; m < nk; ++m) {
      double rx = qxp[m] - xi, ry = qyp[m] - yi, rz = qzp[m] - zi;
      box.reduce_to_min_image(rx, ry, rz);
      const double d2 = (rx * rx + ry * ry) + rz * rz;
      const double l = ai + qrp[m] + gap_cutoff;
      hp[m] = d2 < l * l;
    }
    int* found = q.found.data();
    int nf = 0;
    for (int m = 0; m < a; ++m) found[nf] = m, nf += hp[m];
    for (int m = own; m < nk; ++m) found[nf] = m, nf += hp[m];
    const int i = g.order[ka];
    for (int f = 0; f < nf; ++f) {
      const int j = g.order[q.cand[found[f]]];
      out.push_back(i < j ? PairIndex{i, j} : PairIndex{j, i});
    }
  }
}

// Sorted by (i, j): bucketed by i, each bucket (a few pairs) by j.
std::vector<PairIndex> sorted_by_pair(const std::vector<PairIndex>& out, int n) {
  std::vector<int> first;
  const std::vector<int> by_i = bucket_order(static_cast<int>(out.size()), n, [&](int k) { return out[k].i; }, first);
  std::vector<PairIndex> sorted(out.size());
  for (std::size_t k = 0; k < out.size(); ++k) sorted[k] = out[by_i[k]];
  for (int i = 0; i < n; ++i)
    std::sort(sorted.begin() + first[i], sorted.begin() + first[i + 1], [](PairIndex x, PairIndex y) { return x.j < y.j; });
  return sorted;
}

}  // namespace

NeighbourList::NeighbourList(double h_out, double skin, bool keep_springs)
    : h_out_(h_out), skin_(skin), keep_springs_(keep_springs) {}

std::vector<PairIndex> NeighbourList::pairs_within(const State& s, double gap_cutoff) {
  const int n = s.size();
  double amax = 0;
  for (double a : s.radius) amax = std::max(amax, a);
  const double reach = 2.0 * amax + gap_cutoff;
  const double L = s.box.L;
  if (reach >= 0.5 * L) throw std::runtime_error("box too small: interaction reach exceeds half the box edge");
  // Cells in fractional (lattice) coordinates. A face-to-face width of L/nc/sqrt(1 + 0.25) at
  // worst (|shift| <= L/2) must exceed the reach, so that 27 neighbouring cells suffice.
  const int nc = static_cast<int>(std::floor(L / (reach * std::sqrt(1.25))));
  if (nc < 3) return all_pairs_within(s, gap_cutoff);
  const CellList g = sort_into_cells(s, nc);
  // Each cell against itself and the neighbouring cells after it: a particle's candidates are its
  // own cell's members before it, then the members of those cells.
  Candidates q(n);
  std::vector<PairIndex> out;
  out.reserve(8 * static_cast<std::size_t>(n));
  for (int c = 0; c < g.ncell; ++c) {
    if (g.start[c] == g.start[c + 1]) continue;
    gather_candidates(g, c, q);
    cell_pairs(g, c, s.box, gap_cutoff, q, out);
  }
  return sorted_by_pair(out, n);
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
    // Relative displacement of a listed-range pair: its non-affine parts, at most the sum of the
    // two largest non-affine displacements since the build (of two distinct particles), plus the
    // affine shear of its separation, |d gamma| * |dz| <= |d gamma| * reach.
    double first2 = 0, second2 = 0;
    for (int i = 0; i < s.size(); ++i) {
      const double d2 = (s.nonaffine[i] - ref_nonaffine_[i]).squaredNorm();
      if (d2 > second2) {
        second2 = std::min(d2, first2);
        first2 = std::max(d2, first2);
      }
    }
    const double dg = std::hypot(s.strain[0] - ref_strain_[0], s.strain[1] - ref_strain_[1]);
    if (std::sqrt(first2) + std::sqrt(second2) + dg * max_reach_ < skin_) return false;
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
