// The sweep as a user runs it: the real `shearfarm` binary on a tiny grid, finished, rerun,
// killed (-9 and SIGTERM) and resumed, with damaged checkpoints, failing runs and newer schemas.
// Results must be bitwise those of an uninterrupted sweep and of `shearfarm run --json`.
#include <catch2/catch.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "engine/simulation.hpp"
#include "sweep/checkpoint.hpp"

#include "process_support.hpp"

namespace fs = std::filesystem;
namespace test = shearfarm::test;
using namespace std::chrono_literals;

namespace {

// Five small runs (OS and RS at two amplitudes, one SS), a checkpoint after every cycle.
const char* tiny_grid = R"(name = "tiny"
[scene]
particles = 50
phi = 0.5
mu = 0.5
stokes = 1
integrator = "explicit"
dt = 0.01
preshear_strain = 0.1
strain = 3
[axes]
gamma0 = [0.1, 0.25]
[[subgrid]]
protocol = ["os", "rs"]
[[subgrid]]
protocol = "ss"
[sweep]
checkpoint_cycles = 1
)";
constexpr int tiny_runs = 5;

using namespace shearfarm::test;   // read_file, write_file, spawn, Outcome, dump, count

constexpr std::chrono::seconds process_timeout = 300s;

// All tests share one scratch directory, removed at exit.
const fs::path& scratch() { return test::scratch("shearfarm-sweep"); }

int wait_for(pid_t pid) { return test::wait_for(pid, process_timeout); }

Outcome run(const std::vector<std::string>& args, const std::string& tag) {
  return test::run(scratch(), args, tag, process_timeout);
}

std::vector<std::string> sweep_args(const fs::path& grid, const fs::path& db, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {"sweep", grid.string(), "--db", db.string(), "--jobs", "2"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

fs::path tiny_grid_file() {
  const fs::path p = scratch() / "tiny.toml";
  if (!fs::exists(p)) write_file(p, tiny_grid);
  return p;
}

// What must survive any interruption bit for bit (wall times excepted).
const char* results_query = "SELECT * FROM results ORDER BY run_key";
const char* cycles_query =
    "SELECT run_key, cycle, strain, eta_prime, eta_prime_hydro, eta_prime_contact, eta_dprime, eta_star, "
    "eta_star_hydro, eta_star_contact, N1, N2, N2_contact, Z, eta_star_running, eta_star_running_err FROM cycles "
    "ORDER BY run_key, cycle";
const char* msd_query = "SELECT * FROM msd ORDER BY run_key, lag";

void require_same_results(const fs::path& db, const fs::path& reference) {
  CHECK(count(db, "SELECT count(*) FROM runs WHERE status = 'done'") == tiny_runs);
  const auto a = dump(db, results_query), b = dump(reference, results_query);
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) CHECK(a[k] == b[k]);
  CHECK(dump(db, cycles_query) == dump(reference, cycles_query));
  CHECK(dump(db, msd_query) == dump(reference, msd_query));
}

// The uninterrupted sweep every other test compares with (computed once).
const fs::path& reference_db() {
  static const fs::path db = [] {
    const fs::path p = scratch() / "reference.sqlite";
    const Outcome o = run(sweep_args(tiny_grid_file(), p), "reference");
    INFO(o.out << o.err);
    REQUIRE(o.code == 0);
    return p;
  }();
  return db;
}

std::vector<std::string> checkpoints(const fs::path& db) {
  std::vector<std::string> keys;
  for (const auto& f : fs::directory_iterator(db.string() + ".runs"))
    if (f.path().extension() == ".ckpt" && f.path().filename().string().rfind("preshear-", 0) != 0)
      keys.push_back(f.path().stem().string());
  return keys;
}

// Highest cycle index the log reports per run, in the log text given.
std::map<std::string, int> logged_cycles(const std::string& log) {
  std::map<std::string, int> last;
  const std::regex line(R"(run ([0-9a-f]{16}) cycle ([0-9]+) )");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), line); it != std::sregex_iterator(); ++it) {
    const int c = std::stoi((*it)[2]);
    auto [pos, fresh] = last.emplace((*it)[1], c);
    if (!fresh) pos->second = std::max(pos->second, c);
  }
  return last;
}

// Starts a sweep and sends `signo` once the log shows `cycles` finished cycles (`between` runs
// meanwhile); returns the exit code and the part of the log this sweep wrote.
std::pair<Outcome, std::string> sweep_until_cycles(const fs::path& db, int cycles, const std::string& tag,
                                                   int signo = SIGTERM, const std::function<void()>& between = {}) {
  const fs::path log = db.string() + ".log";
  const std::size_t log_start = fs::exists(log) ? fs::file_size(log) : 0;
  const fs::path out = scratch() / (tag + ".out"), err = scratch() / (tag + ".err");
  const pid_t pid = spawn(sweep_args(tiny_grid_file(), db), out, err);
  const auto deadline = std::chrono::steady_clock::now() + 120s;
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string text = fs::exists(log) ? read_file(log).substr(log_start) : "";
    int n = 0;
    for (std::size_t at = text.find(" cycle "); at != std::string::npos; at = text.find(" cycle ", at + 1)) ++n;
    if (n >= cycles) break;
    std::this_thread::sleep_for(10ms);
  }
  if (between) between();
  ::kill(pid, signo);
  const int code = wait_for(pid);
  return {{code, read_file(out), read_file(err)}, read_file(log).substr(log_start)};
}

// The `shearfarm run` options of a canonical parameter set (as stored in runs.params_json).
std::vector<std::string> run_args(const nlohmann::json& p, const fs::path& json_out) {
  std::vector<std::string> a = {"run"};
  const std::map<std::string, std::string> flag = {
      {"protocol", "--protocol"}, {"phi", "--phi"}, {"mu", "--mu"}, {"gamma0", "--gamma0"}, {"theta0", "--theta0"},
      {"particles", "--particles"}, {"seed", "--seed"}, {"stokes", "--stokes"}, {"kn", "--kn"}, {"kt", "--kt"},
      {"h_in", "--h-in"}, {"h_out", "--h-out"}, {"preshear_strain", "--preshear-strain"}, {"strain", "--strain"},
      {"min_strain", "--min-strain"}, {"target_error", "--target-error"}, {"dt", "--dt"},
      {"integrator", "--integrator"}};
  for (const auto& [key, value] : p.items()) {
    if (value.is_null()) continue;
    if (auto f = flag.find(key); f != flag.end()) {
      char buf[64];
      if (value.is_number_float()) std::snprintf(buf, sizeof buf, "%.17g", value.get<double>());
      a.push_back(f->second);
      a.push_back(value.is_string() ? value.get<std::string>() : value.is_number_float() ? std::string(buf) : value.dump());
    }
  }
  if (!p["rotation"].get<bool>()) a.push_back("--no-rotation");
  a.push_back("--json");
  a.push_back(json_out.string());
  return a;
}

}  // namespace

TEST_CASE("a finished sweep, run again, executes nothing and changes nothing", "[sweep]") {
  const fs::path& db = reference_db();
  CHECK(count(db, "SELECT count(*) FROM runs WHERE status = 'done'") == tiny_runs);
  CHECK(count(db, "SELECT count(*) FROM results") == tiny_runs);
  CHECK(count(db, "SELECT count(DISTINCT preshear_key) FROM runs") == 1);   // one pre-shear shared by all
  const auto runs_before = dump(db, "SELECT run_key, started_at, finished_at, attempts FROM runs ORDER BY run_key");
  const auto results_before = dump(db, results_query);

  const Outcome o = run(sweep_args(tiny_grid_file(), db), "rerun");
  INFO(o.out << o.err);
  REQUIRE(o.code == 0);
  CHECK_THAT(o.out, Catch::Contains("5 done before, 0 executed"));
  CHECK(count(db, "SELECT runs_executed FROM sweeps ORDER BY sweep_id DESC LIMIT 1") == 0);
  CHECK(dump(db, "SELECT run_key, started_at, finished_at, attempts FROM runs ORDER BY run_key") == runs_before);
  CHECK(dump(db, results_query) == results_before);
  CHECK(checkpoints(db).empty());
}

TEST_CASE("the sweep's rows equal `shearfarm run --json` of the same scenes", "[sweep][run]") {
  const fs::path& db = reference_db();
  sqlite3* c = nullptr;
  REQUIRE(sqlite3_open_v2(db.c_str(), &c, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  REQUIRE(sqlite3_prepare_v2(c, "SELECT x.*, r.params_json FROM results x JOIN runs r USING (run_key)", -1, &st,
                             nullptr) == SQLITE_OK);
  int runs = 0;
  while (sqlite3_step(st) == SQLITE_ROW) {
    const int n = sqlite3_column_count(st);
    const auto params = nlohmann::json::parse(reinterpret_cast<const char*>(sqlite3_column_text(st, n - 1)));
    const std::string key = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    REQUIRE(params["shear_rate"] == 0.01);     // `run` has no options for these: the defaults
    REQUIRE(params["radius_ratio"] == 1.3999999999999999);
    const fs::path json_out = scratch() / ("run-" + key + ".json");
    const Outcome o = run(run_args(params, json_out), "run-" + key);
    INFO(key << " " << o.err);
    REQUIRE(o.code == 0);
    const auto j = nlohmann::json::parse(read_file(json_out));
    std::string different;   // the columns whose value is not bit for bit the same
    for (int k = 1; k < n - 1; ++k) {
      const std::string name = sqlite3_column_name(st, k);
      REQUIRE(j.contains(name));
      const bool same = j[name].is_null()             ? sqlite3_column_type(st, k) == SQLITE_NULL
                        : j[name].is_number_integer() ? sqlite3_column_int64(st, k) == j[name].get<long long>()
                                                      : sqlite3_column_double(st, k) == j[name].get<double>();
      if (!same) different += " " + name;
    }
    INFO(key << " " << params["protocol"] << ": columns that differ:" << different);
    CHECK(different.empty());
    ++runs;
  }
  sqlite3_finalize(st);
  sqlite3_close(c);
  CHECK(runs == tiny_runs);
}

TEST_CASE("kill -9 at random moments, then resume: results bitwise those of an uninterrupted sweep",
          "[sweep][kill]") {
  const fs::path& reference = reference_db();
  const fs::path db = scratch() / "killed.sqlite";
  std::mt19937 rng(std::random_device{}());
  std::uniform_int_distribution<int> delay_ms(150, 1200);
  for (int k = 0; k < 5; ++k) {
    const int ms = delay_ms(rng);
    INFO("kill " << k << " after " << ms << " ms");
    const pid_t pid = spawn(sweep_args(tiny_grid_file(), db), scratch() / "killed.out", scratch() / "killed.err");
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    ::kill(pid, SIGKILL);
    const int code = wait_for(pid);
    if (code == 0) break;   // it finished first
    CHECK(code == 128 + SIGKILL);
  }
  const Outcome o = run(sweep_args(tiny_grid_file(), db), "killed-final");
  INFO(o.out << o.err);
  REQUIRE(o.code == 0);
  require_same_results(db, reference);
  CHECK(checkpoints(db).empty());
}

TEST_CASE("SIGTERM: in-flight runs checkpoint, the sweep exits non-zero, the resume loses no cycle",
          "[sweep][signal]") {
  const fs::path& reference = reference_db();
  const fs::path db = scratch() / "terminated.sqlite";
  auto [o, log] = sweep_until_cycles(db, 3, "terminated");
  INFO(o.out << o.err << log);
  REQUIRE(o.code == 128 + SIGTERM);
  CHECK_THAT(o.err, Catch::Contains("SIGTERM") && Catch::Contains("Resume with: shearfarm sweep"));

  // Every run that had finished cycles but not the run has a checkpoint holding all of them.
  const auto finished = logged_cycles(log);
  REQUIRE(!finished.empty());
  int checkpointed = 0;
  for (const auto& [key, last] : finished) {
    const auto status = dump(db, "SELECT status FROM runs WHERE run_key = '" + key + "'");
    REQUIRE(status.size() == 1);
    if (status[0] == "status=done ") continue;
    CHECK(status[0] == "status=pending ");
    // Read as its run does, with the owner it names (which must be this run).
    const fs::path ckpt = db.string() + ".runs/" + key + ".ckpt";
    const std::string owner = shearfarm::read_checkpoint(ckpt, shearfarm::CheckpointKind::simulation, "").owner;
    CHECK(owner.rfind("run " + key + ", model ", 0) == 0);
    const shearfarm::CheckpointRead r = shearfarm::read_checkpoint(ckpt, shearfarm::CheckpointKind::simulation, owner);
    INFO("run " << key << " logged cycle " << last);
    REQUIRE(r.ok());
    CHECK(static_cast<int>(shearfarm::Simulation::load(r.payload).cycles().size()) >= last + 1);
    ++checkpointed;
  }
  CHECK(checkpointed >= 1);

  const Outcome resumed = run(sweep_args(tiny_grid_file(), db), "terminated-resume");
  INFO(resumed.out << resumed.err);
  REQUIRE(resumed.code == 0);
  CHECK_THAT(read_file(db.string() + ".log"), Catch::Contains("resumed from its checkpoint"));
  require_same_results(db, reference);
}

TEST_CASE("SIGINT and SIGUSR1 stop the sweep like SIGTERM; a second sweep on the same database is refused",
          "[sweep][signal]") {
  for (const int signo : {SIGINT, SIGUSR1}) {
    const fs::path db = scratch() / ("signal-" + std::to_string(signo) + ".sqlite");
    Outcome second{};
    auto [o, log] = sweep_until_cycles(db, 1, "signal", signo, [&] {
      if (signo == SIGINT) second = run(sweep_args(tiny_grid_file(), db), "second");
    });
    INFO(signo << " " << o.err);
    CHECK(o.code == 128 + signo);
    CHECK_THAT(o.err, Catch::Contains(signo == SIGINT ? "SIGINT" : "SIGUSR1") && Catch::Contains("Resume with"));
    CHECK(!checkpoints(db).empty());
    if (signo == SIGINT) {
      CHECK(second.code == 1);
      CHECK_THAT(second.err, Catch::Contains("another sweep"));
    }
  }
}

TEST_CASE("status gives the ETA of unfinished runs once, for the latest sweep that holds them",
          "[sweep][status]") {
  const fs::path db = scratch() / "twice-interrupted.sqlite";
  for (const char* tag : {"first-stop", "second-stop"}) {
    auto [o, log] = sweep_until_cycles(db, 2, tag);
    INFO(o.err << log);
    REQUIRE(o.code == 128 + SIGTERM);
  }
  const Outcome status = run({"status", "--db", db.string()}, "twice-status");
  INFO(status.out << status.err);
  REQUIRE(status.code == 0);
  // Both sweeps are listed, but the second holds every run the first left: one ETA, the second's.
  CHECK_THAT(status.out, Catch::Contains("sweep #1: grid") && Catch::Contains("sweep #2: grid"));
  const std::regex eta_line(R"(sweep #(\d+): \d+ runs unfinished, ETA)");
  std::vector<std::string> ids;
  for (auto it = std::sregex_iterator(status.out.begin(), status.out.end(), eta_line); it != std::sregex_iterator(); ++it)
    ids.push_back((*it)[1]);
  CHECK(ids == std::vector<std::string>{"2"});
}

TEST_CASE("a corrupted checkpoint (flipped byte, truncated file) is reported and its run restarts clean",
          "[sweep][checkpoint]") {
  const fs::path& reference = reference_db();
  const fs::path db = scratch() / "corrupt.sqlite";
  auto [o, log] = sweep_until_cycles(db, 2, "corrupt");
  INFO(o.err << log);
  REQUIRE(o.code == 128 + SIGTERM);
  const std::vector<std::string> keys = checkpoints(db);
  REQUIRE(!keys.empty());
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const fs::path f = db.string() + ".runs/" + keys[k] + ".ckpt";
    std::string bytes = read_file(f);
    if (k % 2 == 0) bytes[bytes.size() / 2] ^= 0x01;   // one flipped bit in the payload
    else bytes.resize(bytes.size() / 3);               // a truncated write
    write_file(f, bytes);
  }
  const std::size_t log_start = fs::file_size(db.string() + ".log");
  const Outcome resumed = run(sweep_args(tiny_grid_file(), db), "corrupt-resume");
  INFO(resumed.out << resumed.err);
  REQUIRE(resumed.code == 0);
  const std::string resume_log = read_file(db.string() + ".log").substr(log_start);
  for (const std::string& key : keys) {
    INFO(key);
    CHECK_THAT(resumed.err, Catch::Contains("checkpoint") && Catch::Contains(key) && Catch::Contains("corrupt"));
    CHECK_THAT(resume_log, Catch::Contains("run " + key + " started"));   // from scratch, not resumed
    CHECK(!fs::exists(db.string() + ".runs/" + key + ".ckpt.corrupt"));  // set aside, and gone once the run is done
  }
  require_same_results(db, reference);
}

TEST_CASE("failing runs are recorded with their reason, unstable ones retried with a halved dt", "[sweep][failure]") {
  // dt = 0.01 runs; dt = 0.1 blows up (in the pre-shear, or in the measurement when there is no
  // pre-shear) and succeeds at 0.05; dt = 1 blows up at 0.5 too.
  const fs::path grid = scratch() / "fragile.toml";
  write_file(grid, R"(
[scene]
particles = 50
phi = 0.5
mu = 0.5
stokes = 1
integrator = "explicit"
preshear_strain = 0.1
strain = 1
gamma0 = 0.25
protocol = "os"
[axes]
dt = [0.01, 0.1, 1.0]
[[subgrid]]
[[subgrid]]
preshear_strain = 0
dt = 0.1
[sweep]
max_dt_halvings = 1
allow_unstable_dt = true
)");
  const fs::path db = scratch() / "fragile.sqlite";
  const Outcome o = run(sweep_args(grid, db), "fragile");
  INFO(o.out << o.err);
  CHECK(o.code == 3);
  CHECK_THAT(o.err, Catch::Contains("1 runs failed") && Catch::Contains("--retry-failed"));
  CHECK(count(db, "SELECT count(*) FROM runs WHERE status = 'done'") == 3);
  CHECK(dump(db, "SELECT status, dt_halvings, attempts FROM runs WHERE params_json LIKE '%\"dt\":0.10000%'") ==
        std::vector<std::string>(2, "status=done dt_halvings=1 attempts=2 "));
  CHECK(count(db, "SELECT count(*) FROM runs WHERE params_json LIKE '%\"dt\":0.10000%' AND dt < 0.051 AND dt > 0.049") == 2);
  const auto failed = dump(db, "SELECT run_key, dt_halvings, attempts, error FROM runs WHERE status = 'failed'");
  REQUIRE(failed.size() == 1);
  CHECK_THAT(failed[0], Catch::Contains("dt_halvings=1 attempts=2") && Catch::Contains("overlap"));
  const std::string failed_key = failed[0].substr(8, 16);

  const Outcome status = run({"status", "--db", db.string()}, "fragile-status");
  CHECK(status.code == 0);
  CHECK_THAT(status.out, Catch::Contains("3 done") && Catch::Contains("1 failed") && Catch::Contains(failed_key) &&
                             Catch::Contains("overlap"));

  const Outcome again = run(sweep_args(grid, db), "fragile-again");
  CHECK(again.code == 3);
  CHECK_THAT(again.out, Catch::Contains("0 executed"));

  const Outcome retried = run(sweep_args(grid, db, {"--retry-failed"}), "fragile-retry");
  CHECK(retried.code == 3);
  CHECK_THAT(retried.out, Catch::Contains("1 executed"));
  CHECK(count(db, "SELECT attempts FROM runs WHERE status = 'failed'") == 4);
}

TEST_CASE("a run that goes unstable after a checkpoint is retried from that checkpoint with a halved dt",
          "[sweep][failure]") {
  // Soft springs (kn = 10) under steady shear: the stress builds until one pair overlaps by more
  // than a tenth of its radius, at strain 2.65 for this seed, after the checkpoints at the ends of
  // cycles 1 and 2 (one strain unit each). The overlap is set by the stress, not by dt, so the
  // retry from cycle 2 at dt/2 meets it again and the run fails after its one allowed halving.
  const fs::path grid = scratch() / "late.toml";
  write_file(grid, R"(
[scene]
particles = 50
phi = 0.5
mu = 0.5
stokes = 1
kn = 10
seed = 2
integrator = "explicit"
dt = 0.01
preshear_strain = 0
strain = 4
protocol = "ss"
[sweep]
checkpoint_cycles = 1
max_dt_halvings = 1
)");
  const fs::path db = scratch() / "late.sqlite";
  const Outcome o = run(sweep_args(grid, db), "late");
  INFO(o.out << o.err);
  CHECK(o.code == 3);
  const std::string log = read_file(db.string() + ".log");
  INFO(log);
  CHECK_THAT(log, Catch::Contains("retrying from its last checkpoint with dt = 0.005 (halving 1 of 1)") &&
                      Catch::Contains("resumed from its checkpoint at cycle 2 (dt = 0.005)"));
  const auto failed = dump(db, "SELECT status, dt_halvings, attempts, dt, error FROM runs");
  REQUIRE(failed.size() == 1);
  CHECK_THAT(failed[0], Catch::Contains("status=failed dt_halvings=1 attempts=2 dt=0.005000") &&
                            Catch::Contains("overlap") && Catch::Contains("(after 1 dt halvings)"));
  // The second attempt went on from strain 2 (step 20000) at dt/2 and met the overlap near
  // strain 2.65 again: about 20000 + 2 x 6476 steps. From scratch at dt/2 it would have taken
  // about 53000, from the checkpoint at the old dt about 26476.
  const long long steps = count(db, "SELECT steps FROM runs");
  CHECK(steps > 30000);
  CHECK(steps < 40000);
}

TEST_CASE("a database from a newer shearfarm is refused by sweep and status", "[sweep][schema]") {
  const fs::path db = scratch() / "future.sqlite";
  {
    sqlite3* c = nullptr;
    REQUIRE(sqlite3_open(db.c_str(), &c) == SQLITE_OK);
    REQUIRE(sqlite3_exec(c, "CREATE TABLE x (y); PRAGMA user_version = 42;", nullptr, nullptr, nullptr) == SQLITE_OK);
    sqlite3_close(c);
  }
  for (const auto& args : {sweep_args(tiny_grid_file(), db), std::vector<std::string>{"status", "--db", db.string()}}) {
    const Outcome o = run(args, "future");
    INFO(o.err);
    CHECK(o.code == 1);
    CHECK_THAT(o.err, Catch::Contains("schema version 42") && Catch::Contains("newer"));
  }
  CHECK(count(db, "PRAGMA user_version") == 42);
}

TEST_CASE("a bad grid stops the sweep before it starts, naming the key and the line", "[sweep][grid]") {
  const fs::path grid = scratch() / "bad.toml";
  write_file(grid, "[scene]\nparticles = 50\nfriction = 0.5\n");
  const Outcome o = run(sweep_args(grid, scratch() / "bad.sqlite"), "bad");
  CHECK(o.code == 2);
  CHECK_THAT(o.err, Catch::Contains("bad.toml:3") && Catch::Contains("friction"));
  CHECK(!fs::exists(scratch() / "bad.sqlite"));
}

TEST_CASE("converge stores its study, and adds to it reusing the stored reference", "[converge]") {
  const fs::path db = scratch() / "converge.sqlite";
  fs::remove(db);
  const std::vector<std::string> base = {"converge", "--protocol", "os", "--gamma0", "0.1", "--particles", "50",
                                         "--preshear-strain", "0.05", "--strain", "0.8", "--integrators", "implicit",
                                         "--db", db.string()};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = base;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const Outcome first = run(with({"--integrator-factors", "implicit=1", "--reference-factor", "2"}), "converge-first");
  INFO(first.out << first.err);
  REQUIRE(first.code == 0);
  const std::string ref_query = "SELECT dt, wall_seconds, steps, eta_star, eta_star_err, Z FROM convergence WHERE is_reference = 1";
  const auto ref = dump(db, ref_query);
  REQUIRE(ref.size() == 1);
  CHECK(count(db, "SELECT count(*) FROM convergence WHERE integrator = 'implicit' AND status = 'done'") == 1);

  // A second time step: the reference comes from the database, not from a new run (its wall time,
  // which a new run could not reproduce, is unchanged).
  const Outcome second = run(with({"--integrator-factors", "implicit=2", "--reference-factor", "2", "--reuse-reference"}),
                               "converge-second");
  INFO(second.out << second.err);
  REQUIRE(second.code == 0);
  CHECK_THAT(second.out, Catch::Contains("reference: from the database"));
  CHECK(dump(db, ref_query) == ref);
  CHECK(count(db, "SELECT count(*) FROM convergence WHERE integrator = 'implicit' AND status = 'done'") == 2);

  // Another reference dt is not in the database: it is run.
  const Outcome third = run(with({"--integrator-factors", "implicit=2", "--reuse-reference", "--reference-factor", "4"}),
                            "converge-third");
  CHECK(third.code == 0);
  CHECK_THAT(third.out, Catch::Contains("reference: not in the database, running it"));

  // Another seed is another study: its reference is run, and the first seed's rows stay.
  const auto rows_before = dump(db, "SELECT study, integrator, dt, eta_star FROM convergence ORDER BY study, integrator, dt");
  const Outcome other_seed = run(with({"--integrator-factors", "implicit=2", "--reference-factor", "2", "--reuse-reference",
                                       "--seed", "2"}),
                                 "converge-seed");
  INFO(other_seed.out << other_seed.err);
  REQUIRE(other_seed.code == 0);
  CHECK_THAT(other_seed.out, Catch::Contains("seed=2") && Catch::Contains("reference: not in the database, running it"));
  CHECK(count(db, "SELECT count(*) FROM convergence WHERE study LIKE '% seed=2%'") == 2);
  CHECK(dump(db, "SELECT study, integrator, dt, eta_star FROM convergence WHERE study NOT LIKE '% seed=2%' ORDER BY study, "
                 "integrator, dt") == rows_before);

  const Outcome no_db = run({"converge", "--reuse-reference", "--particles", "50"}, "converge-nodb");
  CHECK(no_db.code != 0);
  CHECK_THAT(no_db.err, Catch::Contains("--reuse-reference") && Catch::Contains("--db"));
}
