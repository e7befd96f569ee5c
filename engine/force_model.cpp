#include "engine/force_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace shearfarm {

ForceModel::ForceModel(const Scene& scene, const State& state)
    : lub_{scene.h_in, scene.h_out},
      contact_{scene.kn, scene.kt, scene.mu},
      friction_(scene.mu > 0.0 && scene.kt > 0.0),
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

// Distance, unit normal, gap, xi and -ln(xi) of n pairs from their separations (as
// Lubrication::resistance does for one pair), in two loops so that the first vectorises.
void pair_geometry(std::size_t n, const double* __restrict rx, const double* __restrict ry, const double* __restrict rz,
                   const double* __restrict d2, const double* __restrict sum, const double* __restrict two_over_sum,
                   double h_in, double* __restrict nx, double* __restrict ny, double* __restrict nz,
                   double* __restrict h, double* __restrict xi, double* __restrict lg) {
  for (std::size_t k = 0; k < n; ++k) {
    const double d = std::sqrt(d2[k]);
    nx[k] = rx[k] / d;
    ny[k] = ry[k] / d;
    nz[k] = rz[k] / d;
    h[k] = d - sum[k];
    xi[k] = two_over_sum[k] * std::max(h[k], h_in);
  }
  for (std::size_t k = 0; k < n; ++k) lg[k] = -std::log(xi[k]);
}

}  // namespace

void ForceModel::InRange::resize(std::size_t n) {
  if (m.size() >= n) return;   // grow only
  for (auto* a : {&m, &kz, &coef}) a->resize(n);
  for (auto* a : {&rx, &ry, &rz, &d2, &sum, &two_over_sum, &nx, &ny, &nz, &h, &xi, &lg}) a->resize(n);
}

void ForceModel::compute(const State& s, const std::vector<Vec3>& u, const std::vector<Vec3>& w,
                         const ShearState& shear, NeighbourList& nl, double spring_dt, ForceMode mode,
                         ForceResult& out, std::vector<ResistancePair>* resistance, long long step) const {
  if (friction_) {
    if (rotation_) compute_impl<true, true>(s, u, w, shear, nl, spring_dt, mode, out, resistance, step);
    else compute_impl<true, false>(s, u, w, shear, nl, spring_dt, mode, out, resistance, step);
  } else {
    if (rotation_) compute_impl<false, true>(s, u, w, shear, nl, spring_dt, mode, out, resistance, step);
    else compute_impl<false, false>(s, u, w, shear, nl, spring_dt, mode, out, resistance, step);
  }
}

template <bool Friction, bool Rotation>
void ForceModel::compute_impl(const State& s, const std::vector<Vec3>& u, const std::vector<Vec3>& w,
                              const ShearState& shear, NeighbourList& nl, double spring_dt, ForceMode mode,
                              ForceResult& out, std::vector<ResistancePair>* resistance, long long step) const {
  const int n = s.size();
  const double L = s.box.L;
  out.force.resize(n);
  out.torque.resize(n);
  out.stress_lubrication.setZero();
  out.stress_contact.setZero();
  out.contacts = 0;
  const bool drag = mode == ForceMode::all;
  const bool apply_lub = mode == ForceMode::all;
  // Recording for an implicit integrator: the springs stay frozen here and their stiffness goes
  // into the record; the integrator advances them with the new velocities.
  const double implicit_dt = mode == ForceMode::contacts_and_record ? spring_dt : 0.0;
  const double advance_dt = mode == ForceMode::contacts_and_record ? 0.0 : spring_dt;
  if (resistance) resistance->clear();

  // One-body drag.
  const Vec3 w_inf = flow_spin(shear);
  for (int i = 0; i < n; ++i) {
    if (drag) {
      out.force[i] = StokesDrag::force(s.radius[i], u[i], flow_velocity(shear, s.pos[i].z(), L));
      out.torque[i] = Rotation ? StokesDrag::torque(s.radius[i], w[i], w_inf) : Vec3::Zero();
    } else {
      out.force[i].setZero();
      out.torque[i].setZero();
    }
  }

  // The pair loop runs in three passes over the listed pairs, each a tight loop: (1) minimum
  // images, keeping the pairs within range; (2) distances, normals, gaps and the logarithms of
  // the lubrication resistances, free of branches so that the square roots, divisions and log
  // calls of successive pairs overlap; (3) the forces, accumulated in list order. Every pair
  // takes the operations of the single-loop formulation in the same order, so the sums are
  // the same to the bit.
  const Vec3 image_velocity(shear.rate[0] * L, shear.rate[1] * L, 0.0);  // of the upper image: u_j - k_z (g L)
  const auto& pairs = nl.pairs();
  auto& springs = nl.springs();
  const Box box = s.box;   // local copies: the force stores below cannot alias them
  const Lubrication lub = lub_;
  const Contact contact = contact_;
  const PairCoefficients* table = table_.data();
  const int* species = species_.data();
  const int ns = nspecies_;

  // (1) Minimum images; pairs beyond range are dropped (and a friction spring forgets them).
  InRange& q = near_;
  q.resize(pairs.size());
  std::size_t nq = 0;
  for (std::size_t m = 0; m < pairs.size(); ++m) {
    const int i = pairs[m].i, j = pairs[m].j;
    int kz;
    const Vec3 r = box.min_image(s.pos[i], s.pos[j], kz);
    const int ci = species[i] * ns + species[j];
    const PairCoefficients& c = table[ci];
    const double reach = c.sum + lub.h_out;
    const double d2 = r.squaredNorm();
    if (d2 >= reach * reach) {
      if constexpr (Friction) springs[m].setZero();
      continue;
    }
    q.m[nq] = static_cast<int>(m);
    q.kz[nq] = kz;
    q.coef[nq] = ci;
    q.rx[nq] = r.x();
    q.ry[nq] = r.y();
    q.rz[nq] = r.z();
    q.d2[nq] = d2;
    q.sum[nq] = c.sum;
    q.two_over_sum[nq] = c.two_over_sum;
    ++nq;
  }

  // (2) Geometry and logarithms of the pairs in range.
  pair_geometry(nq, q.rx.data(), q.ry.data(), q.rz.data(), q.d2.data(), q.sum.data(), q.two_over_sum.data(), lub.h_in,
                q.nx.data(), q.ny.data(), q.nz.data(), q.h.data(), q.xi.data(), q.lg.data());

  // (3) Forces. The running force and torque of the current first particle i stay in registers:
  // the list is sorted by (i, j), so that while i repeats no other pair touches them and the
  // sums are those of accumulating in memory (for any list order they remain correct).
  double worst_overlap = 0;
  int worst_pair = -1;
  Mat3 sl = Mat3::Zero(), sc = Mat3::Zero();
  int cur = -1;
  Vec3 f_cur = Vec3::Zero(), t_cur = Vec3::Zero();
  for (std::size_t k = 0; k < nq; ++k) {
    const int m = q.m[k];
    const int i = pairs[m].i, j = pairs[m].j;
    if (i != cur) {
      if (cur >= 0) {
        out.force[cur] = f_cur;
        out.torque[cur] = t_cur;
      }
      cur = i;
      f_cur = out.force[i];
      t_cur = out.torque[i];
    }
    const int kz = q.kz[k];
    const PairCoefficients& c = table[q.coef[k]];
    const Vec3 r(q.rx[k], q.ry[k], q.rz[k]);
    const Vec3 nrm(q.nx[k], q.ny[k], q.nz[k]);
    const double h = q.h[k];
    const Vec3 v = u[i] - u[j] + static_cast<double>(kz) * image_velocity;
    const Resistance res = Lubrication::resistance_at(c, q.xi[k], q.lg[k]);
    if (apply_lub) {
      Vec3 Fi, Ti, Tj;
      Lubrication::apply<Rotation>(res, nrm, v, Rotation ? w[i] : Vec3::Zero().eval(), Rotation ? w[j] : Vec3::Zero().eval(), Fi, Ti, Tj);
      f_cur += Fi;
      out.force[j] -= Fi;
      if constexpr (Rotation) {
        t_cur += Ti;
        out.torque[j] += Tj;
      }
      sl.noalias() += Fi * r.transpose();
    }
    if (resistance) resistance->push_back({i, j, kz, nrm, r, res, Resistance{}, -1, h});
    if (h < 0.0) {
      ++out.contacts;
      const double frac = -h / std::min(c.a_i, c.a_j);
      if (frac > worst_overlap) {
        worst_overlap = frac;
        worst_pair = m;
      }
      Vec3 Fc = contact.normal_force(nrm, h);
      if (resistance) {
        ResistancePair& rec = resistance->back();
        rec.contact = m;
        rec.spring.xa = implicit_dt * contact.kn;
      }
      if constexpr (Friction) {
        Vec3 slip = v;
        if constexpr (Rotation) slip += (c.a_i * w[i] + c.a_j * w[j]).cross(nrm);
        const Vec3 Ft = contact.tangential_force(nrm, h, slip, advance_dt, springs[m]);
        if (resistance && !contact.sliding(h, springs[m])) {
          // A sticking spring: F_t = -kt xi(n+1), xi(n+1) = xi(n) + dt slip(u), slip = v_t + (a_i w_i + a_j w_j) x n.
          Resistance& kr = resistance->back().spring;
          const double kt = implicit_dt * contact.kt;
          kr.ya = kt;
          kr.yb_ii = -kt * c.a_i;
          kr.yb_ji = -kt * c.a_j;
          kr.yc_ii = kt * c.a_i * c.a_i;
          kr.yc_jj = kt * c.a_j * c.a_j;
          kr.yc_ij = kt * c.a_i * c.a_j;
        }
        Fc += Ft;
        if constexpr (Rotation) {
          const Vec3 nxF = nrm.cross(Ft);
          t_cur += c.a_i * nxF;
          out.torque[j] += c.a_j * nxF;
        }
      }
      f_cur += Fc;
      out.force[j] -= Fc;
      sc.noalias() += Fc * r.transpose();
    } else if constexpr (Friction) {
      springs[m].setZero();   // a contact that separates forgets its history
    }
  }
  if (cur >= 0) {
    out.force[cur] = f_cur;
    out.torque[cur] = t_cur;
  }
  const double inv_v = 1.0 / s.box.volume();
  out.stress_lubrication = sl * inv_v;
  out.stress_contact = sc * inv_v;

  if (worst_overlap > max_overlap_fraction_) {
    const auto& p = pairs[worst_pair];
    throw InstabilityError("overlap " + std::to_string(worst_overlap) + " of the smaller radius (allowed " +
                           std::to_string(max_overlap_fraction_) + ") between particles " + std::to_string(p.i) +
                           " and " + std::to_string(p.j) + " at step " + std::to_string(step) + ", strain (" +
                           std::to_string(s.strain[0]) + ", " + std::to_string(s.strain[1]) + ")");
  }
  for (int i = 0; i < n; ++i)
    if (!out.force[i].allFinite() || !out.torque[i].allFinite())
      throw InstabilityError("non-finite force on particle " + std::to_string(i) + " at step " + std::to_string(step) +
                             ", strain (" + std::to_string(s.strain[0]) + ", " + std::to_string(s.strain[1]) + ")");
}

}  // namespace shearfarm
