// `shearfarm run`: one scene from the command line; its rheology printed, or written as JSON.
#include <cmath>
#include <fstream>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "app/scene_options.hpp"
#include "engine/configuration.hpp"
#include "engine/simulation.hpp"
#include "sweep/scene_io.hpp"
#include "sweep/step_edge.hpp"

namespace shearfarm::cli {

namespace {

struct RunOptions {
  std::string save_config, json, series, cycles, gofr;
  int series_every = 100;
  bool allow_unstable_dt = false;
  bool phi_given = false, particles_given = false;   // refused with --init, which sets both
  Scene scene;
};

std::ofstream open_out(const std::string& path, const char* flag) {
  std::ofstream f(path);
  if (!f) throw InputError(std::string(flag) + " = '" + path + "': cannot open for writing");
  return f;
}

void write_json(const std::string& path, const nlohmann::json& j) {
  if (path == "-") {
    std::cout << j.dump(2) << std::endl;
  } else {
    auto f = open_out(path, "--json");
    f << j.dump(2) << '\n';
  }
}

// A value with its standard error, or "(no error: too few cycles)" where it is unknown.
std::string with_error(const Estimate& e) {
  if (std::isnan(e.err)) return fmt::format("{:.5g} (no error: too few cycles)", e.value);
  return fmt::format("{:.5g} +- {:.2g}", e.value, e.err);
}

// The run's rheology as text, for a reader at a terminal (--json gives every field).
void print_summary(const Scene& s, const RunResult& r, double us_per_step) {
  std::cout << describe_scene(s) << '\n'
            << fmt::format("  measured cycles {} ({} transient), strain {:.4g}; {} steps of dt {:.4g}, wall {:.1f} s "
                           "({:.1f} us/step)\n",
                           r.cycles, r.transient_cycles, r.strain, r.steps, r.dt, r.wall_seconds, us_per_step);
  const std::pair<const char*, const SplitEstimate*> splits[] = {
      {"eta*", &r.eta_star}, {"eta'", &r.eta_prime}, {"eta''", &r.eta_dprime}, {"N1", &r.N1}, {"N2", &r.N2}};
  for (const auto& [name, e] : splits)
    std::cout << fmt::format("  {:<6} {}   (hydrodynamic {:.5g}, contact {:.5g})\n", name, with_error(e->total),
                             e->hydro.value, e->contact.value);
  std::cout << fmt::format("  {:<6} {}\n  {:<6} {}\n", "Z", with_error(r.Z), "D_eff", with_error(r.D_eff))
            << "  (viscosities relative to eta0, N1 and N2 over eta0 gdot; --json FILE for every field)\n";
}

void run_scene(RunOptions& o) {
  Scene& s = o.scene;
  if (s.init_file && (o.phi_given || o.particles_given))
    throw InputError(fmt::format("{}: not allowed with --init, whose configuration sets the number of particles and the "
                                 "volume fraction; allowed: --init alone, or --phi and --particles without it",
                                 o.phi_given ? "--phi" : "--particles"));
  s.validate();
  check_step_edge(s, o.allow_unstable_dt, "--allow-unstable-dt");

  std::optional<Simulation> sim;
  if (s.init_file) {
    std::ifstream f(*s.init_file);
    if (!f) throw InputError("--init = '" + *s.init_file + "': cannot open");
    State start = read_configuration(f, s.radius_ratio);
    s.particles = start.size();
    s.phi = start.volume_fraction();
    sim.emplace(s, std::move(start));
  } else {
    sim.emplace(s);
  }
  std::vector<std::array<double, 12>> series;
  if (!o.series.empty()) sim->set_series_sink(&series, o.series_every);
  if (!o.gofr.empty()) sim->enable_pair_distribution(PairDistributionSpec{});

  sim->run_preshear();
  while (sim->advance_cycle()) {
  }
  const RunResult r = sim->result();

  nlohmann::json j = scene_to_json(sim->scene());
  const nlohmann::json results = result_to_json(r);
  for (auto& [k, v] : results.items()) j[k] = v;
  j["integrator"] = to_string(s.integrator);
  j["dt"] = sim->time_step();
  j["dt_stretch"] = sim->scene().step_stretch();
  j["solver_iterations_per_step"] = r.solver_iterations;
  j["us_per_step"] = r.steps > 0 ? 1e6 * r.wall_seconds / static_cast<double>(r.steps) : 0.0;
  const double total_strain = s.preshear_strain + r.strain;
  j["strain_per_second"] = r.wall_seconds > 0 ? total_strain / r.wall_seconds : 0.0;
  if (!o.json.empty()) write_json(o.json, j);
  if (o.json != "-") print_summary(sim->scene(), r, j["us_per_step"].get<double>());

  if (!o.save_config.empty()) {
    auto f = open_out(o.save_config, "--save-config");
    write_configuration(f, sim->state());
  }
  if (!o.series.empty()) {
    auto f = open_out(o.series, "--series");
    f.precision(10);
    f << Simulation::series_header() << '\n';
    for (const auto& row : series) {
      for (std::size_t k = 0; k < row.size(); ++k) f << (k ? "," : "") << row[k];
      f << '\n';
    }
  }
  if (!o.cycles.empty()) {
    auto f = open_out(o.cycles, "--cycles");
    f.precision(12);
    f << "cycle,strain,wall_seconds,eta_prime,eta_prime_hydro,eta_prime_contact,eta_dprime,eta_dprime_hydro,"
         "eta_dprime_contact,eta_star,eta_star_hydro,eta_star_contact,N1,N1_hydro,N1_contact,N2,N2_hydro,N2_contact,Z,"
         "eta_star_running,eta_star_running_err\n";
    for (const CycleRecord& c : sim->cycles()) {
      f << c.cycle << ',' << c.strain << ',' << c.wall_seconds;
      for (const Split* p : {&c.eta_prime, &c.eta_dprime, &c.eta_star, &c.N1, &c.N2})
        f << ',' << p->total << ',' << p->hydro << ',' << p->contact;
      f << ',' << c.Z << ',' << c.eta_star_running << ',' << c.eta_star_running_err << '\n';
    }
  }
  if (!o.gofr.empty()) {
    auto f = open_out(o.gofr, "--gofr");
    f << "h_lo,h_hi,theta_lo,theta_hi,g\n";
    for (const auto& row : sim->pair_distribution())
      f << row[0] << ',' << row[1] << ',' << row[2] << ',' << row[3] << ',' << row[4] << '\n';
  }
}

}  // namespace

void register_run(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  auto* cmd = app.add_subcommand("run", "Simulate one scene and print its rheology");
  add_scene_options(cmd, o->scene);
  cmd->add_option("--save-config", o->save_config, "Write the final configuration to this file");
  cmd->add_option("--json", o->json, "Write results as JSON to this file ('-' = stdout)");
  cmd->add_option("--series", o->series, "Write a CSV time series of strain, stress and contacts");
  cmd->add_option("--series-every", o->series_every, "Steps between series rows")->capture_default_str()
      ->check(CLI::Range(1, 1000000000));
  cmd->add_option("--cycles", o->cycles, "Write the per-cycle table as CSV");
  cmd->add_option("--gofr", o->gofr, "Record g(h, theta) at cycle ends and write it as CSV");
  cmd->add_flag("--allow-unstable-dt", o->allow_unstable_dt,
                "Run a --dt beyond the integrator's known stability edge (refused otherwise)");
  cmd->callback([o, cmd]() {
    o->phi_given = cmd->get_option("--phi")->count() > 0;
    o->particles_given = cmd->get_option("--particles")->count() > 0;
    run_scene(*o);
  });
}

}  // namespace shearfarm::cli
