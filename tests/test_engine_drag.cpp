// Stokes drag and the explicit integrator: a lone sphere released at rest in steady shear relaxes
// to the local fluid velocity and spin with the Stokes times tau = m/(6 pi eta0 a) and
// tau_rot = I/(8 pi eta0 a^3) (DESIGN.md §1).
#include <catch2/catch.hpp>

#include <cmath>

#include "engine/force_model.hpp"
#include "engine/integrator.hpp"
#include "engine/neighbours.hpp"
#include "engine/protocol.hpp"
#include "engine/scene.hpp"
#include "engine/state.hpp"
#include "stepping.hpp"

using namespace shearfarm;

namespace {

constexpr double pi = 3.14159265358979323846;

State lone_sphere(double a, double z_offset) {
  // The test sphere at height L/2 + z_offset, a partner far away (no pair within range).
  return state_at_rest(40.0, {Vec3(10.0, 10.0, 20.0 + z_offset), Vec3(30.0, 30.0, 5.0)}, {a, 1.0});
}

struct Sample {
  double t, uy, ux, uz, wx, wy, wz;
};

// Steps the explicit integrator and samples the test sphere's velocity and spin at the given
// step counts.
std::vector<Sample> relax(const Scene& scene, double a, double z_offset, double dt, const std::vector<long long>& at) {
  State s = lone_sphere(a, z_offset);
  Stepper run(scene, s, IntegratorKind::explicit_verlet, dt, true);
  std::vector<Sample> out;
  for (long long target : at) {
    while (run.ctx.step < target) run.step();
    out.push_back({s.time, s.vel[0].y(), s.vel[0].x(), s.vel[0].z(), s.spin[0].x(), s.spin[0].y(), s.spin[0].z()});
  }
  REQUIRE(run.neighbours.pairs().empty());
  return out;
}

}  // namespace

TEST_CASE("a sphere released at rest relaxes to the local flow with the Stokes times", "[engine][drag]") {
  const Scene scene;   // St = 1e-2, gdot = 1e-2: rho = 1
  const double gdot = scene.shear_rate, rho = scene.density();
  for (double a : {1.0, 1.4}) {
    const double z_offset = 10.0;   // U_inf = gdot (z - L/2) e_y = 0.1 e_y
    const double m = 4.0 / 3.0 * pi * a * a * a * rho;
    const double tau = m / (6 * pi * a);
    const double tau_rot = 0.4 * m * a * a / (8 * pi * a * a * a);
    // One step size resolving both times (tau_rot = 0.3 tau): dt = tau_rot / 1000.
    const double dt = tau_rot / 1000;
    const double U = gdot * z_offset, W = -0.5 * gdot;
    std::vector<long long> at;
    for (double k : {1.0, 2.0, 5.0}) at.push_back(std::llround(k * tau / dt));
    for (double k : {1.0, 2.0, 5.0}) at.push_back(std::llround(k * tau_rot / dt));
    std::sort(at.begin(), at.end());
    const auto samples = relax(scene, a, z_offset, dt, at);
    // Accuracy of the scheme. For a linear drag the modified velocity-Verlet (predicted
    // velocity with lambda = 1/2, acceleration carried to the next step) advances the velocity
    // defect by exactly (1 - dt/tau) per step after the first: first order, not second. Its
    // error in 1 - exp(-t/tau) is (t/tau) exp(-t/tau) (dt/2tau) / (1 - exp(-t/tau)), at most
    // (dt/2tau) * 0.58 = 2.9e-4 at t = tau for dt = tau/1000 (and 1.5e-4 for the translation
    // here, dt = 0.3 tau/1000). 1e-3 relative has a factor >3 margin; a wrong drag coefficient
    // or mass (an O(1) change of tau) misses by two orders.
    for (const Sample& x : samples) {
      const double expect_u = U * (1 - std::exp(-x.t / tau));
      const double expect_w = W * (1 - std::exp(-x.t / tau_rot));
      INFO("a " << a << " t/tau " << x.t / tau << " t/tau_rot " << x.t / tau_rot);
      CHECK(std::abs(x.uy - expect_u) <= 1e-3 * std::abs(expect_u));
      CHECK(std::abs(x.wx - expect_w) <= 1e-3 * std::abs(expect_w));
      // Nothing drives the other components: they stay exactly zero.
      CHECK(x.ux == 0.0);
      CHECK(x.uz == 0.0);
      CHECK(x.wy == 0.0);
      CHECK(x.wz == 0.0);
    }
  }
}

TEST_CASE("the velocity relaxation error falls at least linearly with dt", "[engine][drag]") {
  // Convergence, whatever the order: halving dt must at least halve the error at t = tau. The
  // scheme is first order for velocity-dependent forces (see above): the ratio is 2 to within
  // O(dt); a second-order scheme would give 4. Anything below 1.9 means the scheme does not
  // converge to the Stokes solution.
  const Scene scene;
  const double a = 1.0, rho = scene.density();
  const double m = 4.0 / 3.0 * pi * a * a * a * rho, tau = m / (6 * pi * a);
  const double U = scene.shear_rate * 10.0;
  double err[2];
  for (int k = 0; k < 2; ++k) {
    const long long steps = 200LL << k;
    const auto x = relax(scene, a, 10.0, tau / static_cast<double>(steps), {steps});
    err[k] = std::abs(x[0].uy - U * (1 - std::exp(-x[0].t / tau)));
  }
  INFO("error dt = tau/200: " << err[0] << ", tau/400: " << err[1]);
  CHECK(err[0] / err[1] >= 1.9);
  // And the error constant is that of a consistent scheme: below (dt/tau) U at t = tau.
  CHECK(err[0] <= U / 200);
}
