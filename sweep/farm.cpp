#include "sweep/farm.hpp"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <chrono>
#include <condition_variable>
#include <map>
#include <set>
#include <system_error>
#include <thread>

#include <fmt/format.h>
#include <omp.h>

#include "sweep/console.hpp"
#include "sweep/cost_model.hpp"
#include "sweep/database.hpp"
#include "sweep/database_lock.hpp"
#include "sweep/grid.hpp"
#include "sweep/preshear_store.hpp"
#include "sweep/progress.hpp"
#include "sweep/run_directory.hpp"
#include "sweep/run_executor.hpp"
#include "sweep/scene_io.hpp"
#include "sweep/signals.hpp"

namespace shearfarm {

std::vector<PlannedRun> plan_runs(const Grid& grid, const CostModel& cost) {
  std::vector<PlannedRun> runs;
  for (const Scene& s : grid.scenes) {
    PlannedRun r;
    r.key = run_key(s);
    r.scene = s;
    r.params_json = canonical_text(canonical_params(s));
    r.preshear_key = s.preshear_strain > 0 ? preshear_key(s) : "";
    r.cost_seconds = cost.measured_seconds(s);
    runs.push_back(std::move(r));
  }
  return runs;
}

namespace {

// The runs of the shard, in grid order; logs how the grid splits, and warns when keeping
// pre-shear groups together makes the shards uneven (idle nodes of a job array).
std::vector<PlannedRun> shard_runs(std::vector<PlannedRun> runs, const Shard& shard, spdlog::logger& log) {
  std::map<long long, int> sizes;   // shard -> runs, for the shards that get any
  std::set<std::string> groups;
  for (const PlannedRun& r : runs) {
    ++sizes[shard_of(r, shard.count, shard.by)];
    groups.insert(shard_key(r, shard.by));
  }
  const long long idle = shard.count - static_cast<long long>(sizes.size());
  int largest = 0;
  for (const auto& [k, n] : sizes) largest = std::max(largest, n);
  const std::size_t all = runs.size();
  std::erase_if(runs, [&](const PlannedRun& r) { return !in_shard(r, shard); });
  log.info("shard {} by {} key: {} of the grid's {} runs; the grid's {} {} split into shards of up to {} runs{}",
           shard.text(), to_string(shard.by), runs.size(), all, groups.size(),
           shard.by == ShardBy::preshear ? "pre-shear groups" : "runs", largest,
           idle > 0 ? fmt::format(", {} of {} shards get none", idle, shard.count) : "");
  const double mean = static_cast<double>(all) / static_cast<double>(shard.count);
  if (shard.by == ShardBy::preshear && all > groups.size() && (idle > 0 || largest > 2 * mean))
    log.warn("shard {}: uneven shards ({} of {} get no runs, the largest {} runs against a mean of {:.1f}), as "
             "the grid's {} runs fall into only {} groups by pre-shear state, each group kept in one shard; "
             "--shard-by run spreads the runs evenly, each shard computing the pre-shears its runs need",
             shard.text(), idle, shard.count, largest, mean, all, groups.size());
  return runs;
}

// Redraws the status line (terminal) or logs it (otherwise) and keeps the sweep's heartbeat.
class Reporter {
 public:
  Reporter(const SweepLog& log, const Progress& progress, Database& db, long long sweep_id)
      : log_(log), progress_(progress), db_(db), sweep_id_(sweep_id), thread_([this] { loop(); }) {}
  ~Reporter() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    thread_.join();
    log_.console->clear_status();
  }

 private:
  void loop() {
    using namespace std::chrono;
    const auto log_every = seconds(30), beat_every = seconds(10);
    auto last_log = steady_clock::now(), last_beat = steady_clock::now();
    std::unique_lock lock(mutex_);
    while (!wake_.wait_for(lock, milliseconds(500), [this] { return stop_; })) {
      const auto now = steady_clock::now();
      if (log_.tty) log_.console->set_status(progress_.line());
      if (now - last_log >= log_every) {
        // On a terminal the line is live already: the log file gets it at debug level.
        log_.logger->log(log_.tty ? spdlog::level::debug : spdlog::level::info, progress_.line());
        last_log = now;
      }
      if (now - last_beat >= beat_every) {
        try {
          db_.heartbeat(sweep_id_);
        } catch (const std::exception& e) {
          log_.logger->warn("heartbeat: {}", e.what());
        }
        last_beat = now;
      }
    }
  }

  const SweepLog& log_;
  const Progress& progress_;
  Database& db_;
  long long sweep_id_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::thread thread_;
};

// A retry is a real one: forget which pre-shears were unstable before.
void forget_failed_preshears(const RunDirectory& dir) {
  for (const auto& f : std::filesystem::directory_iterator(dir.root))
    if (f.path().extension() == ".failed") std::filesystem::remove(f.path());
}

// What is left to do, longest first (ties by key: the order never depends on the input order);
// counts the runs skipped into summary.
std::vector<std::size_t> runs_to_do(const std::vector<PlannedRun>& runs, const std::vector<RunState>& states,
                                    const RunDirectory& dir, bool retry_failed, SweepSummary& summary) {
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    switch (states[i].status) {
      case RunStatus::done:
        ++summary.skipped_done;
        std::filesystem::remove(dir.checkpoint(runs[i].key));   // left over by a kill after the commit
        break;
      case RunStatus::failed:
        if (retry_failed) todo.push_back(i);
        else ++summary.skipped_failed;
        break;
      default: todo.push_back(i);
    }
  }
  std::sort(todo.begin(), todo.end(), [&](std::size_t a, std::size_t b) { return longest_first(runs[a], runs[b]); });
  return todo;
}

// The work ahead for the ETA: the runs, and each pre-shear not yet on disk, once.
double work_ahead(const std::vector<PlannedRun>& runs, const std::vector<std::size_t>& todo, const RunDirectory& dir,
                  const CostModel& cost) {
  double work = 0;
  std::set<std::string> preshears;
  for (std::size_t i : todo) {
    work += runs[i].cost_seconds;
    if (!runs[i].preshear_key.empty() && preshears.insert(runs[i].preshear_key).second &&
        !std::filesystem::exists(dir.preshear_state(runs[i].preshear_key)))
      work += cost.preshear_seconds(runs[i].scene);
  }
  return work;
}

// Runs `todo` on `jobs` threads, the status line and heartbeat kept meanwhile, until done or a
// stop signal; counts how they ended into summary. Returns the first error of the farm itself
// (database, disk), which stops the sweep, or empty.
std::string execute_runs(const std::vector<PlannedRun>& runs, const std::vector<RunState>& states,
                         const std::vector<std::size_t>& todo, RunEnvironment& env, const SweepLog& log, int jobs,
                         SweepSummary& summary) {
  std::atomic<int> executed{0}, done{0}, failed{0}, interrupted{0};
  std::string fault;
  std::mutex fault_mutex;
  {
    Reporter reporter(log, env.progress, env.db, summary.sweep_id);
    const long long n = static_cast<long long>(todo.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(jobs)
    for (long long k = 0; k < n; ++k) {
      if (stop_signal()) continue;   // not started: stays pending
      const std::size_t i = todo[static_cast<std::size_t>(k)];
      ++executed;
      env.progress.run_started();
      RunEnd end = RunEnd::interrupted;
      try {
        end = execute_run(runs[i], states[i], env);
      } catch (const std::exception& e) {
        std::lock_guard guard(fault_mutex);
        const bool storage = dynamic_cast<const std::system_error*>(&e) != nullptr;   // StorageError, filesystem_error
        if (fault.empty())
          fault = fmt::format("run {}: {}{}", runs[i].key, e.what(),
                              storage ? "; a fault of the storage, not of the run: nothing about the run was recorded "
                                        "and it keeps its last checkpoint; fix the storage (free space) and rerun the "
                                        "same command to resume"
                                      : "");
        log.logger->error("run {}: {}; stopping the sweep", runs[i].key, e.what());
        request_stop(SIGTERM);
      }
      env.progress.run_ended(end == RunEnd::done, end == RunEnd::failed);
      (end == RunEnd::done ? done : end == RunEnd::failed ? failed : interrupted)++;
    }
  }
  summary.executed = executed;
  summary.done = done;
  summary.failed = failed;
  summary.interrupted = interrupted;
  return fault;
}

// Closes the sweep's row with how it ended and logs that.
void finish_sweep(Database& db, const SweepSummary& summary, bool fault, spdlog::logger& log) {
  const int failed_now = summary.skipped_failed + summary.failed;
  const bool complete = summary.skipped_done + summary.done + failed_now == summary.total;
  const char* status = fault ? "error" : summary.signal ? "interrupted" : failed_now ? "incomplete" : "done";
  db.end_sweep(summary.sweep_id, complete && failed_now == 0 ? "done" : status, summary.executed, failed_now);
  log.info("sweep {}: {} runs executed ({} done, {} failed, {} interrupted); {} of {} runs done", status,
           summary.executed, summary.done, summary.failed, summary.interrupted, summary.skipped_done + summary.done,
           summary.total);
}

}  // namespace

SweepSummary run_sweep(const SweepOptions& options) {
  const Grid grid = load_grid(options.grid);
  if (options.db.empty()) throw InputError("--db: a database file is needed");
  if (options.db.has_parent_path()) std::filesystem::create_directories(options.db.parent_path());
  DatabaseLock lock(options.db);
  // Every path to the database (a symlink, a relative one) shares its run directory and log.
  const std::filesystem::path file = std::filesystem::canonical(options.db);
  Database db(file, OpenMode::write);   // refuses a foreign or damaged file before anything is written
  db.close_abandoned();
  const RunDirectory dir(file);
  std::filesystem::create_directories(dir.root);
  const SweepLog log = make_sweep_log(log_file_for(file));
  if (options.retry_failed) forget_failed_preshears(dir);

  const CostModel cost;
  std::vector<PlannedRun> runs = plan_runs(grid, cost);
  const int jobs = options.jobs > 0 ? options.jobs : omp_get_num_procs();
  SweepSummary summary;
  summary.grid_name = grid.name;
  summary.grid_total = static_cast<int>(runs.size());
  if (options.shard) runs = shard_runs(std::move(runs), *options.shard, *log.logger);
  summary.total = static_cast<int>(runs.size());
  summary.sweep_id = db.begin_sweep(grid.name, grid.text, jobs, summary.total);
  const std::vector<RunState> states = db.register_runs(summary.sweep_id, runs);
  const std::vector<std::size_t> todo = runs_to_do(runs, states, dir, options.retry_failed, summary);
  log.logger->info("grid {} ({}){}: {} runs, {} done before, {} failed before{}, {} to run on {} threads; database {}",
                   grid.name, grid.source, options.shard ? " shard " + options.shard->text() : "", summary.total,
                   summary.skipped_done, summary.skipped_failed,
                   summary.skipped_failed && !options.retry_failed ? " (use --retry-failed to rerun them)" : "",
                   todo.size(), jobs, options.db.string());

  Progress progress(summary.total, summary.skipped_done, summary.skipped_failed, work_ahead(runs, todo, dir, cost), jobs);
  PreshearStore preshear(dir, grid.farm, progress, *log.logger, cost);
  RunEnvironment env{db, preshear, dir, grid.farm, progress, *log.logger, cost};
  StopSignals signals;
  const std::string fault = execute_runs(runs, states, todo, env, log, jobs, summary);
  summary.signal = fault.empty() ? stop_signal() : 0;
  finish_sweep(db, summary, !fault.empty(), *log.logger);
  if (!fault.empty()) throw std::runtime_error(fault);
  return summary;
}

}  // namespace shearfarm
