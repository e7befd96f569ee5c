#pragma once
// Per-cycle rheology from the stress history (DESIGN.md §3; paper §2.1):
// OS: first Fourier harmonic of sigma_yz (eta' in phase with the rate, eta'' with the strain);
// RS/RRS: rotating frame, eta' = <sigma'_fg>/(gamma0 omega), eta'' = -<sigma'_vg>/(gamma0 omega);
// SS: sigma_yz / gdot. N1 = sigma'_ff - sigma'_gg, N2 = sigma'_gg - sigma'_vv, over eta0 gdot.
#include <array>

#include "engine/forces.hpp"
#include "engine/protocol.hpp"
#include "engine/results.hpp"

namespace shearfarm {

// Stress components in the frame of the instantaneous flow f = (sin a, cos a, 0), gradient z and
// vorticity v = (cos a, -sin a, 0) (paper eq. 2.8, appendix C).
struct RotatedStress {
  double ff, gg, vv, fg, vg;
};
RotatedStress rotate_stress(const Mat3& sigma, double flow_angle);

// The imposed part of the stress, 2 eta0 (1 + 2.5 phi) E_inf (DESIGN.md §1; paper eq. 2.5 with
// the single-body stresslets summed).
Mat3 imposed_stress(const ShearState& shear, double phi);

class CycleAccumulator {
 public:
  CycleAccumulator() = default;
  CycleAccumulator(Protocol p, double gamma0, double omega, double shear_rate);

  // One sample of duration dt (rectangle rule: exact for band-limited periodic signals sampled
  // uniformly over whole cycles).
  void add(const Mat3& sigma_hydro, const Mat3& sigma_contact, const ShearState& shear, double z, double dt);

  // The cycle's rheology over the accumulated time; resets the sums.
  CycleRecord finish();

  // Raw state, for checkpoints.
  static constexpr int parts = 3;   // total, hydro, contact
  std::array<double, 4 * parts + 2> sums{};   // eta', eta'', N1, N2 per part; Z; time

 private:
  Protocol protocol_ = Protocol::steady;
  double gamma0_ = 1, omega_ = 0, gdot_ = 1;
};

}  // namespace shearfarm
