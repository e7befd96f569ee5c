#include "sweep/status.hpp"

#include <cmath>
#include <map>
#include <vector>

#include <fmt/format.h>

#include "sweep/grid.hpp"
#include "sweep/progress.hpp"

namespace shearfarm {
namespace {

std::string describe_run(const sql::Statement& st, int first) {
  // columns first..first+4: protocol, phi, mu, gamma0, theta0
  std::string s = fmt::format("{:<3} phi={:.3g} mu={:.3g}", st.column_text(first), st.column_double(first + 1),
                              st.column_double(first + 2));
  if (!st.is_null(first + 3)) s += fmt::format(" gamma0={:.4g}", st.column_double(first + 3));
  if (!st.is_null(first + 4)) s += fmt::format(" theta0={:.4g}", st.column_double(first + 4));
  return s;
}

// What the report needs of a sweep after its line: its ETA, if it has runs left.
struct SweepLine {
  long long id = 0;
  int jobs = 1;
  bool live = false;
  long long unfinished = 0;
};

// The ETA of a sweep's unfinished runs: the cost model's estimate of what is left, scaled by how
// it compared with the wall time of the runs already done in the database.
std::string eta_text(sql::Connection& c, const SweepLine& s) {
  auto eta = c.prepare(
      "SELECT (SELECT sum(wall_seconds) / nullif(sum(cost_estimate), 0) FROM runs WHERE status = 'done' AND "
      "cost_estimate > 0 AND wall_seconds > 0), "
      "sum(coalesce(cost_estimate,0) * max(0.0, 1.0 - coalesce(strain,0) / max_strain)) FROM runs r "
      "JOIN sweep_runs s USING (run_key) WHERE s.sweep_id = ? AND r.status IN ('pending','running')");
  eta.bind(1, s.id);
  if (!eta.step()) return "";
  const double factor = eta.is_null(0) ? 1.0 : eta.column_double(0);
  const double left = eta.column_double(1) * factor / s.jobs;
  return fmt::format("ETA {}{} on {} jobs{}", s.live ? "" : "if resumed: ", format_duration(left), s.jobs,
                     eta.is_null(0) ? " (uncalibrated cost model: no run done yet)" : "");
}

// One line per sweep the database holds (a merged database holds one per shard and attempt):
// its grid, how many runs it had (and of how large a grid, for a shard), where and when it ran,
// how it ended, and where its runs stand now.
// `writer_alive`: a sweep or merge holds the database's lock now; only the latest unfinished sweep
// can be that writer, and any other that never finished was killed.
std::string describe_sweeps(sql::Connection& c, bool writer_alive, std::vector<SweepLine>& lines) {
  auto sweep = c.prepare(
      "SELECT sweep_id, grid_name, grid_text, started_at, finished_at, coalesce(status,''), coalesce(pid,0), "
      "coalesce(host,''), jobs, coalesce(runs_total,0), "
      "CAST(strftime('%s','now') - strftime('%s', heartbeat_at) AS INTEGER) FROM sweeps ORDER BY sweep_id");
  auto counts = c.prepare(
      "SELECT coalesce(sum(r.status = 'done'),0), coalesce(sum(r.status = 'running'),0), "
      "coalesce(sum(r.status = 'pending'),0), coalesce(sum(r.status = 'failed'),0), count(*) FROM runs r "
      "JOIN sweep_runs s USING (run_key) WHERE s.sweep_id = ?");
  std::map<std::string, std::size_t> grid_sizes;   // grid text -> runs in the grid
  std::string out;
  long long n = 0;
  long long latest_unfinished = 0;
  {
    auto latest = c.prepare("SELECT max(sweep_id) FROM sweeps WHERE finished_at IS NULL");
    if (latest.step() && !latest.is_null(0)) latest_unfinished = latest.column_int(0);
  }
  while (sweep.step()) {
    ++n;
    SweepLine line;
    line.id = sweep.column_int(0);
    line.jobs = std::max<int>(1, static_cast<int>(sweep.column_int(8)));
    const std::string grid_text = sweep.column_text(2);
    if (!grid_sizes.count(grid_text)) {
      try {
        grid_sizes[grid_text] = parse_grid(grid_text, "grid stored with sweep " + std::to_string(line.id)).scenes.size();
      } catch (const std::exception&) {
        grid_sizes[grid_text] = 0;   // a grid this build cannot read: its size is not shown
      }
    }
    const std::size_t grid_runs = grid_sizes[grid_text];
    const long long runs_total = sweep.column_int(9);
    std::string state = sweep.column_text(5);
    if (sweep.is_null(4)) {
      line.live = writer_alive && line.id == latest_unfinished;
      state = line.live ? fmt::format("running (pid {}, heartbeat {} s ago)", sweep.column_int(6), sweep.column_int(10))
                        : "interrupted (stopped without finishing, killed?): run the same sweep again to resume";
    }
    counts.bind(1, line.id);
    counts.step();
    line.unfinished = counts.column_int(1) + counts.column_int(2);
    out += fmt::format(
        "sweep #{}: grid {}, {} runs{}, {} jobs on {}, started {}{}: {}; its runs now: {} done, {} running, {} "
        "pending, {} failed\n",
        line.id, sweep.column_text(1), runs_total,
        grid_runs > 0 && static_cast<std::size_t>(runs_total) != grid_runs
            ? fmt::format(" (a shard of the grid's {})", grid_runs)
            : "",
        line.jobs, sweep.column_text(7), sweep.column_text(3),
        sweep.is_null(4) ? "" : ", finished " + sweep.column_text(4), state, counts.column_int(0),
        counts.column_int(1), counts.column_int(2), counts.column_int(3));
    counts.reset();
    lines.push_back(line);
  }
  if (n == 0) return "no sweep has run on this database\n";
  return out;
}

}  // namespace

std::string status_report(Database& db, bool writer_alive) {
  sql::Connection& c = db.connection();
  std::string out = fmt::format("database {} (schema version {})\n", db.file().string(), db.schema_version());
  std::vector<SweepLine> sweeps;
  out += describe_sweeps(c, writer_alive, sweeps);

  std::map<std::string, long long> counts;
  long long total = 0;
  auto count = c.prepare("SELECT status, count(*) FROM runs GROUP BY status");
  while (count.step()) {
    counts[count.column_text(0)] = count.column_int(1);
    total += count.column_int(1);
  }
  out += fmt::format("runs in the database: {} total: {} done, {} running, {} pending, {} failed\n", total,
                     counts["done"], counts["running"], counts["pending"], counts["failed"]);

  auto running = c.prepare(
      "SELECT run_key, protocol, phi, mu, gamma0, theta0, coalesce(strain,0), max_strain, attempts, dt_halvings, "
      "status FROM runs WHERE status = 'running' OR (status = 'pending' AND strain > 0) ORDER BY status, run_key");
  bool header = false;
  while (running.step()) {
    if (!header) out += "in progress (running, or checkpointed and pending):\n";
    header = true;
    out += fmt::format("  {} {}  {}  strain {:.4g}/{:.4g}  attempt {}{}\n", running.column_text(0),
                       describe_run(running, 1), running.column_text(10), running.column_double(6),
                       running.column_double(7), running.column_int(8),
                       running.column_int(9) ? fmt::format(", dt halved {}x", running.column_int(9)) : "");
  }

  auto failed = c.prepare(
      "SELECT run_key, protocol, phi, mu, gamma0, theta0, coalesce(error,''), attempts FROM runs "
      "WHERE status = 'failed' ORDER BY run_key");
  header = false;
  while (failed.step()) {
    if (!header) out += "failed (rerun with --retry-failed):\n";
    header = true;
    out += fmt::format("  {} {}  after {} attempt(s): {}\n", failed.column_text(0), describe_run(failed, 1),
                       failed.column_int(7), failed.column_text(6));
  }

  // The ETA of each sweep with unfinished runs that no later sweep holds: a resumed or
  // resubmitted shard is a later sweep of the same runs, and its ETA is the one that counts.
  auto superseded = c.prepare(
      "SELECT NOT EXISTS (SELECT 1 FROM sweep_runs a JOIN runs r USING (run_key) WHERE a.sweep_id = ?1 AND "
      "r.status IN ('pending','running') AND NOT EXISTS (SELECT 1 FROM sweep_runs b WHERE b.run_key = a.run_key "
      "AND b.sweep_id > ?1))");
  for (const SweepLine& s : sweeps) {
    if (s.unfinished == 0) continue;
    superseded.bind(1, s.id);
    superseded.step();
    const bool later = superseded.column_int(0) != 0;
    superseded.reset();
    if (!later) out += fmt::format("sweep #{}: {} runs unfinished, {}\n", s.id, s.unfinished, eta_text(c, s));
  }
  if (total > 0 && counts["done"] == total) out += "all runs in the database are done\n";
  return out;
}

}  // namespace shearfarm
