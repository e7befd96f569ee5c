#include "engine/protocol.hpp"

#include <cmath>

namespace shearfarm {

ShearProtocol::ShearProtocol(const Scene& scene, bool preshear)
    : kind_(preshear ? Protocol::steady : scene.protocol),
      gdot_(scene.shear_rate),
      gamma0_(scene.gamma0),
      omega_(kind_ == Protocol::steady ? 0.0 : scene.omega()),
      period_(preshear ? 1.0 / scene.shear_rate : scene.cycle_period()) {}

ShearState ShearProtocol::at(double t) const {
  ShearState s;
  switch (kind_) {
    case Protocol::steady:
      s.rate = {0.0, gdot_};
      s.strain = {0.0, gdot_ * t};
      break;
    case Protocol::oscillatory: {
      const double wt = omega_ * t;
      s.rate = {0.0, gdot_ * std::cos(wt)};
      s.strain = {0.0, gamma0_ * std::sin(wt)};
      s.phase = wt;
      break;
    }
    case Protocol::rotary: {
      const double wt = omega_ * t;
      s.rate = {gdot_ * std::sin(wt), gdot_ * std::cos(wt)};
      s.strain = {gamma0_ * (1.0 - std::cos(wt)), gamma0_ * std::sin(wt)};
      s.flow_angle = wt;
      s.phase = wt;
      break;
    }
    case Protocol::reversible_rotary: {
      // Rotary shear until the direction has turned theta0, then the exact reverse:
      // gamma(T - t) = gamma(t), g(t) = -g(T - t), flow angle pi + omega (T - t) (appendix C).
      const double n = std::floor(t / period_);
      const double tc = t - n * period_;
      const bool forward = tc < 0.5 * period_;
      const double a = omega_ * (forward ? tc : period_ - tc);
      const double sign = forward ? 1.0 : -1.0;
      s.rate = {sign * gdot_ * std::sin(a), sign * gdot_ * std::cos(a)};
      s.strain = {gamma0_ * (1.0 - std::cos(a)), gamma0_ * std::sin(a)};
      s.flow_angle = forward ? a : a + 3.14159265358979323846;
      s.phase = omega_ * tc;
      break;
    }
  }
  return s;
}

ShearState ShearProtocol::at(double t, double before, double after) const {
  ShearState s = at(t);
  const ShearState a = at(t - before), b = at(t + after);
  const double w = before + after;
  if (w > 0)
    for (int k = 0; k < 2; ++k) s.rate[k] = (b.strain[k] - a.strain[k]) / w;
  return s;
}

}  // namespace shearfarm
