#include "sweep/stability.hpp"

#include <cmath>

#include "engine/forces.hpp"
#include "engine/simulation.hpp"

namespace shearfarm {

std::vector<StabilityCase> stability_cases(bool full) {
  const int n = full ? 500 : 60;
  auto base = [&](const std::string& name, IntegratorKind k = IntegratorKind::implicit) {
    Scene s;
    s.protocol = Protocol::oscillatory;
    s.phi = 0.5;
    s.mu = 0.5;
    s.gamma0 = 0.5;
    s.particles = n;
    s.integrator = k;
    s.strain = 1e3;   // the budget, not the strain, ends a case
    return StabilityCase{name, s};
  };
  std::vector<StabilityCase> v;
  { auto c = base("phi = 0.60"); c.scene.phi = 0.60; v.push_back(c); }
  { auto c = base("mu = 1"); c.scene.mu = 1.0; v.push_back(c); }
  { auto c = base("gamma0 = 0.01"); c.scene.gamma0 = 0.01; v.push_back(c); }
  { auto c = base("gamma0 = 20 (rs)"); c.scene.gamma0 = 20; c.scene.protocol = Protocol::rotary; v.push_back(c); }
  { auto c = base("kn = 1e3"); c.scene.kn = 1e3; c.scene.kt = 2.0 / 7.0 * 1e3; v.push_back(c); }
  { auto c = base("kn = 1e6 (explicit)", IntegratorKind::explicit_verlet); c.scene.kn = 1e6; c.scene.kt = 2.0 / 7.0 * 1e6; v.push_back(c); }
  { auto c = base("h_in = 1e-4"); c.scene.h_in = 1e-4; v.push_back(c); }
  { auto c = base("St = 1e-4 (implicit)"); c.scene.stokes = 1e-4; v.push_back(c); }
  { auto c = base("St = 1 (explicit)", IntegratorKind::explicit_verlet); c.scene.stokes = 1.0; v.push_back(c); }
  { auto c = base("St = 0 (inertialess)", IntegratorKind::inertialess); c.scene.stokes = 0.0; v.push_back(c); }
  {
    // The largest default dt is the implicit one without friction (its oscillatory steps stretch
    // to twice it at the reversals): the explicit scheme must refuse it cleanly, and the implicit
    // ones take it with friction too.
    Scene implicit_scene = base("x").scene;
    implicit_scene.mu = 0.0;
    const double dt = default_time_step(implicit_scene);
    for (IntegratorKind k : {IntegratorKind::explicit_verlet, IntegratorKind::implicit, IntegratorKind::inertialess}) {
      auto c = base("largest default dt, " + to_string(k), k);
      c.scene.dt = dt;
      if (k == IntegratorKind::inertialess) c.scene.stokes = 0.0;
      v.push_back(c);
    }
  }
  {
    // The inertialess scheme's trapezoidal springs far beyond the contact relaxation time R/kt.
    auto c = base("16 x default dt (inertialess)", IntegratorKind::inertialess);
    c.scene.stokes = 0.0;
    c.scene.dt = 16.0 * default_time_step(c.scene);
    v.push_back(c);
  }
  { auto c = base("N = 50"); c.scene.particles = 50; v.push_back(c); }
  { auto c = base(full ? "N = 4000" : "N = 1000"); c.scene.particles = full ? 4000 : 1000; v.push_back(c); }
  return v;
}

StabilityOutcome run_stability_case(const StabilityCase& c, double seconds) {
  StabilityOutcome o;
  o.name = c.name;
  try {
    Simulation sim(c.scene);
    sim.advance(seconds);
    const State& s = sim.state();
    for (int i = 0; i < s.size(); ++i)
      if (!s.pos[i].allFinite() || !s.vel[i].allFinite() || !s.spin[i].allFinite())
        throw InstabilityError("non-finite state of particle " + std::to_string(i) + " at step " + std::to_string(sim.steps()));
    o.steps = sim.steps();
    o.strain = sim.elapsed_time() * c.scene.shear_rate;   // time at the peak rate (stretched steps vary)
    o.wall_seconds = sim.wall_seconds();
    if (!sim.cycles().empty()) {
      o.eta_star = sim.cycles().back().eta_star.total;
      o.Z = sim.cycles().back().Z;
      if (!std::isfinite(o.eta_star) || !std::isfinite(o.Z)) throw InstabilityError("non-finite eta* or Z at the cycle end");
    }
    o.completed = true;
  } catch (const InstabilityError& e) {
    o.error = e.what();
  }
  return o;
}

}  // namespace shearfarm
