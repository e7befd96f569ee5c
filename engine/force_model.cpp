#include "engine/force_model.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <variant>

namespace shearfarm {

ForceModel::ForceModel(const Scene& scene, const State& state)
    : lub_{scene.h_in, scene.h_out},
      contact_(make_contact_model(scene.normal_law, scene.kn, scene.kt, scene.mu)),
      friction_(scene.frictional()),
      rotation_(scene.rotation),
      max_overlap_fraction_(defaults::max_overlap_fraction) {
  // Species = distinct radii; the pair coefficients are tabulated once per species pair.
  std::vector<double> radii;
  species_.resize(state.size());
  for (int i = 0; i < state.size(); ++i) {
    auto it = std::find(radii.begin(), radii.end(), state.radius[i]);
    if (it == radii.end()) {
      if (radii.size() >= 16) throw InputError("radius: at most 16 distinct particle radii are supported");
      radii.push_back(state.radius[i]);
      it = radii.end() - 1;
    }
    species_[i] = static_cast<int>(it - radii.begin());
  }
  nspecies_ = static_cast<int>(radii.size());
  table_.resize(nspecies_ * nspecies_);
  for (int p = 0; p < nspecies_; ++p)
    for (int q = 0; q < nspecies_; ++q) table_[p * nspecies_ + q] = PairCoefficients::make(radii[p], radii[q]);
}

namespace {

using detail::PairBlock;

// Whether a geometry pass takes the logarithms of lubrication (the pair loop applies it).
enum class Logarithms { without, with };

// pair_geometry for the first n pairs of a block; without the logarithms, normals and gaps only.
void block_geometry(PairBlock& b, int n, double h_in, Logarithms logarithms) {
  const bool logs = logarithms == Logarithms::with;
  pair_geometry(n, b.rx.data(), b.ry.data(), b.rz.data(), b.d2.data(), b.sum.data(), b.two_over_sum.data(), h_in,
                b.nx.data(), b.ny.data(), b.nz.data(), b.h.data(), logs ? b.xi.data() : nullptr, b.lg.data());
}

// Lubrication::resistance_at for the first n pairs of a block, from the table of coefficients:
// a loop that vectorises (its divisions and the coefficients' gathers in vector lanes).
void block_resistances(PairBlock& b, int n, const PairCoefficients* table) {
  const int* coef = b.coef.data();
  const double* xi = b.xi.data();
  const double* lg = b.lg.data();
  double *xa = b.xa.data(), *ya = b.ya.data(), *yb_ii = b.yb_ii.data(), *yb_ji = b.yb_ji.data(),
         *yc_ii = b.yc_ii.data(), *yc_jj = b.yc_jj.data(), *yc_ij = b.yc_ij.data();
#pragma GCC ivdep
  for (int k = 0; k < n; ++k) {
    const Resistance r = Lubrication::resistance_at(table[coef[k]], xi[k], lg[k]);
    xa[k] = r.xa, ya[k] = r.ya, yb_ii[k] = r.yb_ii, yb_ji[k] = r.yb_ji;
    yc_ii[k] = r.yc_ii, yc_jj[k] = r.yc_jj, yc_ij[k] = r.yc_ij;
  }
}

// Lubrication::apply for the first n pairs of a block.
template <bool Rotation>
void block_lubrication(PairBlock& b, int n) {
  lubrication_columns<Rotation>(n, {b.xa.data(), b.ya.data(), b.yb_ii.data(), b.yb_ji.data(), b.yc_ii.data(),
                                    b.yc_jj.data(), b.yc_ij.data(), b.nx.data(), b.ny.data(), b.nz.data(),
                                    b.vx.data(), b.vy.data(), b.vz.data(), b.wix.data(), b.wiy.data(), b.wiz.data(),
                                    b.wjx.data(), b.wjy.data(), b.wjz.data(), b.fx.data(), b.fy.data(), b.fz.data(),
                                    b.tix.data(), b.tiy.data(), b.tiz.data(), b.tjx.data(), b.tjy.data(),
                                    b.tjz.data()});
}

}  // namespace

void ForceModel::compute(const State& s, const std::vector<Vec3>& u, const std::vector<Vec3>& w,
                         const ShearState& shear, NeighbourList& nl, double spring_dt, ForceMode mode,
                         ForceResult& out, ResistanceRecord* resistance, long long step) const {
  // The midpoint springs get their own instantiation (with friction only: they are tangential), so
  // that the explicit step's loop stays as it was (sharing it slowed that step by 15%).
  const bool midpoint = mode == ForceMode::contacts_midpoint_and_record || mode == ForceMode::contacts_trapezoidal_and_record;
  std::visit(
      [&](const auto& law) {
        if (friction_) {
          if (rotation_) {
            if (midpoint) compute_impl<true, true, true>(law, s, u, w, shear, nl, spring_dt, mode, out, resistance, step);
            else compute_impl<true, true, false>(law, s, u, w, shear, nl, spring_dt, mode, out, resistance, step);
          } else {
            if (midpoint) compute_impl<true, false, true>(law, s, u, w, shear, nl, spring_dt, mode, out, resistance, step);
            else compute_impl<true, false, false>(law, s, u, w, shear, nl, spring_dt, mode, out, resistance, step);
          }
        } else {
          if (rotation_) compute_impl<false, true, false>(law, s, u, w, shear, nl, spring_dt, mode, out, resistance, step);
          else compute_impl<false, false, false>(law, s, u, w, shear, nl, spring_dt, mode, out, resistance, step);
        }
      },
      contact_);
}

namespace {

// One-body drag: StokesDrag's force and torque in the imposed flow (ImposedFlow), written out
// component by component over flat arrays so that the loop vectorises.
template <bool Rotation>
[[gnu::always_inline]] inline void drag_forces(const State& s, const std::vector<Vec3>& u, const std::vector<Vec3>& w, const ShearState& shear,
                 bool drag, ForceResult& out) {
  const int n = s.size();
  double* f = flat(out.force);
  double* t = flat(out.torque);
  if (!drag) {
    std::fill(f, f + 3 * n, 0.0);
    std::fill(t, t + 3 * n, 0.0);
    return;
  }
  const ImposedFlow flow(shear, s.box.L);
  const Vec3 w_inf = flow.spin();
  const double* radius = s.radius.data();
  const double* pos = flat(s.pos);
  const double* up = flat(u);
  const double* wp = flat(w);
  const double wx = w_inf.x(), wy = w_inf.y(), wz = w_inf.z();
#pragma GCC ivdep
  for (int i = 0; i < n; ++i) {
    const double a = radius[i], z = pos[3 * i + 2];
    const double cf = -StokesDrag::translation(a);
    f[3 * i] = cf * (up[3 * i] - flow.ux(z));
    f[3 * i + 1] = cf * (up[3 * i + 1] - flow.uy(z));
    f[3 * i + 2] = cf * (up[3 * i + 2] - ImposedFlow::uz);
    if constexpr (Rotation) {
      const double ct = -StokesDrag::rotation(a);
      t[3 * i] = ct * (wp[3 * i] - wx);
      t[3 * i + 1] = ct * (wp[3 * i + 1] - wy);
      t[3 * i + 2] = ct * (wp[3 * i + 2] - wz);
    }
  }
  if constexpr (!Rotation) std::fill(t, t + 3 * n, 0.0);
}

// The pair loop's tallies across blocks: the worst overlap, the contacts and the record's fill.
struct PairTally {
  double worst_overlap = 0;
  int worst_pair = -1, contacts = 0;
  std::size_t nrec = 0, nspr = 0;
  void overlap(double frac, int pair) {
    if (frac > worst_overlap) {
      worst_overlap = frac;
      worst_pair = pair;
    }
  }
};
// The running force and torque of the current first particle of the pairs, which stay in
// registers: the list is sorted by (i, j), so that while i repeats no other pair touches them and
// the sums are those of accumulating in memory (for any list order they remain correct). Apart
// from the tallies: an aggregate of them all would live in memory.
struct RunningForce {
  int cur = -1;
  Vec3 f = Vec3::Zero(), t = Vec3::Zero();
  // Pair k's first particle i takes over the running sums.
  [[gnu::always_inline]] void visit(int i, ForceResult& out) {
    if (i == cur) return;
    if (cur >= 0) {
      out.force[cur] = f;
      out.torque[cur] = t;
    }
    cur = i;
    f = out.force[i];
    t = out.torque[i];
  }
};

// (1) Minimum images of the list's pairs [m0, m1) into the block; the pairs beyond range are
// dropped (and a friction spring forgets them). Returns the pairs kept.
template <bool Friction>
[[gnu::always_inline]] inline int pairs_in_range(PairBlock& b, const State& s, const std::vector<PairIndex>& pairs,
                                                 std::size_t m0, std::size_t m1, const PairCoefficients* table,
                                                 const int* species, int ns, double h_out, std::vector<Vec3>& springs) {
  const Box box = s.box;   // a local copy: the block's stores cannot alias it
  int nq = 0;
  for (std::size_t m = m0; m < m1; ++m) {
    const int i = pairs[m].i, j = pairs[m].j;
    int kz;
    const Vec3 r = box.min_image(s.pos[i], s.pos[j], kz);
    const int ci = species[i] * ns + species[j];
    const PairCoefficients& c = table[ci];
    const double reach = c.sum + h_out;
    const double d2 = r.squaredNorm();
    if (d2 >= reach * reach) {
      if constexpr (Friction) springs[m].setZero();
      continue;
    }
    b.m[nq] = static_cast<int>(m);
    b.i[nq] = i;
    b.j[nq] = j;
    b.kz[nq] = kz;
    b.coef[nq] = ci;
    b.rx[nq] = r.x();
    b.ry[nq] = r.y();
    b.rz[nq] = r.z();
    b.d2[nq] = d2;
    b.sum[nq] = c.sum;
    b.two_over_sum[nq] = c.two_over_sum;
    ++nq;
  }
  return nq;
}

// (3) The relative velocities and spins of the block's pairs (with lubrication all of them, else
// only the contacts'), and the contacts listed. Returns their number.
template <bool Rotation>
[[gnu::always_inline]] inline int velocities_and_contacts(PairBlock& b, int nq, bool apply_lub, const std::vector<Vec3>& u,
                                                          const std::vector<Vec3>& w, const Vec3& image_velocity) {
  auto gather = [&](int k) { detail::gather_pair<Rotation>(b, k, u, w, image_velocity); };
  int nc = 0;
  if (apply_lub) {
    int k = detail::gather_columns<Rotation>(b, nq, flat(u), flat(w), image_velocity);
    for (; k < nq; ++k) gather(k);
    for (k = 0; k < nq; ++k) {
      b.contact[nc] = k;
      nc += b.h[k] < 0.0;
    }
  } else {
    for (int k = 0; k < nq; ++k) {
      b.contact[nc] = k;
      nc += b.h[k] < 0.0;
    }
    for (int c = 0; c < nc; ++c) gather(b.contact[c]);
  }
  return nc;
}

// (5) Implicit contacts: a spring that the explicit advance would leave sliding slides (explicit,
// as with ForceMode::all); a sticking one takes the implicit rule, of which this is the part known
// at the start of the step. Each contact's chain of square roots, divisions and selects is long,
// so the contacts go through midpoint_contact_columns (vectorised across them): their columns
// gathered, computed, scattered.
template <bool Rotation, class Law>
[[gnu::always_inline]] inline void implicit_contacts(PairBlock& b, int nc, const Law& law, const PairCoefficients* table,
                                                     std::vector<Vec3>& springs, double spring_dt, SpringRule rule,
                                                     PairTally& sums) {
  for (int c = 0; c < nc; ++c) {
    const int k = b.contact[c];
    const PairCoefficients& cf = table[b.coef[k]];
    b.ch[c] = b.h[k];
    b.cnx[c] = b.nx[k], b.cny[c] = b.ny[k], b.cnz[c] = b.nz[k];
    b.cvx[c] = b.vx[k], b.cvy[c] = b.vy[k], b.cvz[c] = b.vz[k];
    b.cai[c] = cf.a_i, b.caj[c] = cf.a_j;
    if constexpr (Rotation) {
      b.cwix[c] = b.wix[k], b.cwiy[c] = b.wiy[k], b.cwiz[c] = b.wiz[k];
      b.cwjx[c] = b.wjx[k], b.cwjy[c] = b.wjy[k], b.cwjz[c] = b.wjz[k];
    }
    const Vec3& xi = springs[b.m[k]];
    b.csx[c] = xi.x(), b.csy[c] = xi.y(), b.csz[c] = xi.z();
  }
  midpoint_contact_columns<Rotation>(b, nc, law, spring_dt, rule);
  sums.contacts += nc;
  for (int c = 0; c < nc; ++c) {
    const int k = b.contact[c];
    sums.overlap(b.cfrac[c], b.m[k]);
    b.fc[c] = Vec3(b.cfx[c], b.cfy[c], b.cfz[c]);
    springs[b.m[k]] = Vec3(b.csx[c], b.csy[c], b.csz[c]);
    if constexpr (Rotation) {
      b.tci[c] = Vec3(b.ctix[c], b.ctiy[c], b.ctiz[c]);
      b.tcj[c] = Vec3(b.ctjx[c], b.ctjy[c], b.ctjz[c]);
    }
    b.stick[c] = b.cstick[c] != 0.0;
    b.slip0[c] = Vec3(b.cs0x[c], b.cs0y[c], b.cs0z[c]);
  }
}

// (5) Explicit contacts, contact by contact (a vectorised pass did not pay for its gathers here):
// the law's evaluator with the spring advanced by spring_dt.
template <bool Friction, bool Rotation, class Law>
[[gnu::always_inline]] inline void explicit_contacts(PairBlock& b, int nc, const Law& law, const PairCoefficients* table,
                                                     const std::vector<Vec3>& w, std::vector<Vec3>& springs,
                                                     double spring_dt, PairTally& sums) {
  PairTally block;   // the block's own worst overlap, in registers; then merged (the same first worst pair)
  for (int c = 0; c < nc; ++c) {
    const int k = b.contact[c];
    const int m = b.m[k];
    const PairCoefficients& cf = table[b.coef[k]];
    const double h = b.h[k];
    const Triple<double> nrm{b.nx[k], b.ny[k], b.nz[k]};
    block.overlap(-h / std::min(cf.a_i, cf.a_j), m);
    // Component by component into place: a Vec3 copied whole from a triple's scalar stores would
    // stall on each store-to-load forward.
    auto put = [](Vec3& to, const Triple<double>& t) { to.x() = t.x, to.y() = t.y, to.z() = t.z; };
    if constexpr (Friction) {
      Triple<double> slip{b.vx[k], b.vy[k], b.vz[k]};
      if constexpr (Rotation) {
        const Vec3 &wi = w[b.i[k]], &wj = w[b.j[k]];
        const Triple<double> q{cf.a_i * wi.x() + cf.a_j * wj.x(), cf.a_i * wi.y() + cf.a_j * wj.y(),
                               cf.a_i * wi.z() + cf.a_j * wj.z()};
        const Triple<double> qxn = cross(q, nrm);
        slip = {slip.x + qxn.x, slip.y + qxn.y, slip.z + qxn.z};
      }
      Triple<double> xi = triple(springs[m]), force, nxf;
      law.frictional_explicit(h, nrm, slip, spring_dt, xi, force, nxf);
      put(springs[m], xi);
      if constexpr (Rotation) {
        put(b.tci[c], scaled(cf.a_i, nxf));
        put(b.tcj[c], scaled(cf.a_j, nxf));
      }
      b.fc[c] = vec3(force);
    } else {
      b.fc[c] = vec3(law.normal_force(nrm, h));
    }
  }
  sums.contacts += nc;
  sums.overlap(block.worst_overlap, block.worst_pair);
}

// (6) The block's sums into the particles and the stress sums r (x) F, in list order. Without
// lubrication only the contacts add (the same additions in the same order, without a test on
// every pair). With lubrication the stress rides in this loop: the loop waits on its stores into
// the particles, and the stress's additions fill those waits (a loop of its own cost 5k more
// cycles of a 63k-cycle explicit pass). The lambda is forced inline: called out of line it takes
// the sums' addresses, and they stay in memory.
template <bool Friction, bool Rotation>
[[gnu::always_inline]] inline void block_sums(const PairBlock& b, int nq, int nc, bool apply_lub, ForceResult& out,
                                              RunningForce& run, Mat3& sl, Mat3& sc) {
  auto add_contact = [&](int c, int j, const Vec3& r, bool stress) __attribute__((always_inline)) {
    if constexpr (Friction && Rotation) {
      run.t += b.tci[c];
      out.torque[j] += b.tcj[c];
    }
    const Vec3& Fc = b.fc[c];
    run.f += Fc;
    out.force[j] -= Fc;
    if (stress) sc.noalias() += Fc * r.transpose();
  };
  if (!apply_lub) {
    for (int c = 0; c < nc; ++c) {
      const int k = b.contact[c];
      run.visit(b.i[k], out);
      add_contact(c, b.j[k], {}, false);
    }
    for (int c = 0; c < nc; ++c) {   // here the loop is short, and its own loop is no dearer
      const int k = b.contact[c];
      sc.noalias() += b.fc[c] * Vec3(b.rx[k], b.ry[k], b.rz[k]).transpose();
    }
    return;
  }
  for (int k = 0, c = 0; k < nq; ++k) {
    const int j = b.j[k];
    run.visit(b.i[k], out);
    const Vec3 r(b.rx[k], b.ry[k], b.rz[k]);
    const Vec3 Fi(b.fx[k], b.fy[k], b.fz[k]);
    run.f += Fi;
    out.force[j] -= Fi;
    if constexpr (Rotation) {
      run.t += Vec3(b.tix[k], b.tiy[k], b.tiz[k]);
      out.torque[j] += Vec3(b.tjx[k], b.tjy[k], b.tjz[k]);
    }
    sl.noalias() += Fi * r.transpose();
    if (c < nc && b.contact[c] == k) add_contact(c++, j, r, true);
  }
}

// (7) The record of the lubricating pairs: their separations and, for a sticking tangential spring
// under an implicit rule, its start-of-step slip, its Coulomb limit and the rule's fraction of
// spring_dt times its stiffness on the contact-point slip (midpoint: F_t = -kt (xi(n) + dt/4 (s(n)
// + s(n+1))), slip = v_t + (a_i w_i + a_j w_j) x n; trapezoidal: a zero start-of-step slip and
// F_t = -kt (xi(n) + dt/2 s(n+1))), for the integrator to take at the new velocity. Normal and
// sliding springs are explicit: they advanced in (5).
template <bool Midpoint, class Law>
[[gnu::always_inline]] inline void record_block(const PairBlock& b, int nq, int nc, const Law& law,
                                                const PairCoefficients* table, double spring_dt, SpringRule rule,
                                                ResistanceRecord& rec, PairTally& sums) {
  std::copy_n(b.i.data(), nq, rec.i.data() + sums.nrec);
  std::copy_n(b.j.data(), nq, rec.j.data() + sums.nrec);
  std::copy_n(b.coef.data(), nq, rec.coef.data() + sums.nrec);
  std::copy_n(b.rx.data(), nq, rec.rx.data() + sums.nrec);
  std::copy_n(b.ry.data(), nq, rec.ry.data() + sums.nrec);
  std::copy_n(b.rz.data(), nq, rec.rz.data() + sums.nrec);
  std::copy_n(b.h.data(), nq, rec.h.data() + sums.nrec);
  if constexpr (Midpoint) {
    const double fraction = rule == SpringRule::trapezoidal ? 0.5 : 0.25;
    for (int c = 0; c < nc; ++c) {
      if (!b.stick[c]) continue;
      const int k = b.contact[c];
      const PairCoefficients& cf = table[b.coef[k]];
      SpringRecord& sr = rec.springs[sums.nspr++];
      sr.pair = static_cast<int>(sums.nrec) + k;
      sr.contact = b.m[k];
      sr.slip0 = b.slip0[c];
      sr.limit = law.normal.coulomb_limit(b.h[k]);
      sr.stiffness = slip_resistance(fraction * spring_dt * law.spring.kt, cf.a_i, cf.a_j);
    }
  }
  sums.nrec += static_cast<std::size_t>(nq);
}

// The record's columns grown to the list (never shrunk, so that nothing is allocated or
// initialised per step: the record is written in place over the entries of earlier steps).
void grow_record(ResistanceRecord& rec, std::size_t pairs) {
  if (rec.i.size() >= pairs) return;
  for (auto* v : {&rec.i, &rec.j, &rec.coef}) v->resize(pairs);
  for (auto* v : {&rec.rx, &rec.ry, &rec.rz, &rec.h}) v->resize(pairs);
  rec.springs.resize(pairs);
}

// Throws InstabilityError on an overlap beyond the allowed fraction or a non-finite force: all
// finite is no component with the exponent of infinities and NaN (a test over the flat components
// that vectorises); then the first particle at fault is named.
void check_forces(const State& s, const std::vector<PairIndex>& pairs, double worst_overlap, int worst_pair,
                  double max_overlap, const ForceResult& out, long long step) {
  auto where = [&] {
    return " at step " + std::to_string(step) + ", strain (" + std::to_string(s.strain[0]) + ", " +
           std::to_string(s.strain[1]) + ")";
  };
  if (worst_overlap > max_overlap) {
    const auto& p = pairs[worst_pair];
    throw InstabilityError("overlap " + std::to_string(worst_overlap) + " of the smaller radius (allowed " +
                           std::to_string(max_overlap) + ") between particles " + std::to_string(p.i) + " and " +
                           std::to_string(p.j) + where());
  }
  const int n = s.size();
  std::uint64_t exponents = 0;
  constexpr std::uint64_t all_ones = 0x7ff0000000000000ULL;
  const double* f = flat(out.force);
  const double* t = flat(out.torque);
  for (int k = 0; k < 3 * n; ++k)
    exponents = std::max(exponents, std::max(std::bit_cast<std::uint64_t>(f[k]) & all_ones,
                                             std::bit_cast<std::uint64_t>(t[k]) & all_ones));
  if (exponents != all_ones) return;
  for (int i = 0; i < n; ++i)
    if (!out.force[i].allFinite() || !out.torque[i].allFinite())
      throw InstabilityError("non-finite force on particle " + std::to_string(i) + where());
}

}  // namespace

// The pair loop takes the list in blocks of consecutive pairs and each block in passes, each a
// tight loop: (1) minimum images, keeping the pairs within range; (2) distances, normals, gaps
// and logarithms; (3) resistances and velocities gathered per pair; (4) lubrication forces,
// vectorised across pairs; (5) contacts; (6) the sums into the particles and the stress, in
// list order; (7) the record for an implicit integrator. Every pair takes the operations of a
// single loop over the list in the same order, so that the sums are the same to the bit.
template <bool Friction, bool Rotation, bool Midpoint, class Law>
[[gnu::noinline]] void ForceModel::compute_impl(const Law& law_in, const State& s, const std::vector<Vec3>& u, const std::vector<Vec3>& w,
                              const ShearState& shear, NeighbourList& nl, double spring_dt, ForceMode mode,
                              ForceResult& out, ResistanceRecord* resistance, long long step) const {
  static_assert(Friction || !Midpoint, "the midpoint rule is for the tangential springs");
  const int n = s.size();
  const double L = s.box.L;
  out.force.resize(n);
  out.torque.resize(n);
  const bool apply_lub = mode == ForceMode::all;   // drag and lubrication, applied here
  const SpringRule rule = mode == ForceMode::contacts_trapezoidal_and_record ? SpringRule::trapezoidal : SpringRule::midpoint;
  drag_forces<Rotation>(s, u, w, shear, apply_lub, out);

  const Vec3 image_velocity(shear.rate[0] * L, shear.rate[1] * L, 0.0);  // of the upper image: u_j - k_z (g L)
  const auto& pairs = nl.pairs();
  if (resistance) grow_record(*resistance, pairs.size());
  auto& springs = nl.springs();
  const Lubrication lub = lub_;   // local copies: the force stores below cannot alias them
  const Law law = law_in;
  const PairCoefficients* table = table_.data();
  PairBlock& b = block_;
  PairTally sums;
  RunningForce run;
  Mat3 sl = Mat3::Zero(), sc = Mat3::Zero();
  for (std::size_t m0 = 0; m0 < pairs.size(); m0 += detail::pair_block) {
    const std::size_t m1 = std::min(pairs.size(), m0 + detail::pair_block);
    const int nq = pairs_in_range<Friction>(b, s, pairs, m0, m1, table, species_.data(), nspecies_, lub.h_out, springs);
    block_geometry(b, nq, lub.h_in, apply_lub ? Logarithms::with : Logarithms::without);   // (2)
    if (apply_lub) block_resistances(b, nq, table);
    const int nc = velocities_and_contacts<Rotation>(b, nq, apply_lub, u, w, image_velocity);
    if (apply_lub) block_lubrication<Rotation>(b, nq);   // (4)
    // (5) Contacts: normal springs and the tangential springs with their history. A listed pair out
    // of contact forgets its spring.
    if constexpr (Friction) {
      for (int k = 0, c = 0; k < nq; ++k) {
        if (c < nc && b.contact[c] == k) ++c;
        else springs[b.m[k]].setZero();
      }
    }
    if constexpr (Midpoint) implicit_contacts<Rotation>(b, nc, law, table, springs, spring_dt, rule, sums);
    else explicit_contacts<Friction, Rotation>(b, nc, law, table, w, springs, spring_dt, sums);
    block_sums<Friction, Rotation>(b, nq, nc, apply_lub, out, run, sl, sc);
    if (resistance) record_block<Midpoint>(b, nq, nc, law, table, spring_dt, rule, *resistance, sums);
  }
  if (run.cur >= 0) {
    out.force[run.cur] = run.f;
    out.torque[run.cur] = run.t;
  }
  out.contacts = sums.contacts;
  if (resistance) {
    resistance->pairs_size = sums.nrec;
    resistance->springs_size = sums.nspr;
  }
  const double inv_v = 1.0 / s.box.volume();
  // Element by element: an Eigen product called out of line here (as GCC chooses in some builds)
  // would take the sums' addresses and keep them in memory throughout the pair loop.
  for (int e = 0; e < 9; ++e) {
    out.stress_lubrication(e) = sl(e) * inv_v;
    out.stress_contact(e) = sc(e) * inv_v;
  }
  check_forces(s, pairs, sums.worst_overlap, sums.worst_pair, max_overlap_fraction_, out, step);
}

}  // namespace shearfarm
