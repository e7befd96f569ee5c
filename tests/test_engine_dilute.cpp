// The dilute limit (DESIGN.md §1 "sign check"): in steady shear at phi = 0.02 the relative
// viscosity is Einstein's 1 + 2.5 phi; pair interactions add O(phi^2) (Batchelor & Green's
// 5.2 phi^2 = 0.2%, of which the near-field lubrication kept by the model is a part).
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <optional>

#include "engine/simulation.hpp"

using namespace shearfarm;

namespace {

RunResult dilute_run(IntegratorKind kind, std::optional<double> dt, double& secs) {
  Scene sc;
  sc.protocol = Protocol::steady;
  sc.integrator = kind;
  sc.phi = 0.02;
  sc.particles = 150;
  sc.seed = 3;
  sc.preshear_strain = 0;
  sc.strain = 2;
  sc.dt = dt;
  const auto t0 = std::chrono::steady_clock::now();
  Simulation sim(sc);
  sim.run_preshear();
  while (sim.advance_cycle()) {
  }
  secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sim.result();
}

void check_einstein(const RunResult& r, double secs) {
  const double phi = 0.02, einstein = 1 + 2.5 * phi;
  INFO("eta* = " << r.eta_star.total.value << " (hydro " << r.eta_star.hydro.value << ", contact "
                 << r.eta_star.contact.value << "), cycles " << r.cycles << ", " << secs << " s");
  REQUIRE(r.cycles == 2);
  // 1%: five times Batchelor's whole O(phi^2) correction (0.2%), while a missing or doubled
  // Einstein term (5%), a sign error in the pair stress or a spurious viscosity of the drag
  // would be far outside it.
  CHECK(std::abs(r.eta_star.total.value - einstein) <= 0.01 * einstein);
  // The pair interactions can only add dissipation: the viscosity is at least Einstein's (to the
  // fluctuation of a dilute sample, 0.1%).
  CHECK(r.eta_star.total.value >= einstein - 1e-3);
  // Hardly any contacts in a dilute suspension: the contact share is below 0.5%.
  CHECK(std::abs(r.eta_star.contact.value) <= 5e-3);
  // In steady shear eta'' is not defined: zero.
  CHECK(r.eta_dprime.total.value == 0.0);
}

}  // namespace

// Both integrators at their default time steps (a run takes a few seconds at N = 150: dilute
// pairs are few).
TEST_CASE("dilute steady shear gives eta* = 1 + 2.5 phi (explicit integrator)", "[engine][dilute][rheology]") {
  double secs = 0;
  const RunResult r = dilute_run(IntegratorKind::explicit_verlet, std::nullopt, secs);
  check_einstein(r, secs);
}

TEST_CASE("dilute steady shear gives eta* = 1 + 2.5 phi (implicit integrator)", "[engine][dilute][rheology]") {
  double secs = 0;
  const RunResult r = dilute_run(IntegratorKind::implicit, std::nullopt, secs);
  check_einstein(r, secs);
}

TEST_CASE("dilute periodic shear gives eta' = 1 + 2.5 phi and eta'' ~ 0 under OS, RS and RRS", "[engine][dilute][rheology]") {
  // The same dilute suspension under each periodic protocol: the Fourier (OS) and rotating-frame
  // (RS, RRS) analyses must recover Einstein's viscosity as the in-phase part and no elasticity.
  // gamma0 = 0.2 keeps a cycle short (T = 2 pi gamma0/gdot = 126 for OS/RS); implicit integrator
  // at its default dt.
  const std::pair<Protocol, const char*> protocols[] = {
      {Protocol::oscillatory, "os"}, {Protocol::rotary, "rs"}, {Protocol::reversible_rotary, "rrs"}};
  for (const auto& [p, name] : protocols) {
    Scene sc;
    sc.protocol = p;
    sc.integrator = IntegratorKind::implicit;
    sc.gamma0 = 0.2;
    sc.phi = 0.02;
    sc.particles = 150;
    sc.seed = 4;
    sc.preshear_strain = 0;
    sc.strain = 2 * sc.strain_per_cycle();
    Simulation sim(sc);
    sim.run_preshear();
    while (sim.advance_cycle()) {
    }
    const RunResult r = sim.result();
    const double einstein = 1 + 2.5 * sc.phi;
    INFO(name << ": eta' " << r.eta_prime.total.value << " eta'' " << r.eta_dprime.total.value << " eta* "
              << r.eta_star.total.value);
    REQUIRE(r.cycles == 2);
    // As in steady shear: 1% covers the O(phi^2) pair part; a missing factor 2 of the first
    // harmonic (OS), a wrong frame angle (RS, RRS: cos or sin of the wrong angle) or a sign
    // error fails by far more.
    CHECK(std::abs(r.eta_prime.total.value - einstein) <= 0.01 * einstein);
    CHECK(r.eta_prime.total.value >= einstein - 1e-3);
    CHECK(std::abs(r.eta_star.total.value - einstein) <= 0.01 * einstein);
    // Elasticity of a dilute non-Brownian suspension at St = 1e-2: only particle inertia and the
    // pair microstructure lag the flow; |eta''| stays below 1% of eta'. An analysis that mixed
    // the phases (strain for rate) would give eta'' ~ eta'.
    CHECK(std::abs(r.eta_dprime.total.value) <= 0.01 * einstein);
  }
}
