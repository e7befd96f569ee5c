// `shearfarm validate`: run a validation grid (resumable, like any sweep), tabulate the model's
// two-sphere resistances into the same database, and write DIR/validation.md with its figures,
// drawn by reports/make_validation.py from the database alone.
//
// Exit codes: 0 report written and every run done; 3 report written, but some runs failed;
// 128 + signal interrupted (rerun the same command to resume); 2 bad input; 1 other errors.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "app/commands.hpp"
#include "app/data_files.hpp"
#include "sweep/database.hpp"
#include "sweep/farm.hpp"
#include "sweep/signals.hpp"
#include "sweep/validation.hpp"

namespace shearfarm::cli {
namespace {

constexpr int exit_failed_runs = 3;

struct ValidateOptions {
  std::filesystem::path db;
  std::string grid = "quick";
  std::string out = "validation";
  std::string notes;   // Markdown explanations of verdicts, one section per check (make_validation.py)
  int jobs = 0;
};

void validate_command(const ValidateOptions& o) {
  const std::vector<std::string> grids = validation_grids(o.grid);   // bad --grid: exit 2 first
  std::vector<std::string> notes;
  if (!o.notes.empty()) {
    notes = {"--notes", o.notes};
    // A bad notes file is refused before the grid runs, not after hours of it.
    std::vector<std::string> check = notes;
    check.push_back("--check-notes");
    if (const int code = run_report_python(data_file("reports/make_validation.py"), check); code != 0)
      throw CLI::RuntimeError(code);
  }
  int failed = 0;
  for (const std::string& grid : grids) {
    SweepOptions s;
    s.grid = grid;
    s.db = o.db;
    s.jobs = o.jobs;
    const SweepSummary r = run_sweep(s);
    std::cout << "validate: grid " << r.grid_name << ": " << r.total << " runs, " << r.skipped_done
              << " done before, " << r.done << " done now, " << r.failed + r.skipped_failed << " failed" << std::endl;
    if (r.signal) {
      std::cerr << "shearfarm: stopped by " << signal_name(r.signal) << "; in-flight runs are checkpointed.\n"
                << "Resume with: shearfarm validate --db " << o.db.string() << " --grid " << o.grid << "\n";
      throw CLI::RuntimeError(128 + r.signal);
    }
    failed += r.failed + r.skipped_failed;
  }
  {
    Database d(o.db);
    store_resistances(d, model_resistances({1.0, 1.4}));
  }
  std::vector<std::string> args = {"--db", o.db.string(), "--grid", o.grid, "--out", o.out};
  args.insert(args.end(), notes.begin(), notes.end());
  if (const int code = run_report_python(data_file("reports/make_validation.py"), args); code != 0)
    throw CLI::RuntimeError(code);
  if (failed > 0) {
    std::cerr << "shearfarm: " << failed << " runs failed (their checks are UNDECIDED); see `shearfarm status --db "
              << o.db.string() << "`\n";
    throw CLI::RuntimeError(exit_failed_runs);
  }
}

}  // namespace

void register_validate(CLI::App& app) {
  auto o = std::make_shared<ValidateOptions>();
  auto* cmd = app.add_subcommand(
      "validate", "Run a validation grid and write DIR/validation.md: the paper's claims and published results, "
                  "each with its number and PASS, FAIL or UNDECIDED");
  cmd->add_option("--db", o->db, "Results database (created, or resumed)")->required();
  cmd->add_option("--grid", o->grid,
                  "quick: small N and strains, minutes (CI); full: the paper grid plus the scenes the checks need")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output directory of validation.md and its figures")->capture_default_str();
  cmd->add_option("--notes", o->notes,
                  "Markdown explanations of verdicts (a section '## <check>' each), printed under those checks");
  cmd->add_option("--jobs,-j", o->jobs, "Runs at once, one per thread (default: all cores)")->check(CLI::NonNegativeNumber);
  cmd->footer(
      "Rerunning the same command skips finished runs and resumes interrupted ones. The full grid in pieces:\n"
      "`shearfarm sweep validate-full` and `shearfarm sweep paper` (sharded, then `shearfarm merge`), then\n"
      "`shearfarm validate --grid full --db MERGED`, which finds the runs done and writes the report.\n"
      "Exit codes: 0 report written, all runs done; 3 report written, some runs failed; 128+signal interrupted;\n"
      "2 bad input; 1 other errors.");
  cmd->callback([o] { validate_command(*o); });
}

}  // namespace shearfarm::cli
