#pragma once
// The imposed shear-rate vector g(t) = (gdot_xz, gdot_yz) of each protocol, its exactly
// integrated strain and the rotating-frame angle (DESIGN.md §2; paper §2 and appendix C).
#include <array>

#include "engine/scene.hpp"

namespace shearfarm {

struct ShearState {
  std::array<double, 2> rate{0, 0};    // (gdot_xz, gdot_yz)
  std::array<double, 2> strain{0, 0};  // integral of rate since the phase started
  double flow_angle = 0;               // flow direction f = (sin a, cos a, 0); vorticity (cos a, -sin a, 0)
  double phase = 0;                    // omega t within the cycle (OS Fourier analysis)
};

class ShearProtocol {
 public:
  // preshear = true gives steady shear in y whatever the scene's protocol.
  ShearProtocol(const Scene& scene, bool preshear);
  ShearState at(double t) const;
  // The state at t with the rate replaced by the mean rate over [t - before, t + after], the
  // strain increment divided by the window. Integrators sample the imposed flow with it, so that
  // a step point on a jump of the rate (RRS reverses abruptly at T/2 and T) takes the mean of
  // both sides instead of one of them by round-off, and the affine motion integrates exactly.
  ShearState at(double t, double before, double after) const;
  double period() const { return period_; }
  Protocol kind() const { return kind_; }
  bool rotates() const { return kind_ == Protocol::rotary || kind_ == Protocol::reversible_rotary; }
  bool has_x_shear() const { return rotates(); }   // OS and SS carry no x shift (DESIGN.md §5)

 private:
  Protocol kind_;
  double gdot_, gamma0_, omega_, period_;
};

}  // namespace shearfarm
