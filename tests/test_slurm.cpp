// The cluster path on a real SLURM (docs/cluster.md): a one-node cluster brought up by
// scripts/slurm-local.sh runs the shipped job-array script scripts/slurm/sweep-array.sh and the
// merge job scripts/slurm/merge.sh, as a user submits them. One task is interrupted through the
// scheduler and resubmitted, the merge job waits for the array, and the merged database must hold
// the same numbers, value by value, as the same grid swept unsharded on this machine. A second
// array of one task runs into a real time limit and must get SIGUSR1 before it.
//
// Exits with 77 (ctest: skipped) only when SLURM cannot run here: scripts/setup.sh installs it.
#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "sweep/grid.hpp"
#include "sweep/planned_run.hpp"
#include "sweep/scene_io.hpp"
#include "sweep/shard.hpp"

#include "process_support.hpp"

namespace fs = std::filesystem;
using namespace shearfarm::test;   // scratch, write_file, read_file, spawn, wait_for, dump, count
using namespace std::chrono_literals;

namespace {

// Twelve runs at N = 50, OS and RS at three amplitudes from two pre-shear states, a few seconds
// each: enough for one task to be caught with a checkpoint on disk and work still ahead.
const char* array_grid = R"(name = "slurm-array"
[scene]
particles = 50
phi = 0.5
mu = 0.5
stokes = 1
integrator = "explicit"
dt = 0.01
preshear_strain = 0.5
strain = 24
[axes]
gamma0 = [0.1, 0.2, 0.4]
seed = [1, 4]
protocol = ["os", "rs"]
[sweep]
checkpoint_cycles = 1
)";
constexpr int array_runs = 12;
constexpr int shards = 3;

// One run that cannot end within its task's two minutes, checkpointing every cycle.
const char* limit_grid = R"(name = "slurm-limit"
[scene]
particles = 100
phi = 0.5
mu = 0.5
stokes = 1
integrator = "explicit"
dt = 0.01
preshear_strain = 0.5
strain = 5000
protocol = "os"
gamma0 = 0.2
[sweep]
checkpoint_cycles = 1
)";

const fs::path& dir() { return scratch("shearfarm-slurm"); }
const fs::path source = SHEARFARM_SOURCE_DIR;

struct Shell {
  int code;
  std::string out;   // stdout and stderr
};

// A shell command in the scratch directory, to its end.
Shell sh(const std::string& command) {
  const std::string full = "cd '" + dir().string() + "' && { " + command + "; } 2>&1";
  FILE* p = ::popen(full.c_str(), "r");
  REQUIRE(p != nullptr);
  std::string out;
  char buf[4096];
  while (const std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

std::string sh_ok(const std::string& command) {
  const Shell s = sh(command);
  INFO(command << "\n" << s.out);
  REQUIRE(s.code == 0);
  return s.out;
}

// `path` in single quotes, for the shell.
std::string quoted(const fs::path& path) {
  std::string q = "'";
  q += path.string();
  q += "'";
  return q;
}

std::string slurm_local(const std::string& verb, const fs::path& folder) {
  std::string command = quoted(source / "scripts/slurm-local.sh");
  command += " ";
  command += verb;
  command += " ";
  command += quoted(folder);
  return command;
}

// The cluster, stopped when the test ends however it ends (a watcher stops it should this process
// be killed before its destructors run).
class Cluster {
 public:
  Cluster() : dir_(make_temp_dir("shearfarm-slurm-cluster")) {
    const auto t0 = std::chrono::steady_clock::now();
    const Shell s = sh(slurm_local("start", dir_) + " --owner " + std::to_string(::getpid()));
    if (s.code == 77) {
      std::cout << "test_slurm: skipped: SLURM cannot run on this machine:\n" << s.out << std::flush;
      fs::remove_all(dir_);
      std::exit(77);
    }
    INFO(s.out);
    REQUIRE(s.code == 0);
    up_ = true;
    startup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ::setenv("SLURM_CONF", (dir_ / "slurm.conf").c_str(), 1);
  }
  ~Cluster() {
    if (up_) sh(slurm_local("stop", dir_));
  }
  Cluster(const Cluster&) = delete;
  Cluster& operator=(const Cluster&) = delete;
  double startup_seconds = 0;

 private:
  fs::path dir_;
  bool up_ = false;
};

// scontrol's fields of a job (an array task as ARRAY_K), empty when SLURM knows no such job.
std::map<std::string, std::string> job(const std::string& id) {
  const Shell s = sh("scontrol --oneliner show job " + id);
  std::map<std::string, std::string> fields;
  if (s.code != 0) return fields;
  static const std::regex field(R"(([A-Za-z:]+)=(\S*))");
  const std::string line = s.out.substr(0, s.out.find('\n'));
  for (std::sregex_iterator it(line.begin(), line.end(), field), end; it != end; ++it) fields[(*it)[1]] = (*it)[2];
  return fields;
}

bool ended(const std::map<std::string, std::string>& j) {
  static const std::set<std::string> final_states = {"COMPLETED", "FAILED", "TIMEOUT", "CANCELLED", "NODE_FAIL",
                                                     "OUT_OF_MEMORY", "PREEMPTED", "BOOT_FAIL", "DEADLINE"};
  return j.count("JobState") && final_states.count(j.at("JobState"));
}

template <class Done>
void wait_until(Done done, std::chrono::seconds timeout, const std::string& what) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) {
      INFO(sh("squeue; sinfo").out);
      FAIL("timed out waiting for " << what);
    }
    std::this_thread::sleep_for(200ms);
  }
}

std::map<std::string, std::string> wait_for_end(const std::string& id, std::chrono::seconds timeout) {
  std::map<std::string, std::string> j;
  wait_until([&] { return ended(j = job(id)); }, timeout, "job " + id + " to end");
  return j;
}

// "00:01:05" (or "1-00:01:05") in seconds.
double slurm_seconds(const std::string& t) {
  int d = 0, h = 0, m = 0, s = 0;
  if (std::sscanf(t.c_str(), "%d-%d:%d:%d", &d, &h, &m, &s) == 4) return ((d * 24 + h) * 60 + m) * 60 + s;
  if (std::sscanf(t.c_str(), "%d:%d:%d", &h, &m, &s) == 3) return (h * 60 + m) * 60 + s;
  if (std::sscanf(t.c_str(), "%d:%d", &m, &s) == 2) return m * 60 + s;
  return -1;
}

std::string shard_name(const std::string& grid, int k, int n) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "%s.shard-%02d-of-%d.sqlite", grid.c_str(), k, n);
  return buf;
}

std::vector<fs::path> files_ending(const fs::path& folder, const std::string& suffix) {
  std::vector<fs::path> out;
  if (!fs::is_directory(folder)) return out;
  for (const auto& f : fs::directory_iterator(folder)) {
    const std::string name = f.path().filename().string();
    if (name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      out.push_back(f.path());
  }
  return out;
}

// A checkpoint of a run (not of a pre-shear) in a live task's local run directory.
bool run_checkpoint_in_local(const std::string& name) {
  std::error_code ec;
  for (const auto& task : fs::directory_iterator(dir() / "local", ec))
    for (const fs::path& c : files_ending(task.path() / (name + ".runs"), ".ckpt"))
      if (c.filename().string().rfind("preshear-", 0) != 0) return true;
  return false;
}

// A child process killed, should the test fail before it has waited for it.
struct ChildGuard {
  pid_t pid;
  ~ChildGuard() {
    if (pid > 0 && ::waitpid(pid, nullptr, WNOHANG) == 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

std::string sbatch(const std::string& env, const std::string& options, const std::string& script) {
  const std::string out = sh_ok(env + " sbatch --parsable " + options + " '" + (source / script).string() + "'");
  return out.substr(0, out.find_first_of(";\n"));
}

}  // namespace

TEST_CASE("docs/cluster.md shows the job-array and merge scripts as shipped", "[slurm][doc]") {
  const std::string doc = read_file(source / "docs" / "cluster.md");
  for (const char* script : {"scripts/slurm/sweep-array.sh", "scripts/slurm/merge.sh"}) {
    const std::string text = read_file(source / script);
    INFO(script);
    REQUIRE(!text.empty());
    CHECK(doc.find("```bash\n" + text + "```\n") != std::string::npos);
  }
}

TEST_CASE("the job-array script on a real SLURM: interrupt, resubmit, merge, time limit", "[slurm]") {
  const auto t0 = std::chrono::steady_clock::now();
  fs::create_directories(dir() / "logs");
  fs::create_directories(dir() / "local");
  write_file(dir() / "slurm-array.toml", array_grid);
  write_file(dir() / "slurm-limit.toml", limit_grid);
  Cluster cluster;

  // The shards by run key; the task interrupted is the one with the most runs.
  std::vector<int> shard_runs(shards, 0);
  for (const shearfarm::Scene& s : shearfarm::load_grid((dir() / "slurm-array.toml").string()).scenes) {
    shearfarm::PlannedRun r;
    r.key = shearfarm::run_key(s);
    ++shard_runs[static_cast<std::size_t>(shearfarm::shard_of(r, shards, shearfarm::ShardBy::run))];
  }
  int victim = 0;
  for (int k = 0; k < shards; ++k)
    if (shard_runs[static_cast<std::size_t>(k)] > shard_runs[static_cast<std::size_t>(victim)]) victim = k;
  REQUIRE(shard_runs[static_cast<std::size_t>(victim)] >= 4);   // work ahead of its first checkpoint
  const std::string victim_name = shard_name("slurm-array", victim, shards);

  const std::string binary = SHEARFARM_BINARY;
  const std::string common = "SHEARFARM='" + binary + "' LOCAL_DISK='" + (dir() / "local").string() + "'";
  const std::string array_env = common + " GRID='" + (dir() / "slurm-array.toml").string() + "' SHARDS=" +
                                std::to_string(shards);
  const std::string array_options = "--cpus-per-task=1 --time=10 --signal=B:USR1@60 --output=logs/%x-%A_%a.out";

  // The time limit first (it holds one of the two cores for its two minutes): SIGUSR1 is asked
  // for 60 s before the limit, and may come up to a minute earlier still.
  const std::string limit = sbatch(common + " GRID='" + (dir() / "slurm-limit.toml").string() +
                                       "' SHARDS=1 RESULTS='" + (dir() / "limit-results").string() + "'",
                                   "--array=0 --cpus-per-task=1 --time=2 --signal=B:USR1@60 "
                                   "--output=logs/%x-%A_%a.out",
                                   "scripts/slurm/sweep-array.sh");
  const std::string array = sbatch(array_env, "--array=0-" + std::to_string(shards - 1) + " " + array_options,
                                   "scripts/slurm/sweep-array.sh");

  // The same grid unsharded, on this machine, meanwhile.
  const fs::path reference = dir() / "reference.sqlite";
  const pid_t reference_pid = spawn({"sweep", (dir() / "slurm-array.toml").string(), "--db", reference.string(),
                                     "--jobs", "2"},
                                    dir() / "reference.out", dir() / "reference.err");
  ChildGuard reference_guard{reference_pid};

  // Interrupt: SIGUSR1 through the scheduler to the task's script once a run has checkpointed.
  const std::string victim_id = array + "_" + std::to_string(victim);
  wait_until([&] { return run_checkpoint_in_local(victim_name) || ended(job(victim_id)); }, 400s,
             "a checkpoint of task " + victim_id);
  REQUIRE_FALSE(ended(job(victim_id)));
  // scancel may exit with 229 (already done) when the task has stopped on the signal before
  // scancel looks again: what counts is how the task ended, checked below.
  sh("scancel --batch --signal=USR1 " + victim_id);
  const auto interrupted = wait_for_end(victim_id, 300s);
  const fs::path results = dir() / "results";
  INFO(read_file(dir() / "logs" / ("shearfarm-sweep-" + array + "_" + std::to_string(victim) + ".out")));
  CHECK(interrupted.at("ExitCode") == "138:0");
  CHECK(interrupted.at("JobState") == "FAILED");
  // What it left behind: its database copied back, with checkpointed runs and runs not started.
  const fs::path victim_db = results / victim_name;
  REQUIRE(fs::is_regular_file(victim_db));
  const auto left_ckpt = files_ending(results / (victim_name + ".runs"), ".ckpt");
  CHECK(!left_ckpt.empty());
  const long long left_done = count(victim_db, "SELECT count(*) FROM runs WHERE status = 'done'");
  const long long left_checkpointed =
      count(victim_db, "SELECT count(*) FROM runs WHERE status = 'pending' AND strain > 0");
  const long long left_fresh = count(victim_db, "SELECT count(*) FROM runs WHERE status = 'pending' AND "
                                                "coalesce(strain, 0) = 0");
  CHECK(left_done + left_checkpointed + left_fresh == shard_runs[static_cast<std::size_t>(victim)]);
  CHECK(left_checkpointed >= 1);
  CHECK(left_done < shard_runs[static_cast<std::size_t>(victim)]);
  CHECK_THAT(read_file(results / (victim_name + ".status")), Catch::Contains("checkpointed and pending"));
  CHECK_THAT(read_file(results / (victim_name + ".log")), Catch::Contains("SIGUSR1"));

  // Resubmitted alone, then the merge job, run once both have ended whatever their exit codes.
  const std::string again = sbatch(array_env, "--array=" + std::to_string(victim) + " " + array_options,
                                   "scripts/slurm/sweep-array.sh");
  const std::string merge = sbatch(array_env + " REPORT=",
                                   "--dependency=afterany:" + array + ":" + again + " --output=logs/%x-%j.out",
                                   "scripts/slurm/merge.sh");
  const auto merged_job = wait_for_end(merge, 400s);
  const std::string merge_log = read_file(dir() / "logs" / ("shearfarm-merge-" + merge + ".out"));
  INFO(merge_log);
  CHECK(merged_job.at("ExitCode") == "0:0");
  CHECK(merged_job.at("JobState") == "COMPLETED");
  CHECK_THAT(merge_log, Catch::Contains("grid slurm-array: 12 of 12 runs, 12 done"));
  for (int k = 0; k < shards; ++k) {
    if (k == victim) continue;
    const auto j = job(array + "_" + std::to_string(k));
    CHECK(j.at("ExitCode") == "0:0");
  }
  const auto resumed = job(again + "_" + std::to_string(victim));
  CHECK(resumed.at("ExitCode") == "0:0");
  // The resubmitted task took up the checkpoints instead of starting those runs again.
  CHECK_THAT(read_file(results / (victim_name + ".log")), Catch::Contains("resumed from its checkpoint"));

  // Its CPU time (the machine is shared, so wall times say less): the cost model's measure.
  double reference_cpu = 0;
  {
    const auto deadline = std::chrono::steady_clock::now() + 400s;
    int wstatus = 0;
    struct rusage usage {};
    pid_t got = 0;
    while ((got = ::wait4(reference_pid, &wstatus, WNOHANG, &usage)) == 0 && std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(200ms);
    REQUIRE(got == reference_pid);
    reference_guard.pid = 0;
    INFO(read_file(dir() / "reference.err"));
    CHECK((WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0));
    reference_cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                    1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  }
  const fs::path merged = results / "slurm-array.sqlite";
  REQUIRE(count(merged, "SELECT count(*) FROM runs WHERE status = 'done'") == array_runs);
  const std::size_t compared = require_same_measurements(merged, reference);
  const long long cycles = count(merged, "SELECT count(*) FROM cycles"), msd = count(merged, "SELECT count(*) FROM msd");
  CHECK(cycles > array_runs);
  CHECK(msd > array_runs);

  // status on the merged database: every sweep (three shards, the interrupted one twice).
  const Outcome status = run(dir(), {"status", "--db", merged.string()}, "status-merged", 60s);
  INFO(status.out << status.err);
  CHECK(status.code == 0);
  CHECK(count(merged, "SELECT count(*) FROM sweeps") == shards + 1);
  for (int id = 1; id <= shards + 1; ++id) CHECK_THAT(status.out, Catch::Contains("sweep #" + std::to_string(id) + ":"));
  CHECK_THAT(status.out, Catch::Contains("a shard of the grid's 12") && Catch::Contains("interrupted") &&
                             Catch::Contains("all runs in the database are done"));

  // The time limit: SIGUSR1 before it, checkpoints, 138; not killed by the limit (TIMEOUT).
  const auto limited = wait_for_end(limit + "_0", 300s);
  const fs::path limit_results = dir() / "limit-results";
  const std::string limit_name = shard_name("slurm-limit", 0, 1);
  INFO(read_file(dir() / "logs" / ("shearfarm-sweep-" + limit + "_0.out")));
  CHECK(limited.at("ExitCode") == "138:0");
  CHECK(limited.at("JobState") == "FAILED");
  const double limit_run = slurm_seconds(limited.at("RunTime"));
  CHECK(limit_run > 0);
  CHECK(limit_run < 120);
  CHECK(!files_ending(limit_results / (limit_name + ".runs"), ".ckpt").empty());
  CHECK_THAT(read_file(limit_results / (limit_name + ".log")), Catch::Contains("SIGUSR1"));
  CHECK(count(limit_results / limit_name, "SELECT count(*) FROM runs WHERE status = 'pending' AND strain > 0") == 1);

  // The cost model's plan against the shards' real runs (core seconds: the runs' wall times).
  const Outcome plan = run(dir(), {"plan", (dir() / "slurm-array.toml").string(), "--shards", std::to_string(shards),
                                   "--cores-per-task", "1", "--shard-by", "run"},
                           "plan", 60s);
  INFO(plan.out << plan.err);
  REQUIRE(plan.code == 0);
  std::cout << "test_slurm: cluster up in " << cluster.startup_seconds << " s\n"
            << "test_slurm: interrupted task " << victim_id << " (shard " << victim << ", "
            << shard_runs[static_cast<std::size_t>(victim)] << " runs) left " << left_done << " done, "
            << left_checkpointed << " checkpointed, " << left_fresh << " not started, " << left_ckpt.size()
            << " checkpoint files; exit " << interrupted.at("ExitCode") << "\n"
            << "test_slurm: time-limited task " << limit << "_0: USR1, exit " << limited.at("ExitCode")
            << " after " << limited.at("RunTime") << " of " << limited.at("TimeLimit") << "\n"
            << "test_slurm: merged against unsharded: " << compared << " rows equal value by value (12 results, "
            << cycles << " cycles, " << msd << " msd)\n"
            << plan.out;
  static const std::regex planned(
      R"(shard (\d+): (\d+) runs, (\d+) pre-shears, (\d+) core seconds, expected wall ([0-9.]+) s)");
  static const std::regex total(R"(all shards (\S+) of core time)");
  int plan_lines = 0;
  for (std::sregex_iterator it(plan.out.begin(), plan.out.end(), planned), end; it != end; ++it, ++plan_lines) {
    const int k = std::stoi((*it)[1]);
    CHECK(std::stoi((*it)[2]) == shard_runs[static_cast<std::size_t>(k)]);
    const fs::path db = results / shard_name("slurm-array", k, shards);
    const double measured = count(db, "SELECT CAST(round(1000 * coalesce(sum(wall_seconds), 0)) AS INTEGER) FROM runs") / 1000.0;
    std::cout << "test_slurm: shard " << k << ": planned wall " << (*it)[5] << " s, its runs' wall times sum to "
              << measured << " s; task " << array << "_" << k << " ran "
              << job(array + "_" + std::to_string(k)).at("RunTime")
              << (k == victim ? " until interrupted, resubmitted as " + again + " for " +
                                    job(again + "_" + std::to_string(k)).at("RunTime")
                              : std::string())
              << "\n";
  }
  std::smatch planned_total;
  std::regex_search(plan.out, planned_total, total);
  std::cout << "test_slurm: the unsharded sweep took " << reference_cpu << " s of CPU (plan: "
            << (planned_total.size() > 1 ? planned_total[1].str() : "?") << " of core time)\n";
  CHECK(plan_lines == shards);
  std::cout << "test_slurm: wall time "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() << " s" << std::endl;
}
