// `shearfarm coverage`: do the quoted errors cover? Independent seeds of cheap scenes are run
// (or their finished states read back from --states), and for eta*, N2, Z and D_eff the table
// gives the fraction of seeds within one and two quoted errors of the seeds' mean, under the
// engine's batch rule and the square-root rule before it (statistics.hpp), with the target-error
// scene stopped by either stopping rule. docs/statistics.md holds the table and how to read it.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "app/commands.hpp"
#include "app/scene_options.hpp"
#include "engine/run_summary.hpp"
#include "engine/simulation.hpp"
#include "engine/statistics.hpp"
#include "sweep/checkpoint.hpp"
#include "sweep/scene_io.hpp"

namespace shearfarm::cli {

namespace {

struct CoverageScene {
  std::string name;
  Protocol protocol;
  double gamma0;
  int cycles;                           // measured cycles (the cap of the target scene)
  std::optional<double> target_error;   // run to the cap, stopped afterwards by either rule
  int min_cycles = 0;                   // the target scene's minimum strain, in cycles
};

// Cheap scenes (phi 0.55, mu 0.5, the paper's viscosity minimum near gamma0 ~ 0.5-1 for phi
// 0.4-0.55): OS and RS below and above it, SS, and target-error twins (prefixes of the same runs,
// targets that the runs reach before their cap). The large amplitudes run min_run_cycles, the
// fewest with errors, so that the minimum is tested where it binds.
const std::vector<CoverageScene>& coverage_scenes() {
  static const std::vector<CoverageScene> scenes{
      {"ss", Protocol::steady, 1.0, 30, std::nullopt},
      {"ss-target", Protocol::steady, 1.0, 30, 0.1},
      {"os-0.4", Protocol::oscillatory, 0.4, 30, std::nullopt},
      {"os-0.4-target", Protocol::oscillatory, 0.4, 30, 0.15},
      {"rs-0.4", Protocol::rotary, 0.4, 24, std::nullopt},
      {"os-1", Protocol::oscillatory, 1.0, min_run_cycles, std::nullopt},
      {"rs-1", Protocol::rotary, 1.0, min_run_cycles, std::nullopt},
      // Absorbing at N = 50: each seed settles into its own nearly contact-free reversible state.
      {"os-0.2", Protocol::oscillatory, 0.2, 60, std::nullopt},
  };
  return scenes;
}

struct CoverageOptions {
  int seeds = 16;
  int jobs = 1;
  // The scene parameters of the flags (phi, mu, particles, preshear_strain); the coverage scenes
  // set the protocol, amplitude, length and seed.
  Scene base = scene_from_json({{"particles", 50}, {"phi", 0.55}, {"mu", 0.5}, {"preshear_strain", 2.0}});
  double length_factor = 1;   // scales the scenes longer than min_run_cycles (and their twins' targets)
  bool available = false;
  std::string states = "coverage-states";
  std::vector<std::string> only;
  std::string out;
};

Scene scene_of(const CoverageScene& c, const CoverageOptions& o, int seed) {
  Scene s = o.base;
  s.protocol = c.protocol;
  s.gamma0 = c.gamma0;
  s.seed = static_cast<std::uint64_t>(seed);
  s.strain = c.cycles * s.strain_per_cycle();
  s.min_strain = c.min_cycles * s.strain_per_cycle();
  // The target is applied afterwards (both stopping rules on the same trajectory): run to the cap.
  return s;
}

// The finished run of one seed: from its state file, or run now and stored (none when only the
// available runs are asked for).
std::optional<Simulation> finished_run(const Scene& s, const std::filesystem::path& file, bool available) {
  const CheckpointRead got = read_checkpoint(file, CheckpointKind::simulation, run_checkpoint_owner(s));
  if (got.ok()) {
    try {
      Simulation sim = Simulation::load(got.payload);
      if (sim.finished() && sim.scene().seed == s.seed && sim.scene().particles == s.particles &&
          sim.scene().strain == s.strain && sim.scene().preshear_strain == s.preshear_strain && sim.scene().protocol == s.protocol && sim.scene().gamma0 == s.gamma0)
        return sim;
    } catch (const std::runtime_error&) {
      // A state of another engine version: run again.
    }
  }
  if (available) return std::nullopt;
  Simulation sim(s);
  sim.run_preshear();
  while (sim.advance_cycle()) {
  }
  write_checkpoint(file, CheckpointKind::simulation, run_checkpoint_owner(s), sim.save());
  return sim;
}

struct SeedResult {
  int cycles = 0;
  std::array<Estimate, 4> q;   // eta*, N2, Z, D_eff
};

SeedResult seed_result(const Scene& s, const std::vector<CycleRecord>& all, const std::vector<Snapshot>& snaps, int n,
                       BatchRule rule) {
  n = std::clamp(n, 0, static_cast<int>(all.size()));
  const std::vector<CycleRecord> cycles(all.begin(), all.begin() + n);
  const std::vector<Snapshot> prefix(snaps.begin(), snaps.begin() + n + 1);
  const RunResult r = summarise_run(s, cycles, prefix, rule);
  return SeedResult{n, {r.eta_star.total, r.N2.total, r.Z, r.D_eff}};
}

// The cycles at which each rule stops a target-error run: the engine's from its pilot
// (target_cycles), the earlier one at the first cycle end from the minimum strain on whose
// square-root-rule error is below the target.
int stopped_cycles(const std::vector<CycleRecord>& all, double target, int first, BatchRule rule) {
  std::vector<double> eta(all.size());
  for (std::size_t k = 0; k < all.size(); ++k) eta[k] = all[k].eta_star.total;
  const int cap = static_cast<int>(all.size());
  if (rule == BatchRule::adaptive) {
    const int planned = target_cycles(eta, target, first, cap);
    return planned > 0 ? planned : cap;
  }
  for (int n = std::max(first, 1); n <= cap; ++n) {
    const std::vector<double> head(eta.begin(), eta.begin() + n);
    const Estimate e = summarise(head, -1, BatchRule::sqrt_rule).est;
    if (std::isfinite(e.err) && e.value != 0 && e.err / std::abs(e.value) < target) return n;
  }
  return cap;
}

struct Coverage {
  int seeds = 0;       // with a known error
  double within1 = unknown, within2 = unknown, ratio = unknown;
};

// Seed i against the mean of all n: var(x_i - mean) = e_i^2 (1 - 2/n) + sum_j e_j^2 / n^2 for
// independent seeds with true errors e_j (the mean holds x_i itself), so z_i is referred to that.
Coverage coverage_of(const std::vector<Estimate>& e) {
  std::vector<Estimate> k;
  for (const Estimate& x : e)
    if (std::isfinite(x.value) && std::isfinite(x.err)) k.push_back(x);
  Coverage c;
  c.seeds = static_cast<int>(k.size());
  if (c.seeds < 2) return c;
  const double n = c.seeds;
  double mean = 0, sum_e2 = 0;
  for (const Estimate& x : k) { mean += x.value; sum_e2 += x.err * x.err; }
  mean /= n;
  int in1 = 0, in2 = 0;
  double z2 = 0;
  for (const Estimate& x : k) {
    const double sd = std::sqrt(x.err * x.err * (1 - 2 / n) + sum_e2 / (n * n));
    const double z = sd > 0 ? std::abs(x.value - mean) / sd : (x.value == mean ? 0.0 : INFINITY);
    in1 += z < 1;
    in2 += z < 2;
    z2 += z * z;
  }
  c.within1 = in1 / n;
  c.within2 = in2 / n;
  c.ratio = std::sqrt(z2 / n);
  return c;
}

std::string cell(const Coverage& c) {
  if (c.seeds < 2) return "-";
  return fmt::format("{:.0f} / {:.0f} ({:.2f})", 100 * c.within1, 100 * c.within2, c.ratio);
}

// The scenes asked for (--scenes), lengthened by --length-factor; refuses bad flags.
std::vector<CoverageScene> selected_scenes(const CoverageOptions& o) {
  if (o.seeds < 2) throw InputError("--seeds = " + std::to_string(o.seeds) + ": at least 2 are needed");
  o.base.validate();
  std::vector<CoverageScene> scenes;
  for (const CoverageScene& c : coverage_scenes())
    if (o.only.empty() || std::find(o.only.begin(), o.only.end(), c.name) != o.only.end()) scenes.push_back(c);
  // Longer runs of the correlated scenes; the large amplitudes stay at the minimum, where it binds.
  // A target twin's target shrinks as 1/sqrt(length) so that it is still reached before the cap.
  for (CoverageScene& c : scenes)
    if (c.cycles > min_run_cycles) {
      c.cycles = static_cast<int>(std::lround(c.cycles * o.length_factor));
      if (c.target_error) *c.target_error /= std::sqrt(o.length_factor);
    }
  if (scenes.empty()) throw InputError("--scenes: none of the names is a coverage scene (ss, ss-target, os-0.4, os-0.4-target, rs-0.4, os-1, rs-1, os-0.2)");
  return scenes;
}

// The state file of a seed's run. The target scene is a prefix of the same run as its untargeted
// twin: one file for both.
std::filesystem::path state_file(const CoverageOptions& o, const CoverageScene& c, int seed) {
  return std::filesystem::path(o.states) /
         fmt::format("{}-g{}-c{}-N{}-p{}-seed{}.ckpt", to_string(c.protocol), c.gamma0, c.cycles, o.base.particles, o.base.preshear_strain, seed);
}

struct SeedRuns {
  std::vector<std::vector<std::array<SeedResult, 2>>> results;   // per scene and seed: (before, after)
  std::vector<std::vector<int>> failed;                          // per scene: the seeds the engine stopped
};

// Every seed of every scene, over --jobs threads.
SeedRuns run_seeds(const CoverageOptions& o, const std::vector<CoverageScene>& scenes) {
  struct Job { std::size_t scene; int seed; };
  std::vector<Job> jobs;
  for (std::size_t k = 0; k < scenes.size(); ++k)
    for (int seed = 1; seed <= o.seeds; ++seed) jobs.push_back({k, seed});
  SeedRuns runs{std::vector<std::vector<std::array<SeedResult, 2>>>(scenes.size(), std::vector<std::array<SeedResult, 2>>(o.seeds)),
                std::vector<std::vector<int>>(scenes.size())};
  std::map<std::string, std::unique_ptr<std::mutex>> file_locks;
  for (const Job& j : jobs) {
    const auto file = state_file(o, scenes[j.scene], j.seed);
    if (!file_locks.count(file.string())) file_locks[file.string()] = std::make_unique<std::mutex>();
  }
  std::atomic<std::size_t> next{0};
  std::mutex io;
  std::exception_ptr failure;
  auto worker = [&]() {
    for (std::size_t j; (j = next++) < jobs.size();) {
      try {
        const CoverageScene& c = scenes[jobs[j].scene];
        const int seed = jobs[j].seed;
        const Scene s = scene_of(c, o, seed);
        const auto file = state_file(o, c, seed);
        std::optional<Simulation> sim;
        {
          // Twins must not run the same seed at once.
          std::unique_lock<std::mutex> lock(*file_locks[file.string()]);
          sim = finished_run(s, file, o.available);
        }
        if (!sim) continue;
        for (int rule = 0; rule < 2; ++rule) {
          const BatchRule r = rule == 0 ? BatchRule::sqrt_rule : BatchRule::adaptive;
          const int n = c.target_error ? stopped_cycles(sim->cycles(), *c.target_error, c.min_cycles, r)
                                       : static_cast<int>(sim->cycles().size());
          runs.results[jobs[j].scene][seed - 1][rule] = seed_result(s, sim->cycles(), sim->snapshots(), n, r);
        }
        std::lock_guard<std::mutex> lock(io);
        std::cerr << fmt::format("coverage: {} seed {} done ({:.0f} s)\n", c.name, seed, sim->wall_seconds());
      } catch (const std::runtime_error& e) {
        // A run the engine stops (an instability it names) is a finding of the study, not its end.
        std::lock_guard<std::mutex> lock(io);
        runs.failed[jobs[j].scene].push_back(jobs[j].seed);
        std::cerr << fmt::format("coverage: {} seed {} failed: {}\n", scenes[jobs[j].scene].name, jobs[j].seed, e.what());
      } catch (...) {
        std::lock_guard<std::mutex> lock(io);
        if (!failure) failure = std::current_exception();
      }
    }
  };
  std::vector<std::thread> team;
  for (int t = 0; t < std::max(1, o.jobs); ++t) team.emplace_back(worker);
  for (auto& t : team) t.join();
  if (failure) std::rethrow_exception(failure);
  for (std::vector<int>& f : runs.failed) std::sort(f.begin(), f.end());   // in seed order for the table
  return runs;
}

const char* const rule_names[2] = {"before (sqrt rule)", "after (adaptive)"};

// Per rule and quantity, over the scenes but the twins: seeds within 1 and 2 errors, and seeds.
struct Pooled {
  std::array<std::array<int, 4>, 2> in1{}, in2{}, n{};
};

// A scene's row under one rule, its seeds added to pooled; none when no seed of it ran.
std::optional<std::string> scene_row(const CoverageScene& scene, int rule, const std::vector<std::array<SeedResult, 2>>& results,
                                     const std::vector<int>& failed, Pooled& pooled) {
  // Seeds not run (--available) have no cycles and no estimates.
  double cyc = 0;
  int run = 0, lo = 0, hi = 0;
  for (const std::array<SeedResult, 2>& seed : results) {
    const int n = seed[rule].cycles;
    if (n == 0) continue;
    lo = run ? std::min(lo, n) : n;
    hi = run ? std::max(hi, n) : n;
    cyc += n;
    ++run;
  }
  if (run == 0) return std::nullopt;
  std::string row = fmt::format("| {} | {} | {} |", scene.name, rule_names[rule], run);
  row += lo == hi ? fmt::format(" {} |", lo) : fmt::format(" {}-{} (mean {:.0f}) |", lo, hi, cyc / run);
  for (int q = 0; q < 4; ++q) {
    std::vector<Estimate> e;
    for (const std::array<SeedResult, 2>& seed : results) e.push_back(seed[rule].q[q]);
    const Coverage c = coverage_of(e);
    row += " " + cell(c) + (c.seeds < run ? fmt::format(" [{} known]", c.seeds) : "") + " |";
    if (c.seeds >= 2 && !scene.target_error) {   // twins repeat their runs: pooled once
      pooled.in1[rule][q] += static_cast<int>(std::lround(c.within1 * c.seeds));
      pooled.in2[rule][q] += static_cast<int>(std::lround(c.within2 * c.seeds));
      pooled.n[rule][q] += c.seeds;
    }
  }
  if (!failed.empty()) {
    row += " failed: seed";
    for (int f : failed) row += fmt::format(" {}", f);
  }
  return row;
}

// The table (Markdown) of every scene under both rules, the pooled rows and the binomial errors.
std::string coverage_table(const CoverageOptions& o, const std::vector<CoverageScene>& scenes, const SeedRuns& runs) {
  std::ostringstream md;
  md << fmt::format("Coverage: {} seeds, N = {}, phi {}, mu {}, {} strain of pre-shear. Each cell: % of seeds within 1 / 2 "
                    "quoted errors of the seeds' mean (expected 68 / 95), and (rms of the deviations in units of their "
                    "quoted error; expected 1).\n\n",
                    o.seeds, o.base.particles, o.base.phi, o.base.mu, o.base.preshear_strain);
  md << "| scene | rule | seeds | cycles | eta* | N2 | Z | D_eff |\n|---|---|---|---|---|---|---|---|\n";
  Pooled pooled;
  for (std::size_t k = 0; k < scenes.size(); ++k)
    for (int rule = 0; rule < 2; ++rule)
      if (const auto row = scene_row(scenes[k], rule, runs.results[k], runs.failed[k], pooled)) md << *row << "\n";
  for (int rule = 0; rule < 2; ++rule) {
    std::string row = fmt::format("| all but the twins | {} | | |", rule_names[rule]);
    for (int q = 0; q < 4; ++q) {
      const double n = pooled.n[rule][q];
      row += n > 0 ? fmt::format(" {:.0f} / {:.0f} of {} |", 100 * pooled.in1[rule][q] / n, 100 * pooled.in2[rule][q] / n, pooled.n[rule][q])
                   : " - |";
    }
    md << row << "\n";
  }
  const double n1 = o.seeds, nall = o.seeds * static_cast<double>(scenes.size());
  md << fmt::format("\nBinomial standard error of a fraction: {:.0f} / {:.0f} points at 68 / 95% for {} seeds, {:.1f} / {:.1f} "
                    "for the {} of all scenes.\n",
                    100 * std::sqrt(0.68 * 0.32 / n1), 100 * std::sqrt(0.95 * 0.05 / n1), o.seeds,
                    100 * std::sqrt(0.68 * 0.32 / nall), 100 * std::sqrt(0.95 * 0.05 / nall), static_cast<int>(nall));
  return md.str();
}

void run_coverage(const CoverageOptions& o) {
  const std::vector<CoverageScene> scenes = selected_scenes(o);
  std::filesystem::create_directories(o.states);
  const std::string md = coverage_table(o, scenes, run_seeds(o, scenes));
  std::cout << md;
  if (!o.out.empty()) {
    std::ofstream f(o.out);
    if (!(f << md)) throw std::runtime_error("--out " + o.out + ": cannot write");
  }
}

}  // namespace

void register_coverage(CLI::App& app) {
  auto o = std::make_shared<CoverageOptions>();
  auto* cmd = app.add_subcommand("coverage", "Measure how often the quoted errors cover the scatter between seeds");
  cmd->add_option("--seeds", o->seeds, "Independent seeds per scene")->capture_default_str();
  add_scene_options(cmd, o->base, {"particles", "phi", "mu", "preshear_strain"});
  cmd->add_option("--length-factor", o->length_factor,
                  "Multiply the measured cycles of the scenes longer than the minimum of 20 (their twins' targets by its inverse square root)")
      ->capture_default_str()->check(CLI::Range(0.25, 100.0));
  cmd->add_option("--jobs,-j", o->jobs, "Runs at once")->capture_default_str();
  cmd->add_option("--states", o->states, "Directory of the finished runs (reused when present)")->capture_default_str();
  cmd->add_option("--scenes", o->only, "Only these scenes")->delimiter(',');
  cmd->add_option("--out", o->out, "Also write the table (Markdown) to this file");
  cmd->add_flag("--available", o->available, "Run nothing: the table of the finished runs in --states");
  cmd->callback([o]() { run_coverage(*o); });
}

}  // namespace shearfarm::cli
