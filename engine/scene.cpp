#include "engine/scene.hpp"

#include <cmath>
#include <string>

namespace shearfarm {

namespace {
struct Named {
  const char* name;
  int value;
};
constexpr Named protocol_names[] = {{"ss", 0}, {"os", 1}, {"rs", 2}, {"rrs", 3}};
constexpr Named integrator_names[] = {{"explicit", 0}, {"implicit", 1}, {"inertialess", 2}};

void require(bool ok, const std::string& field, const std::string& allowed, double value) {
  if (!ok) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", value);
    throw InputError(field + " = " + buf + " is out of range: allowed " + allowed);
  }
}
}  // namespace

std::string to_string(Protocol p) { return protocol_names[static_cast<int>(p)].name; }

Protocol protocol_from_string(const std::string& s) {
  for (const auto& n : protocol_names)
    if (s == n.name) return static_cast<Protocol>(n.value);
  throw InputError("protocol = '" + s + "' is unknown: allowed ss, os, rs, rrs");
}

std::string to_string(IntegratorKind k) { return integrator_names[static_cast<int>(k)].name; }

IntegratorKind integrator_from_string(const std::string& s) {
  for (const auto& n : integrator_names)
    if (s == n.name) return static_cast<IntegratorKind>(n.value);
  throw InputError("integrator = '" + s + "' is unknown: allowed explicit, implicit, inertialess");
}

double Scene::strain_per_cycle() const {
  switch (protocol) {
    case Protocol::steady: return 1.0;
    case Protocol::oscillatory: return 4.0 * gamma0;
    case Protocol::rotary: return 2.0 * defaults::pi * gamma0;
    case Protocol::reversible_rotary: return 2.0 * theta0_value() * gamma0;
  }
  return 1.0;
}

double Scene::cycle_period() const {
  switch (protocol) {
    case Protocol::steady: return 1.0 / shear_rate;
    case Protocol::oscillatory:
    case Protocol::rotary: return 2.0 * defaults::pi / omega();
    case Protocol::reversible_rotary: return 2.0 * theta0_value() / omega();
  }
  return 1.0;
}

double Scene::time_step() const { return dt ? *dt : default_time_step(*this); }

double Scene::step_stretch() const {
  return protocol == Protocol::oscillatory ? dt_stretch.value_or(default_dt_stretch(*this)) : 1.0;
}

double default_dt_stretch(const Scene& s) {
  // Where the oscillatory rate is low the step's strain increment, and with it every pair's
  // relative displacement per step, is small: a step of c dt there moves the particles less than
  // the step dt at the peak rate. The implicit scheme takes c = defaults::dt_stretch_implicit: its
  // steady-state averages stay within their errors of the explicit references (docs/time-step.md).
  // The explicit scheme's step is set by the lubrication relaxation, whatever the rate: fixed; the
  // inertialess scheme's stretch is not studied: fixed.
  return s.integrator == IntegratorKind::implicit ? defaults::dt_stretch_implicit : 1.0;
}

double default_time_step(const Scene& s) {
  // From the dt study (docs/time-step.md; N = 200, phi = 0.5, mu = 0.5, OS gamma0 = 0.05):
  // - explicit: t_lub = m_small / (2 X^A(h_in)), the relaxation time of the closest pair of
  //   small spheres (4.4e-4 at the paper's St). The scheme stays stable up to ~2.7 t_lub, but from
  //   ~1.8 t_lub the lubrication overshoots, contacts vanish and eta* comes out 30% low; at
  //   0.9 t_lub Z is 2% low; at 0.45 t_lub (the default, 2e-4 = 2e-6 strain, the paper's step)
  //   results equal those at dt/2.
  // - implicit: in units of X^A(h_in)/kn (0.47, the relaxation time of a contact spring against
  //   the lubrication floor), dt = 0.04 X^A(h_in)/kn (0.0189 = 1.9e-4 strain, 94 explicit steps)
  //   with friction (twice that without: below).
  //   Over 0.4 strain from one state (phi 0.40-0.55, gamma0 0.05) it keeps eta* within 0.06%, Z
  //   within 0.3% and N2 within 0.2% of the explicit reference, and twice that still within
  //   0.12%, 0.5% and 0.4%; but in the sheared steady states at gamma0 = 1 (phi 0.55, mu 0.5,
  //   `shearfarm converge`, Z above 2.5) twice that loses 4-6% of eta* (3 standard errors in
  //   rotary shear), while this default stays within 1.2 standard errors.
  // - inertialess: 0.03 X^A(h_in)/kn (0.0141) with friction (twice that without: below). From
  //   one dense sheared state (N 200, phi 0.55, mu 0.5, Z 3.4, 1 strain of steady shear) eta* is
  //   173.8, 173.9, 174.9 and 171.0 at 0.0047, 0.0094, 0.0141 and 0.0189 (1-2% is the noise of
  //   decorrelated trajectories; explicit at St 0.0025: 175.9), and 167.9 at 0.0283, where the
  //   solver needs 35 iterations per step instead of 13. At OS gamma0 0.1 (`shearfarm converge`)
  //   half, once and twice the default agree to 2e-5 in eta*. docs/time-step.md.
  const double rho = s.density();
  const double m_small = 4.0 / 3.0 * defaults::pi * rho;
  const double xa_max = 6.0 * defaults::pi * 0.25 / s.h_in;   // equal unit spheres, 1/xi term
  switch (s.integrator) {
    case IntegratorKind::explicit_verlet: {
      const double t_lub = 0.5 * m_small / xa_max;
      const double t_contact = std::sqrt(0.5 * m_small / s.kn);
      return std::min(0.45 * t_lub, 0.05 * t_contact);
    }
    case IntegratorKind::implicit:
      // Without friction there is no tangential spring, whose lightly damped inertial contact
      // mode (omega dt = 1.3 at 0.04) sets the step with friction, and twice the step holds: at
      // phi 0.55 (`shearfarm converge`, mu 0) its steady-state averages are within 1.6 standard
      // errors of the explicit reference at gamma0 1, where the contact network is dense, and
      // within 0.4 at gamma0 0.1, as close as the step with friction's (1.7 and 0.5;
      // docs/time-step.md).
      return (s.mu > 0 ? 0.04 : 0.08) * xa_max / s.kn;
    case IntegratorKind::inertialess:
      // Without friction twice the step, as in the implicit scheme: at phi 0.55, mu 0 its
      // steady-state averages move by at most 1.07 combined standard errors from 0.0141 to 0.0283
      // (OS and RS, gamma0 0.1 and 1) and stay as close to the explicit references, at 1.5-1.9
      // times the strain rate (docs/time-step.md).
      return (s.mu > 0 ? 0.03 : 0.06) * xa_max / s.kn;
  }
  return 1e-4;
}

void Scene::validate() const {
  require(phi > 0.0 && phi < 0.7, "phi", "0 < phi < 0.7", phi);
  require(mu >= 0.0 && mu <= 10.0, "mu", "0 <= mu <= 10", mu);
  if (protocol != Protocol::steady)
    require(gamma0 > 0.0 && gamma0 <= 1e4, "gamma0", "0 < gamma0 <= 1e4", gamma0);
  if (theta0) {
    if (protocol != Protocol::reversible_rotary)
      throw InputError("theta0 is only allowed with protocol rrs (got protocol " + to_string(protocol) + ")");
    require(*theta0 > 0.0 && *theta0 <= 200.0 * defaults::pi, "theta0", "0 < theta0 <= 200 pi", *theta0);
  }
  require(particles >= 2 && particles <= 1000000, "particles", "2 <= particles <= 1e6", particles);
  require(radius_ratio >= 1.0 && radius_ratio <= 10.0, "radius_ratio", "1 <= radius_ratio <= 10", radius_ratio);
  require(shear_rate > 0.0, "shear_rate", "shear_rate > 0", shear_rate);
  require(stokes >= 0.0 && stokes <= 100.0, "stokes", "0 <= stokes <= 100", stokes);
  if (integrator == IntegratorKind::explicit_verlet)
    require(stokes > 0.0, "stokes", "stokes > 0 with the explicit integrator (St = 0 needs --integrator inertialess)", stokes);
  require(kn > 0.0, "kn", "kn > 0", kn);
  require(kt >= 0.0, "kt", "kt >= 0", kt);
  require(h_in > 0.0 && h_in < h_out, "h_in", "0 < h_in < h_out", h_in);
  require(h_out > 0.0 && h_out <= 2.0, "h_out", "0 < h_out <= 2", h_out);
  require(preshear_strain >= 0.0, "preshear_strain", "preshear_strain >= 0", preshear_strain);
  require(strain > 0.0, "strain", "strain > 0", strain);
  require(min_strain >= 0.0 && min_strain <= strain, "min_strain", "0 <= min_strain <= strain", min_strain);
  if (target_error) require(*target_error > 0.0 && *target_error < 1.0, "target_error", "0 < target_error < 1", *target_error);
  if (dt) require(*dt > 0.0 && std::isfinite(*dt), "dt", "dt > 0", *dt);
  if (dt_stretch) {
    require(*dt_stretch >= 1.0 && *dt_stretch <= 4.0, "dt_stretch", "1 <= dt_stretch <= 4", *dt_stretch);
    if (integrator == IntegratorKind::explicit_verlet)
      require(*dt_stretch == 1.0, "dt_stretch",
              "1 with the explicit integrator (its step is set by the lubrication relaxation, not the shear rate)", *dt_stretch);
  }
}

}  // namespace shearfarm
