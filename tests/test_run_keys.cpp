// The identities that outlive a build: run keys, pre-shear keys and checkpoint owners of the
// shipped grids, and the scene's bytes in a simulation checkpoint. A sweep being computed today
// must be found again by tomorrow's binary, so these values are pinned, not recomputed.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <xxhash.h>

#include "engine/simulation.hpp"
#include "sweep/database.hpp"
#include "sweep/grid.hpp"
#include "sweep/scene_io.hpp"

using namespace shearfarm;

namespace {

std::string hex(const std::string& bytes) { return fmt::format("{:016x}", XXH3_64bits(bytes.data(), bytes.size())); }

// The keys and owners of every scene of a grid, in grid order, as one digest.
std::string grid_digest(const std::string& name) {
  std::string all;
  for (const Scene& s : load_grid(name).scenes)
    all += run_key(s) + ' ' + preshear_key(s) + ' ' + run_checkpoint_owner(s) + ' ' + preshear_checkpoint_owner(s) + '\n';
  return hex(all);
}

// The header and scene of a simulation checkpoint (Simulation::save): magic, version and the
// scene's fields, 178 bytes when the scene names no init_file.
std::string scene_bytes(const Scene& s) {
  Simulation sim(s);
  return sim.save().substr(0, 178);
}

}  // namespace

TEST_CASE("the run keys of the paper grid are pinned", "[grid][keys]") {
  const Grid paper = load_grid("paper");
  REQUIRE(paper.scenes.size() > 3);
  INFO("paper: " << paper.scenes.size() << " scenes; first " << run_key(paper.scenes[0]) << " "
                 << preshear_key(paper.scenes[0]) << "; last " << run_key(paper.scenes.back()));
  CHECK(paper.scenes.size() == 249u);
  CHECK(run_key(paper.scenes[0]) == "8b0466fff9bace8a");
  CHECK(preshear_key(paper.scenes[0]) == "b74841b379143797");
  CHECK(run_key(paper.scenes.back()) == "f50fa25d9ec84efb");
  CHECK(grid_digest("paper") == "9e09a579b6a922da");
}

TEST_CASE("the run keys of the other shipped grids are pinned", "[grid][keys]") {
  for (const auto& [name, digest] : {std::pair<std::string, std::string>{"quick", "90fe9527edd59734"},
                                     {"validate-quick", "f853c9bd3341946d"},
                                     {"validate-full", "73fe35bb0be23492"}}) {
    INFO(name << ": " << grid_digest(name));
    CHECK(grid_digest(name) == digest);
  }
}

TEST_CASE("a default scene's key is pinned", "[grid][keys]") {
  Scene s;
  INFO(run_key(s) << " " << preshear_key(s));
  CHECK(run_key(s) == "2807a4ac526f090e");
  CHECK(preshear_key(s) == "97bfb1c6c80a21a6");
}

TEST_CASE("the scene's bytes in a simulation checkpoint are pinned", "[checkpoint][keys]") {
  Scene plain;
  plain.particles = 20;
  plain.phi = 0.3;
  Scene every = plain;
  every.protocol = Protocol::reversible_rotary;
  every.theta0 = 5.0;
  every.mu = 0.5;
  every.target_error = 0.02;
  every.dt = 1e-3;
  every.dt_stretch = 1.5;
  every.rotation = false;
  every.seed = 7;
  every.integrator = IntegratorKind::inertialess;
  INFO(hex(scene_bytes(plain)) << " " << hex(scene_bytes(every)));
  CHECK(hex(scene_bytes(plain)) == "1decd04b293f78ef");
  CHECK(hex(scene_bytes(every)) == "162c61875e3b2f60");
}

TEST_CASE("the runs rows of the quick grid are pinned", "[database][keys]") {
  std::string dir = (std::filesystem::temp_directory_path() / "shearfarm-keys-XXXXXX").string();
  REQUIRE(mkdtemp(dir.data()) != nullptr);
  std::string rows;
  {
    Database db(std::filesystem::path(dir) / "keys.sqlite", OpenMode::create);
    std::vector<PlannedRun> runs;
    for (const Scene& s : load_grid("quick").scenes) {
      PlannedRun r;
      r.scene = s;
      r.key = run_key(s);
      r.params_json = canonical_text(canonical_params(s));
      r.preshear_key = preshear_key(s);
      r.cost_seconds = 2.5;
      runs.push_back(r);
    }
    db.register_runs(db.begin_sweep("quick", "", 1, static_cast<int>(runs.size())), runs);
    // Every column but the clock's.
    auto st = db.connection().prepare(
        "SELECT run_key, sweep_id, protocol, phi, mu, gamma0, theta0, seed, particles, radius_ratio, stokes, kn, kt, "
        "h_in, h_out, preshear_strain, min_strain, max_strain, target_error, integrator, dt, dt_halvings, "
        "model_version, params_json, status, attempts, preshear_key, cost_estimate, "
        "quote(typeof(phi) || typeof(gamma0) || typeof(theta0) || typeof(seed) || typeof(target_error)) "
        "FROM runs ORDER BY run_key");
    while (st.step()) {
      for (int k = 0; k < st.column_count(); ++k) rows += st.column_text(k) + '|';
      rows += '\n';
    }
  }
  std::filesystem::remove_all(dir);
  INFO(rows.substr(0, 600));
  CHECK(hex(rows) == "3ea879b812930ad6");
}

TEST_CASE("a parameter keyed unless at its default changes both keys only away from it", "[keys]") {
  // normal_law is the one such parameter: the pinned keys above hold that at its default it
  // leaves every key alone; away from it, it names another run and another pre-shear state.
  Scene linear;
  linear.preshear_strain = 2.0;
  Scene hertz = linear;
  hertz.normal_law = NormalLaw::hertz;
  CHECK_FALSE(canonical_params(linear).contains("normal_law"));
  CHECK(canonical_params(hertz).at("normal_law") == "hertz");
  CHECK(run_key(hertz) != run_key(linear));
  CHECK(preshear_key(hertz) != preshear_key(linear));
  CHECK(canonical_scene(hertz).normal_law == NormalLaw::hertz);
  CHECK(canonical_scene(linear).normal_law == NormalLaw::linear);
}
