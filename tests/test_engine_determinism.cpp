// Reproducibility and input checking: a scene and seed fix every bit of a run; an exact
// continuation (save/load) after a cycle or in the middle of one continues bit for bit; bad
// input is refused with a message naming the field, by the engine and by `shearfarm run`.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "engine/cg_update.hpp"
#include "engine/protocol.hpp"
#include "engine/reduction.hpp"
#include "engine/scene.hpp"
#include "engine/simulation.hpp"

using namespace shearfarm;

namespace {

Scene small_scene(IntegratorKind kind, Protocol protocol = Protocol::oscillatory) {
  Scene sc;
  sc.integrator = kind;
  sc.particles = 50;
  sc.phi = 0.4;
  sc.mu = 0.5;
  sc.protocol = protocol;
  sc.gamma0 = 0.05;
  sc.preshear_strain = 0.01;
  sc.strain = 2 * sc.strain_per_cycle();   // two cycles
  sc.seed = 17;
  return sc;                               // default dt of the integrator
}

template <class T>
bool same_bits(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable_v<T>);
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}
bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0; }
bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0);
}
bool same(const Estimate& a, const Estimate& b) { return same_bits(a.value, b.value) && same_bits(a.err, b.err); }
bool same(const SplitEstimate& a, const SplitEstimate& b) {
  return same(a.total, b.total) && same(a.hydro, b.hydro) && same(a.contact, b.contact);
}
bool same(const Split& a, const Split& b) {
  return same_bits(a.total, b.total) && same_bits(a.hydro, b.hydro) && same_bits(a.contact, b.contact);
}

// Everything a run reports and the sweep stores, except the wall-clock times.
void check_same_run(const Simulation& a, const Simulation& b) {
  const RunResult ra = a.result(), rb = b.result();
  CHECK(ra.cycles == rb.cycles);
  CHECK(ra.steps == rb.steps);
  CHECK(ra.transient_cycles == rb.transient_cycles);
  CHECK(same_bits(ra.strain, rb.strain));
  CHECK(same_bits(ra.dt, rb.dt));
  CHECK(same(ra.eta_prime, rb.eta_prime));
  CHECK(same(ra.eta_dprime, rb.eta_dprime));
  CHECK(same(ra.eta_star, rb.eta_star));
  CHECK(same(ra.N1, rb.N1));
  CHECK(same(ra.N2, rb.N2));
  CHECK(same(ra.Z, rb.Z));
  CHECK(same(ra.D_eff, rb.D_eff));
  CHECK(same(ra.D_x, rb.D_x));
  CHECK(same(ra.D_y, rb.D_y));
  CHECK(same(ra.D_z, rb.D_z));
  CHECK(same_bits(ra.msd_slope, rb.msd_slope));
  REQUIRE(ra.msd.size() == rb.msd.size());
  for (std::size_t k = 0; k < ra.msd.size(); ++k) CHECK(same_bits(ra.msd[k], rb.msd[k]));
  const auto &ca = a.cycles(), &cb = b.cycles();
  REQUIRE(ca.size() == cb.size());
  for (std::size_t k = 0; k < ca.size(); ++k) {
    CHECK(ca[k].cycle == cb[k].cycle);
    CHECK(same_bits(ca[k].strain, cb[k].strain));
    CHECK(same(ca[k].eta_star, cb[k].eta_star));
    CHECK(same_bits(ca[k].eta_star_running, cb[k].eta_star_running));
    CHECK(same_bits(ca[k].eta_star_running_err, cb[k].eta_star_running_err));
    CHECK(same(ca[k].eta_prime, cb[k].eta_prime));
    CHECK(same(ca[k].eta_dprime, cb[k].eta_dprime));
    CHECK(same(ca[k].N1, cb[k].N1));
    CHECK(same(ca[k].N2, cb[k].N2));
    CHECK(same_bits(ca[k].Z, cb[k].Z));
  }
  // g(h, theta), where the run takes it.
  const auto ga = a.pair_distribution(), gb = b.pair_distribution();
  REQUIRE(ga.size() == gb.size());
  for (std::size_t k = 0; k < ga.size(); ++k) CHECK(same_bits(ga[k], gb[k]));
  const State &sa = a.state(), &sb = b.state();
  CHECK(same_bits(sa.pos, sb.pos));
  CHECK(same_bits(sa.vel, sb.vel));
  CHECK(same_bits(sa.spin, sb.spin));
  CHECK(same_bits(sa.image_offset, sb.image_offset));
  CHECK(sa.image_z == sb.image_z);
  CHECK(same_bits(sa.nonaffine, sb.nonaffine));
  CHECK(same_bits(sa.strain, sb.strain));
  CHECK(same_bits(sa.time, sb.time));
  REQUIRE(sa.springs.size() == sb.springs.size());
  for (std::size_t k = 0; k < sa.springs.size(); ++k) {
    CHECK(sa.springs[k].i == sb.springs[k].i);
    CHECK(sa.springs[k].j == sb.springs[k].j);
    CHECK(same_bits(sa.springs[k].xi, sb.springs[k].xi));
  }
}

void finish(Simulation& s) {
  s.run_preshear();
  while (s.advance_cycle()) {
  }
}

void check_reproducible(IntegratorKind kind, Protocol protocol = Protocol::oscillatory) {
  const Scene sc = small_scene(kind, protocol);
  // The reference: one uninterrupted run, with g(h, theta).
  Simulation ref(sc);
  ref.enable_pair_distribution(PairDistributionSpec{});
  ref.run_preshear();
  int springs_seen = 0;
  while (ref.advance_cycle()) springs_seen += static_cast<int>(ref.state().springs.size());
  REQUIRE(ref.finished());
  REQUIRE(ref.cycles().size() == 2);
  REQUIRE(ref.pair_distribution().size() == 40 * 36);
  // The run is not trivial: there are contacts, with friction history to carry.
  CHECK(ref.result().Z.value > 0.1);
  CHECK(springs_seen > 0);

  // A second run of the same scene, saved (a const operation) at four points on the way: in the
  // pre-shear, at the end of the first cycle, and twice in the middle of the second cycle.
  Simulation x(sc);
  x.enable_pair_distribution(PairDistributionSpec{});
  x.advance(0.0);   // 1024 steps (the budget is checked every 1024 steps)
  const bool mid_preshear = x.in_preshear();
  const std::string s0 = x.save();
  x.run_preshear();
  REQUIRE(x.advance_cycle());
  REQUIRE(x.cycles().size() == 1);
  const std::string s1 = x.save();
  x.advance(0.0);
  const long long at2 = x.steps();
  const bool mid_cycle = x.cycles().size() == 1;
  const std::string s2 = x.save();
  x.advance(0.0);
  const std::string s3 = x.save();
  finish(x);
  {
    INFO("the same scene and seed give the same bits");
    check_same_run(ref, x);
  }
  {
    INFO("continued from a save in the pre-shear" << (mid_preshear ? "" : " (the pre-shear had ended)"));
    Simulation b = Simulation::load(s0);
    finish(b);
    check_same_run(ref, b);
  }
  {
    INFO("continued from a save at the end of the first cycle (g(h, theta) asked for again: the loaded sums stay)");
    Simulation b = Simulation::load(s1);
    CHECK(b.cycles().size() == 1);
    b.enable_pair_distribution(PairDistributionSpec{});
    finish(b);
    check_same_run(ref, b);
  }
  {
    INFO("continued from a save in the middle of the second cycle");
    CHECK(mid_cycle);
    Simulation b = Simulation::load(s2);
    CHECK(b.steps() == at2);
    finish(b);
    check_same_run(ref, b);
  }
  {
    INFO("continued from a save made by a run that was itself resumed (load, advance, save, load)");
    Simulation b = Simulation::load(s2);
    b.advance(0.0);
    // The resumed run reaches the uninterrupted run's state at its next save point ...
    check_same_run(Simulation::load(s3), b);
    // ... and a save of it continues to the same end.
    Simulation c = Simulation::load(b.save());
    finish(c);
    check_same_run(ref, c);
  }
}

}  // namespace

TEST_CASE("runs are bitwise reproducible and exactly resumable (explicit integrator)", "[engine][determinism]") {
  check_reproducible(IntegratorKind::explicit_verlet);
}

TEST_CASE("runs are bitwise reproducible and exactly resumable (implicit integrator)", "[engine][determinism]") {
  check_reproducible(IntegratorKind::implicit);
}

TEST_CASE("runs are bitwise reproducible and exactly resumable (inertialess integrator)", "[engine][determinism]") {
  check_reproducible(IntegratorKind::inertialess);
}

TEST_CASE("runs are bitwise reproducible and exactly resumable (implicit integrator, RRS)", "[engine][determinism][rrs]") {
  check_reproducible(IntegratorKind::implicit, Protocol::reversible_rotary);
}

TEST_CASE("a simulation state of another format version is refused, naming both versions", "[engine][determinism]") {
  Scene sc = small_scene(IntegratorKind::explicit_verlet);
  Simulation x(sc);
  std::string bytes = x.save();
  std::uint32_t version;
  std::memcpy(&version, bytes.data() + 4, 4);   // after the magic
  CHECK(version == 5);
  for (const std::uint32_t other : {version - 1, version + 1}) {
    std::memcpy(bytes.data() + 4, &other, 4);
    try {
      (void)Simulation::load(bytes);
      FAIL("version " << other << " was loaded");
    } catch (const std::runtime_error& e) {
      INFO(e.what());
      CHECK(std::string(e.what()).find("version " + std::to_string(other)) != std::string::npos);
      CHECK(std::string(e.what()).find("reads version " + std::to_string(version)) != std::string::npos);
    }
  }
}

TEST_CASE("the implicit solve's sums take one order whatever the instruction set", "[engine][determinism]") {
  // The order: lanes l = 0..3 of two running packets over blocks of eight, added, one more packet
  // of four, the lanes as (l0 + l2) + (l1 + l3), then the rest in turn. With terms of 1e16 and 1
  // the order shows: Eigen's with SSE2 (two lanes) and with AVX-512 (eight), and a sequential
  // loop, sum these 21 to -1.9999999999999996e16, -1.999999999999999e16 and -2e16.
  std::vector<double> x(21, 1.0), ones(21, 1.0);
  x[1] = 1e16, x[0] = x[2] = x[15] = -1e16;
  double p[4];
  for (int l = 0; l < 4; ++l) p[l] = ((x[l] + x[8 + l]) + (x[4 + l] + x[12 + l])) + x[16 + l];
  const double expected = ((p[0] + p[2]) + (p[1] + p[3])) + x[20];
  CHECK(same_bits(expected, -1.9999999999999984e16));
  CHECK(same_bits(fixed_order_dot(x.data(), ones.data(), 21), expected));
  // A solver-sized vector: the bits of Eigen 3.4's dot and squaredNorm with AVX, which the
  // implicit solve used before (with SSE2 and AVX-512 Eigen gives 0x1.930c060cc0fd3p+2 and
  // -0x1.afe641f0f8487p+8, 0x1.930c060cc0fdap+2).
  std::vector<double> a(3000), b(3000);
  for (int k = 0; k < 3000; ++k) {
    a[k] = 1.0 / (k + 1) * ((k % 5) - 2.3);
    b[k] = (k % 7) - 3.1 + 1e3 / (k + 7);
  }
  CHECK(same_bits(fixed_order_dot(a.data(), b.data(), 3000), -0x1.afe641f0f848fp+8));
  CHECK(same_bits(fixed_order_squared_norm(a.data(), 3000), 0x1.930c060cc0fdcp+2));
  CHECK(fixed_order_dot(a.data(), b.data(), 0) == 0.0);
}

TEST_CASE("the solve's one-pass update gives the bits of its separate loops", "[engine][determinism]") {
  // cg_update against x + alpha p, r - alpha ap, block_jacobi and the fixed-order sums, element by
  // element, for a whole number of its 24-component groups (N = 500) and with a rest (N = 201,
  // 1206 components). A wrong permute or lane would change z, r.z or r.r here.
  for (const std::size_t particles : {std::size_t{500}, std::size_t{201}}) {
    const std::size_t n = 6 * particles, triples = 2 * particles;
    std::vector<double> p(n), ap(n), x(n), r(n), inv(6 * triples);
    for (std::size_t k = 0; k < n; ++k) {
      p[k] = std::sin(0.37 * static_cast<double>(k) + 0.1);
      ap[k] = std::cos(1.3 * static_cast<double>(k)) * (1.0 + 1e-3 * static_cast<double>(k % 11));
      x[k] = 1.0 / (static_cast<double>(k) + 3.0);
      r[k] = std::sin(2.9 * static_cast<double>(k) + 0.5) * 1e-3;
    }
    for (std::size_t k = 0; k < inv.size(); ++k) inv[k] = 0.5 + std::fmod(0.618 * static_cast<double>(k), 1.0);
    const double alpha = 0.731;
    std::vector<double> x_ref = x, r_ref = r, z_ref(n), x_one = x, r_one = r, z_one(n);
    for (std::size_t k = 0; k < n; ++k) {
      x_ref[k] = x_ref[k] + alpha * p[k];
      r_ref[k] = r_ref[k] - alpha * ap[k];
    }
    block_jacobi(triples, inv.data(), r_ref.data(), z_ref.data());
    const double rz_ref = fixed_order_dot(r_ref.data(), z_ref.data(), n);
    const double rr_ref = fixed_order_squared_norm(r_ref.data(), n);
    double rz = 0, rr = 0;
    if (!cg_update(n, alpha, p.data(), ap.data(), inv.data(), x_one.data(), r_one.data(), z_one.data(), rz, rr)) {
      WARN("this build has no AVX-512: the solve runs the separate loops, and cg_update is not tested");
      return;
    }
    CHECK(std::memcmp(x_one.data(), x_ref.data(), n * sizeof(double)) == 0);
    CHECK(std::memcmp(r_one.data(), r_ref.data(), n * sizeof(double)) == 0);
    CHECK(std::memcmp(z_one.data(), z_ref.data(), n * sizeof(double)) == 0);
    CHECK(same_bits(rz, rz_ref));
    CHECK(same_bits(rr, rr_ref));
  }
}

TEST_CASE("halving the time step mid-run keeps the cycle ends and resumes exactly", "[engine][determinism][dt]") {
  const Scene sc = small_scene(IntegratorKind::explicit_verlet);
  Simulation x(sc);
  x.run_preshear();
  REQUIRE(x.advance_cycle());
  const long long cycle1_end = x.steps();
  x.advance(0.0);                      // into the middle of the second cycle
  REQUIRE(x.cycles().size() == 1);
  const double dt = x.time_step();
  const long long before = x.steps();
  x.halve_time_step();
  CHECK(x.time_step() == 0.5 * dt);
  CHECK(x.scene().dt == 0.5 * dt);
  const std::string saved = x.save();
  finish(x);
  REQUIRE(x.cycles().size() == 2);
  // Each of the remaining steps of the cycle became two: the cycle still ends at its period.
  const long long per_cycle = static_cast<long long>(std::llround(sc.cycle_period() / dt));
  CHECK(x.steps() - before == 2 * (per_cycle - (before - cycle1_end)));
  CHECK(std::abs(x.state().time - 2 * sc.cycle_period()) < 1e-9 * sc.cycle_period());
  CHECK(std::isfinite(x.result().eta_star.total.value));
  // A checkpoint written after the halving carries the new dt and continues bit for bit.
  Simulation b = Simulation::load(saved);
  CHECK(b.time_step() == 0.5 * dt);
  finish(b);
  check_same_run(x, b);
}

TEST_CASE("stretched oscillatory steps tile the cycle, bound the strain per step and halve exactly",
          "[engine][determinism][dt]") {
  const double omega = 0.01, dt0 = 0.0189, gamma0 = 1.0;   // the paper's rate: gdot = gamma0 omega
  for (const double c : {1.0, 1.5, 2.0, 4.0}) {
    INFO("stretch " << c);
    const long long K = StretchedSteps::count(c, omega, dt0);
    const StretchedSteps st(c, omega, K);
    // The count is the fraction (2/pi) Q of the fixed steps', rounded up.
    CHECK(std::abs(K - StretchedSteps::step_fraction(c) * 2 * defaults::pi / (omega * dt0)) <= 1.0);
    CHECK(st.phase(0) == 0.0);
    CHECK(st.phase(K) == 2 * defaults::pi);
    double time = 0, max_dt = 0, max_strain = 0, min_strain = 1e9;
    bool increasing = true;
    for (long long k = 0; k < K; ++k) {
      const double a = st.phase(k), b = st.phase(k + 1);
      increasing = increasing && b > a;
      time += st.dt(k);
      max_dt = std::max(max_dt, st.dt(k));
      // The step's strain increment (gamma = gamma0 sin theta, |increment| within a monotone part).
      const double strain = gamma0 * std::abs(std::sin(b) - std::sin(a));
      max_strain = std::max(max_strain, strain);
      if (std::abs(std::cos(a)) > 1.0 / c && std::abs(std::cos(b)) > 1.0 / c && std::cos(a) * std::cos(b) > 0)
        min_strain = std::min(min_strain, strain);
    }
    CHECK(increasing);
    CHECK(time == Approx(2 * defaults::pi / omega).epsilon(1e-12));
    // No step moves the flow more than the step dt0 at the peak rate, and none is longer than c dt0;
    // where the rate is above 1/c of its peak every step has that same strain increment.
    CHECK(max_strain <= gamma0 * omega * dt0 * (1 + 1e-9));
    CHECK(max_dt <= c * dt0 * (1 + 1e-9));
    if (c > 1) {
      CHECK(max_dt == Approx(c * dt0).epsilon(0.01));
      CHECK(min_strain == Approx(max_strain).epsilon(1e-6));
    }
    // Twice the steps (a halving) put every old boundary where it was.
    const StretchedSteps twice(c, omega, 2 * K);
    for (long long k = 0; k <= K; k += K / 7 + 1) CHECK(twice.phase(2 * k) == Approx(st.phase(k)).margin(1e-12));
  }
  // c = 1 gives equal steps.
  const StretchedSteps equal(1.0, omega, 1000);
  CHECK(equal.phase(250) == Approx(0.5 * defaults::pi).epsilon(1e-12));
  CHECK(equal.dt(10) == Approx(equal.dt(600)).epsilon(1e-9));
}

TEST_CASE("implicit oscillatory steps stretch near the reversals, and halve mid-cycle exactly", "[engine][determinism][dt]") {
  Scene sc = small_scene(IntegratorKind::implicit);
  REQUIRE(sc.step_stretch() == defaults::dt_stretch_implicit);
  Scene fixed = sc;
  fixed.dt_stretch = 1.0;
  Simulation x(sc), f(fixed);
  x.run_preshear();
  f.run_preshear();
  const long long pre = x.steps();   // the pre-shear (steady) takes fixed steps
  CHECK(f.steps() == pre);
  REQUIRE(x.advance_cycle());
  REQUIRE(f.advance_cycle());
  // The step at the peak rate is the default; the cycle takes (2/pi) Q of the fixed steps.
  CHECK(x.time_step() == sc.time_step());
  const long long per_cycle_x = x.steps() - pre, per_cycle_f = f.steps() - pre;
  CHECK(per_cycle_x == StretchedSteps::count(sc.step_stretch(), sc.omega(), sc.time_step()));
  CHECK(static_cast<double>(per_cycle_x) / per_cycle_f ==
        Approx(StretchedSteps::step_fraction(defaults::dt_stretch_implicit)).epsilon(1e-3));
  CHECK(std::abs(x.state().time - sc.cycle_period()) < 1e-9 * sc.cycle_period());
  // The same physics: one cycle from the same pre-shear state, at phi 0.4 with friction.
  CHECK(x.cycles()[0].eta_star.total == Approx(f.cycles()[0].eta_star.total).epsilon(0.02));
  // Halved in the middle of the second cycle: it still ends at 2 T, and a save continues exactly.
  x.advance(0.0);
  REQUIRE(x.cycles().size() == 1);
  const long long before = x.steps();
  x.halve_time_step();
  const std::string saved = x.save();
  finish(x);
  REQUIRE(x.cycles().size() == 2);
  CHECK(x.steps() - before == 2 * (2 * per_cycle_x + pre - before));
  CHECK(std::abs(x.state().time - 2 * sc.cycle_period()) < 1e-9 * sc.cycle_period());
  Simulation b = Simulation::load(saved);
  finish(b);
  check_same_run(x, b);
}

namespace {

// The InputError message must name the offending field.
void check_refused(const Scene& sc, const std::string& field) {
  try {
    sc.validate();
    FAIL("validate() accepted a bad " << field);
  } catch (const InputError& e) {
    INFO("message: " << e.what());
    CHECK(std::string(e.what()).find(field) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("Scene::validate refuses bad input with an InputError naming the field", "[engine][input]") {
  CHECK_NOTHROW(Scene{}.validate());
  Scene s;
  s.phi = 0.8;
  check_refused(s, "phi");
  s = Scene{};
  s.phi = 0.0;
  check_refused(s, "phi");
  s = Scene{};
  s.mu = -1;
  check_refused(s, "mu");
  s = Scene{};
  s.gamma0 = 0;
  check_refused(s, "gamma0");
  s = Scene{};
  s.protocol = Protocol::oscillatory;
  s.theta0 = 1.0;
  check_refused(s, "theta0");
  s = Scene{};
  s.protocol = Protocol::reversible_rotary;
  s.theta0 = -1.0;
  check_refused(s, "theta0");
  s = Scene{};
  s.particles = 1;
  check_refused(s, "particles");
  s = Scene{};
  s.h_in = 0.5;   // above h_out
  check_refused(s, "h_in");
  s = Scene{};
  s.dt = -1e-3;
  check_refused(s, "dt");
  s = Scene{};
  s.dt_stretch = 0.5;
  check_refused(s, "dt_stretch");
  s.dt_stretch = 5.0;
  check_refused(s, "dt_stretch");
  s = Scene{};
  s.integrator = IntegratorKind::explicit_verlet;
  s.dt_stretch = 2.0;   // the explicit step is set by the lubrication, not the rate
  check_refused(s, "dt_stretch");
  s.dt_stretch = 1.0;
  CHECK_NOTHROW(s.validate());
  // Unknown names.
  try {
    protocol_from_string("xx");
    FAIL("protocol_from_string accepted 'xx'");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("protocol") != std::string::npos);
    CHECK(std::string(e.what()).find("xx") != std::string::npos);
  }
  CHECK_THROWS_AS(integrator_from_string("rk4"), InputError);
  for (const char* p : {"ss", "os", "rs", "rrs"}) CHECK(to_string(protocol_from_string(p)) == p);
  // The constructor validates too.
  s = Scene{};
  s.phi = 0.8;
  CHECK_THROWS_AS(Simulation(s), InputError);
}

#ifdef SHEARFARM_BINARY
namespace {

struct Ran {
  int status;
  std::string output;
};
Ran run_binary(const std::string& args) {
  const std::string cmd = std::string(SHEARFARM_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int st = pclose(p);
  return {st, out};
}

}  // namespace

TEST_CASE("shearfarm run refuses bad input with a non-zero exit and a message naming the field", "[engine][input][cli]") {
  const std::pair<const char*, const char*> cases[] = {
      {"run --phi 0.8", "phi"},
      {"run --mu -1", "mu"},
      {"run --gamma0 0", "gamma0"},
      {"run --protocol os --theta0 1", "theta0"},
      {"run --protocol xx", "protocol"},
      {"run --integrator rk4", "integrator"},
  };
  for (const auto& [args, field] : cases) {
    const Ran r = run_binary(args);
    INFO("shearfarm " << args << " -> status " << r.status << ", output: " << r.output);
    CHECK(r.status != 0);
    CHECK(r.output.find(field) != std::string::npos);
  }
}

TEST_CASE("shearfarm run prints its rheology without --json, and only the JSON with --json -", "[engine][cli]") {
  const std::string scene = "run --protocol os --gamma0 1 --phi 0.4 --particles 50 --preshear-strain 0.2 --strain 2";
  const Ran text = run_binary(scene);
  INFO(text.output);
  REQUIRE(text.status == 0);
  for (const char* what : {"eta*", "eta'", "eta''", "N1", "N2", "Z", "D_eff", "cycles", "wall"})
    CHECK(text.output.find(what) != std::string::npos);
  const Ran json = run_binary(scene + " --json -");
  REQUIRE(json.status == 0);
  CHECK(json.output.front() == '{');
  CHECK(json.output.find("eta*") == std::string::npos);
}
#endif
