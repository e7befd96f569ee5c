// DESIGN.md §5: the compile-time specialisations of the pair loop (frictionless / friction,
// with / without rotation) must give the answer of the general path wherever their physics
// coincide.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "engine/force_model.hpp"
#include "engine/neighbours.hpp"
#include "engine/protocol.hpp"
#include "engine/scene.hpp"
#include "engine/simulation.hpp"
#include "engine/state.hpp"

using namespace shearfarm;

namespace {

// A dense random state compressed by 0.5% (so that many pairs overlap, by up to ~1% of a
// radius), with random velocities and spins so that lubrication, contacts and slip all act.
State dense_state(std::uint64_t seed, bool spins) {
  State s = random_state(200, 0.5, 1.4, seed);
  const double f = 0.995;
  s.box.L *= f;
  for (auto& p : s.pos) p *= f;
  std::mt19937_64 g(seed + 100);
  std::normal_distribution<double> nd(0.0, 0.05);
  for (auto& v : s.vel) v = Vec3(nd(g), nd(g), nd(g));
  for (auto& w : s.spin) w = spins ? Vec3(nd(g), nd(g), nd(g)) : Vec3::Zero();
  return s;
}

ShearState some_shear() {
  ShearState sh;
  sh.rate = {0.004, -0.009};
  return sh;
}

struct Forces {
  ForceResult out;
  std::vector<Vec3> springs;
};

// Several successive calls with spring_dt > 0, so that springs are created, grow and are capped.
Forces run(const Scene& sc, const State& s, int calls) {
  ForceModel fm(sc, s);
  NeighbourList nl(sc.h_out, defaults::neighbour_skin, fm.friction());
  nl.update(s, true);
  Forces f;
  for (int k = 0; k < calls; ++k)
    fm.compute(s, s.vel, s.spin, some_shear(), nl, 1e-3, ForceMode::all, f.out, nullptr, k);
  f.springs = nl.springs();
  return f;
}

double max_norm(const std::vector<Vec3>& v) {
  double m = 0;
  for (const auto& x : v) m = std::max(m, x.norm());
  return m;
}
double max_diff(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  double m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).norm());
  return m;
}

}  // namespace

// Tolerance 1e-12 relative to the largest force: both paths add the same terms in the same order;
// the friction path adds tangential forces and torques of at most mu kn |h| = 1e-100 * 1e4 * 0.01,
// which vanish against O(1) sums (the expectation is bitwise equality; 1e-12 allows for a
// compiler contracting the two instantiations differently). mu = 1e-100 rather than 1e-300: the
// capped spring is then ~1e-100, whose squared norm does not underflow (with 1e-300 the spring,
// ~1e-303, has xi.norm() == 0 in double precision, which the engine survives since it re-caps on
// the next increment, but which would make the spring checks below meaningless).
TEST_CASE("frictionless path equals the friction path with a vanishing Coulomb cap", "[engine][reduced-path]") {
  for (std::uint64_t seed : {1u, 2u}) {
    const State s = dense_state(seed, true);
    Scene a;
    a.mu = 0.0;
    Scene b = a;
    b.mu = 1e-100;
    REQUIRE_FALSE(ForceModel(a, s).friction());
    REQUIRE(ForceModel(b, s).friction());
    const Forces fa = run(a, s, 3), fb = run(b, s, 3);
    INFO("seed " << seed << ", contacts " << fa.out.contacts);
    REQUIRE(fa.out.contacts > 50);   // the comparison exercises many contacts
    CHECK(fa.out.contacts == fb.out.contacts);
    const double F = max_norm(fa.out.force), T = max_norm(fa.out.torque);
    CHECK(max_diff(fa.out.force, fb.out.force) <= 1e-12 * F);
    CHECK(max_diff(fa.out.torque, fb.out.torque) <= 1e-12 * T);
    const double S = fa.out.stress_lubrication.norm() + fa.out.stress_contact.norm();
    CHECK((fa.out.stress_lubrication - fb.out.stress_lubrication).norm() <= 1e-12 * S);
    CHECK((fa.out.stress_contact - fb.out.stress_contact).norm() <= 1e-12 * S);
    // A frictionless scene keeps no tangential history (DESIGN.md §5); the friction scene does,
    // its springs held at the (vanishing) cap.
    CHECK(fa.springs.empty());
    REQUIRE(fb.springs.size() > 0);
    double worst = 0;
    for (const auto& x : fb.springs) worst = std::max(worst, x.norm());
    CHECK(worst > 0);
    CHECK(worst * b.kt <= 1e-100 * b.kn * 0.1 * 1.4);   // cap mu kn |h| with |h| <= 10% of a radius
  }
}

TEST_CASE("the no-rotation path gives the forces and stress of the rotation path when nothing spins", "[engine][reduced-path]") {
  for (double mu : {0.0, 0.5}) {
    const State s = dense_state(3, false);
    Scene a;
    a.mu = mu;
    a.rotation = true;
    Scene b = a;
    b.rotation = false;
    const Forces fa = run(a, s, 3), fb = run(b, s, 3);
    INFO("mu " << mu);
    // With w = 0 the rotation path adds Y^B (w x n) = 0 to the forces and (a w) x n = 0 to the
    // slip: forces, springs and stresses coincide; only torques exist in one path alone.
    const double F = max_norm(fa.out.force);
    CHECK(max_diff(fa.out.force, fb.out.force) <= 1e-12 * F);
    const double S = fa.out.stress_lubrication.norm() + fa.out.stress_contact.norm();
    CHECK((fa.out.stress_lubrication - fb.out.stress_lubrication).norm() <= 1e-12 * S);
    CHECK((fa.out.stress_contact - fb.out.stress_contact).norm() <= 1e-12 * S);
    CHECK(max_norm(fa.out.torque) > 0);
    CHECK(max_norm(fb.out.torque) == 0.0);
    if (mu > 0) CHECK(max_diff(fa.springs, fb.springs) <= 1e-12 * max_norm(fa.springs));
  }
}

TEST_CASE("a frictionless run and a run with a vanishing Coulomb cap follow the same trajectory", "[engine][reduced-path]") {
  // The whole step (integrator, neighbour rebuilds, spring bookkeeping) on the two paths: a dense
  // sheared suspension for 4096 explicit steps, long enough for contacts to form and break.
  // Trajectories of a dense suspension diverge exponentially, so any difference larger than
  // round-off would be amplified; 1e-9 relative after 4096 steps leaves room only for round-off
  // differences of the two instantiations.
  Scene a;
  a.integrator = IntegratorKind::explicit_verlet;
  a.protocol = Protocol::oscillatory;
  a.gamma0 = 0.05;
  a.particles = 60;
  a.phi = 0.5;
  a.seed = 5;
  a.preshear_strain = 0;
  a.strain = 1;
  a.mu = 0.0;
  Scene b = a;
  b.mu = 1e-100;
  Simulation sa(a), sb(b);
  for (int k = 0; k < 4; ++k) {
    sa.advance(0.0);   // returns after 1024 steps (the budget is checked every 1024)
    sb.advance(0.0);
  }
  REQUIRE(sa.steps() == 4096);
  REQUIRE(sb.steps() == 4096);
  const State &xa = sa.state(), &xb = sb.state();
  CHECK(max_diff(xa.pos, xb.pos) <= 1e-9 * xa.box.L);
  CHECK(max_diff(xa.vel, xb.vel) <= 1e-9 * max_norm(xa.vel));
  CHECK(max_diff(xa.spin, xb.spin) <= 1e-9 * max_norm(xa.spin));
  CHECK(xa.springs.empty());
}
