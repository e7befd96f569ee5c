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
  const bool implicit_springs = mode == ForceMode::contacts_implicit_and_record;
  const bool apply_lub = mode == ForceMode::all;
  // Recording for an implicit integrator: the springs stay frozen here and their stiffness goes
  // into the record; the integrator advances them with the new velocities.
  const double implicit_dt = mode == ForceMode::contacts_implicit_and_record ? spring_dt : 0.0;
  const double advance_dt = mode == ForceMode::contacts_implicit_and_record ? 0.0 : spring_dt;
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

  // Image velocity of the upper Lees-Edwards image: u_j - k_z (g L).
  const Vec3 image_velocity(shear.rate[0] * L, shear.rate[1] * L, 0.0);
  const auto& pairs = nl.pairs();
  auto& springs = nl.springs();
  double worst_overlap = 0;
  int worst_pair = -1;
  Mat3 sl = Mat3::Zero(), sc = Mat3::Zero();
  for (std::size_t m = 0; m < pairs.size(); ++m) {
    const int i = pairs[m].i, j = pairs[m].j;
    int kz;
    const Vec3 r = s.box.min_image(s.pos[i], s.pos[j], kz);
    const PairCoefficients& c = coefficients(i, j);
    const double reach = c.sum + lub_.h_out;
    const double d2 = r.squaredNorm();
    if (d2 >= reach * reach) {
      if constexpr (Friction) springs[m].setZero();
      continue;
    }
    const double d = std::sqrt(d2);
    const Vec3 nrm = r / d;
    const double h = d - c.sum;
    const Vec3 v = u[i] - u[j] + static_cast<double>(kz) * image_velocity;
    const Resistance res = lub_.resistance(c, h);
    if (apply_lub) {
      Vec3 Fi, Ti, Tj;
      Lubrication::apply<Rotation>(res, nrm, v, Rotation ? w[i] : Vec3::Zero().eval(), Rotation ? w[j] : Vec3::Zero().eval(), Fi, Ti, Tj);
      out.force[i] += Fi;
      out.force[j] -= Fi;
      if constexpr (Rotation) {
        out.torque[i] += Ti;
        out.torque[j] += Tj;
      }
      sl.noalias() += Fi * r.transpose();
    }
    if (resistance) resistance->push_back({i, j, kz, nrm, r, res, Resistance{}, -1, h});
    // (`contact` and `spring` are filled below when the pair touches and the springs are implicit.)
    if (h < 0.0) {
      ++out.contacts;
      const double frac = -h / std::min(c.a_i, c.a_j);
      if (frac > worst_overlap) {
        worst_overlap = frac;
        worst_pair = static_cast<int>(m);
      }
      Vec3 Fc = contact_.normal_force(nrm, h);
      if (resistance && implicit_springs) {
        ResistancePair& rec = resistance->back();
        rec.contact = static_cast<int>(m);
        rec.spring.xa = implicit_dt * contact_.kn;
      }
      if constexpr (Friction) {
        Vec3 slip = v;
        if constexpr (Rotation) slip += (c.a_i * w[i] + c.a_j * w[j]).cross(nrm);
        const Vec3 Ft = contact_.tangential_force(nrm, h, slip, advance_dt, springs[m]);
        if (resistance && implicit_springs && !contact_.sliding(h, springs[m])) {
          // A sticking spring: F_t = -kt xi(n+1), xi(n+1) = xi(n) + dt slip(u), slip = v_t + (a_i w_i + a_j w_j) x n.
          Resistance& k = resistance->back().spring;
          const double kt = implicit_dt * contact_.kt;
          k.ya = kt;
          k.yb_ii = -kt * c.a_i;
          k.yb_ji = -kt * c.a_j;
          k.yc_ii = kt * c.a_i * c.a_i;
          k.yc_jj = kt * c.a_j * c.a_j;
          k.yc_ij = kt * c.a_i * c.a_j;
        }
        Fc += Ft;
        if constexpr (Rotation) {
          const Vec3 nxF = nrm.cross(Ft);
          out.torque[i] += c.a_i * nxF;
          out.torque[j] += c.a_j * nxF;
        }
      }
      out.force[i] += Fc;
      out.force[j] -= Fc;
      sc.noalias() += Fc * r.transpose();
    } else if constexpr (Friction) {
      springs[m].setZero();   // a contact that separates forgets its history
    }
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
