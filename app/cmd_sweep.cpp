// `shearfarm sweep` and `shearfarm status`: farm a grid into a results database, and report on it.
//
// Exit codes of `sweep`: 0 every run done; 3 finished, but some runs failed (see `status`);
// 128 + signal when stopped by SIGINT, SIGTERM or SIGUSR1 (in-flight runs checkpointed);
// 2 bad input (grid); 1 any other error.
#include <filesystem>
#include <iostream>
#include <memory>

#include "app/commands.hpp"
#include "sweep/database.hpp"
#include "sweep/farm.hpp"
#include "sweep/grid.hpp"
#include "sweep/signals.hpp"
#include "sweep/status.hpp"

namespace shearfarm::cli {
namespace {

constexpr int exit_failed_runs = 3;

// The command that continues this sweep, for the message after an interruption.
std::string resume_command(const SweepOptions& o) {
  std::string cmd = "shearfarm sweep " + o.grid + " --db " + o.db.string();
  if (o.jobs > 0) cmd += " --jobs " + std::to_string(o.jobs);
  return cmd;
}

void sweep_command(SweepOptions o) {
  if (o.db.empty()) o.db = std::filesystem::path("results") / (load_grid(o.grid).name + ".sqlite");
  const SweepSummary s = run_sweep(o);
  std::cout << "sweep " << s.grid_name << ": " << s.total << " runs: " << s.skipped_done << " done before, "
            << s.executed << " executed (" << s.done << " done, " << s.failed << " failed, " << s.interrupted
            << " interrupted)";
  if (s.skipped_failed) std::cout << ", " << s.skipped_failed << " failed before (not retried)";
  std::cout << "; database " << o.db.string() << std::endl;
  if (s.signal) {
    std::cerr << "shearfarm: stopped by " << signal_name(s.signal) << "; in-flight runs are checkpointed.\n"
              << "Resume with: " << resume_command(o) << "\n";
    throw CLI::RuntimeError(128 + s.signal);
  }
  if (s.failed + s.skipped_failed > 0) {
    std::cerr << "shearfarm: " << s.failed + s.skipped_failed << " runs failed; see `shearfarm status --db "
              << o.db.string() << "`; rerun them with --retry-failed\n";
    throw CLI::RuntimeError(exit_failed_runs);
  }
}

void status_command(const std::filesystem::path& db) {
  if (!std::filesystem::exists(db)) throw InputError("--db " + db.string() + ": no such database");
  Database d(db, false);
  std::cout << status_report(d);
}

}  // namespace

void register_sweep(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  auto* cmd = app.add_subcommand("sweep", "Run every scene of a grid into a results database (resumable)");
  cmd->add_option("grid", o->grid, "Grid TOML file, or a shipped grid: quick, paper")->capture_default_str();
  cmd->add_option("--db", o->db, "Results database (default results/<grid name>.sqlite)");
  cmd->add_option("--jobs,-j", o->jobs, "Runs at once, one per thread (default: all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--retry-failed", o->retry_failed, "Run again the runs that failed before");
  cmd->footer(
      "Rerunning the same command skips finished runs and resumes interrupted ones from their checkpoints.\n"
      "Exit codes: 0 all done, 3 some runs failed, 128+signal interrupted, 2 bad grid, 1 other errors.");
  cmd->callback([o] { sweep_command(*o); });

  auto db = std::make_shared<std::filesystem::path>();
  auto* st = app.add_subcommand("status", "Show the runs of a results database: counts, running, failed, ETA");
  st->add_option("--db", *db, "Results database")->required();
  st->callback([db] { status_command(*db); });
}

}  // namespace shearfarm::cli
