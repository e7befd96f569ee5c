#include "sweep/merge.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>

#include <fmt/format.h>
#include <sqlite3.h>

#include "engine/scene.hpp"
#include "sweep/database.hpp"
#include "sweep/database_lock.hpp"
#include "sweep/grid.hpp"
#include "sweep/run_directory.hpp"
#include "sweep/scene_io.hpp"
#include "sweep/sqlite.hpp"

namespace shearfarm {
namespace {

namespace fs = std::filesystem;

// Every table of the schema, as merged below. A table this list lacks (a later migration) stops
// the merge rather than being left behind silently.
constexpr std::string_view merged_tables[] = {"sweeps", "sweep_runs", "runs",  "results",
                                              "cycles", "msd",        "gofr",  "convergence",
                                              "validation_resistance"};
// The rows a run owns, written together when it finishes (Database::record_done).
constexpr std::string_view run_tables[] = {"results", "cycles", "msd", "gofr"};
// Where and when a sweep ran: a sweep merged before (from this input or a copy of it) has the same.
constexpr std::string_view sweep_identity[] = {"grid_name", "grid_text", "started_at", "host",
                                               "pid",       "git_commit", "jobs"};

// How finished a run row is, in SQL: done with its results (as Database::register_runs counts
// done) > failed > pending or running (a killed sweep leaves 'running').
std::string finish_rank(std::string_view schema, std::string_view row) {
  return fmt::format("(CASE WHEN {1}.status = 'done' AND EXISTS (SELECT 1 FROM {0}.results x WHERE x.run_key = "
                     "{1}.run_key) THEN 2 WHEN {1}.status = 'failed' THEN 1 ELSE 0 END)",
                     schema, row);
}

// A read-write connection to the output that can attach inputs read-only (URI filenames).
class MergeConnection {
 public:
  explicit MergeConnection(const fs::path& file) {
    // An absolute path is never read as a URI, whatever its name.
    const std::string path = fs::absolute(file).string();
    const int rc = sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_URI, nullptr);
    if (rc != SQLITE_OK) {
      const std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close(db_);
      throw sql::SqliteError(fmt::format("cannot open database {}: {}", file.string(), msg));
    }
    sqlite3_extended_result_codes(db_, 1);
    // As Database::configure: the output stays a WAL database like every other one.
    exec("PRAGMA busy_timeout = 30000; PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL; "
         "PRAGMA foreign_keys = ON");
  }
  ~MergeConnection() { sqlite3_close_v2(db_); }
  MergeConnection(const MergeConnection&) = delete;
  MergeConnection& operator=(const MergeConnection&) = delete;

  void exec(std::string_view text) {
    char* err = nullptr;
    const std::string s(text);
    if (sqlite3_exec(db_, s.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : sqlite3_errmsg(db_);
      sqlite3_free(err);
      throw sql::SqliteError(fmt::format("sqlite: {} (in: {:.300})", msg, s));
    }
  }
  int exec_changes(std::string_view text) {
    exec(text);
    return sqlite3_changes(db_);
  }
  sql::Statement prepare(std::string_view text) { return sql::Statement(db_, text); }
  long long scalar(std::string_view text) {
    auto st = prepare(text);
    if (!st.step()) throw sql::SqliteError(fmt::format("sqlite: no row from {}", text));
    return st.column_int(0);
  }
  std::vector<std::string> texts(std::string_view text) {
    auto st = prepare(text);
    std::vector<std::string> out;
    while (st.step()) out.push_back(st.column_text(0));
    return out;
  }
  sqlite3* handle() const { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

// BEGIN IMMEDIATE (STYLE.md): the output's write lock up front; read-only attachments get a read
// transaction, i.e. one consistent snapshot of the input even while its sweep still writes.
class WriteTransaction {
 public:
  explicit WriteTransaction(MergeConnection& c) : c_(c) { c_.exec("BEGIN IMMEDIATE"); }
  ~WriteTransaction() {
    if (open_) {
      try {
        c_.exec("ROLLBACK");
      } catch (...) {   // a destructor must not throw
      }
    }
  }
  WriteTransaction(const WriteTransaction&) = delete;
  WriteTransaction& operator=(const WriteTransaction&) = delete;
  void commit() {
    c_.exec("COMMIT");
    open_ = false;
  }

 private:
  MergeConnection& c_;
  bool open_ = true;
};

// file:/abs/path?mode=ro, with the characters a URI reserves escaped.
std::string read_only_uri(const fs::path& file) {
  std::string uri = "file:";
  for (const unsigned char ch : fs::absolute(file).string()) {
    if (std::isalnum(ch) || std::strchr("/-._~", ch)) uri += static_cast<char>(ch);
    else uri += fmt::format("%{:02X}", ch);
  }
  return uri + "?mode=ro";
}

// The input's schema version, read without writing to it; refuses anything but `version`.
void check_input(const fs::path& in, int version) {
  sqlite3* c = nullptr;
  if (sqlite3_open_v2(in.c_str(), &c, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string msg = c ? sqlite3_errmsg(c) : "out of memory";
    sqlite3_close(c);
    throw std::runtime_error(fmt::format("merge: cannot open input {}: {}", in.string(), msg));
  }
  int found = -1;
  bool runs_table = false;
  std::string problem;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(c, "PRAGMA user_version", -1, &st, nullptr) == SQLITE_OK && sqlite3_step(st) == SQLITE_ROW)
    found = sqlite3_column_int(st, 0);
  else problem = sqlite3_errmsg(c);
  sqlite3_finalize(st);
  st = nullptr;
  if (found >= 0 &&
      sqlite3_prepare_v2(c, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'runs'", -1, &st,
                         nullptr) == SQLITE_OK &&
      sqlite3_step(st) == SQLITE_ROW)
    runs_table = sqlite3_column_int(st, 0) > 0;
  sqlite3_finalize(st);
  sqlite3_close(c);
  if (found < 0) throw std::runtime_error(fmt::format("merge: input {} is not an SQLite database: {}", in.string(), problem));
  if (found == 0 || !runs_table)
    throw std::runtime_error(fmt::format("merge: input {} is not a shearfarm results database (schema version {}{})",
                                         in.string(), found, runs_table ? "" : ", no runs table"));
  if (found > version)
    throw std::runtime_error(fmt::format(
        "merge: input {} has schema version {}, newer than this shearfarm's {}: merge it with the shearfarm "
        "that wrote it, or a newer one",
        in.string(), found, version));
  if (found < version)
    throw std::runtime_error(fmt::format(
        "merge: input {} has schema version {}, but merge needs schema version {} (this shearfarm's) in every "
        "input: migrate it first (`shearfarm migrate --db {}`), then merge",
        in.string(), found, version, in.string()));
  // A foreign or damaged input is refused before anything of it is trusted.
  try {
    Database checked(in, OpenMode::read);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("merge: input {}: {}", in.string(), e.what()));
  }
}

std::vector<std::string> columns(MergeConnection& c, std::string_view schema, std::string_view table) {
  auto st = c.prepare(fmt::format("SELECT name FROM pragma_table_info('{}', '{}') ORDER BY cid", table, schema));
  std::vector<std::string> out;
  while (st.step()) out.push_back(st.column_text(0));
  return out;
}

std::string joined(const std::vector<std::string>& names, std::string_view prefix = "") {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + std::string(prefix) + n;
  return s;
}

// One value exactly as stored: its type and its bytes (a double by its bits).
std::string exact_value(sqlite3_stmt* st, int col) {
  switch (sqlite3_column_type(st, col)) {
    case SQLITE_NULL: return "null";
    case SQLITE_INTEGER: return fmt::format("i{}", sqlite3_column_int64(st, col));
    case SQLITE_FLOAT: {
      const double x = sqlite3_column_double(st, col);
      std::uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      return fmt::format("f{:016x}", bits);
    }
    default: {
      const auto* p = static_cast<const char*>(sqlite3_column_blob(st, col));
      std::string text(1, 't');
      if (p) text.append(p, static_cast<std::size_t>(sqlite3_column_bytes(st, col)));
      return text;
    }
  }
}

// The results row of a run in `schema`, value by value.
std::vector<std::string> result_row(MergeConnection& c, std::string_view schema, const std::vector<std::string>& cols,
                                    const std::string& key) {
  sqlite3_stmt* st = nullptr;
  const std::string q = fmt::format("SELECT {} FROM {}.results WHERE run_key = ?", joined(cols), schema);
  if (sqlite3_prepare_v2(c.handle(), q.c_str(), -1, &st, nullptr) != SQLITE_OK)
    throw sql::SqliteError(fmt::format("sqlite prepare: {} (in: {})", sqlite3_errmsg(c.handle()), q));
  sqlite3_bind_text(st, 1, key.c_str(), -1, SQLITE_TRANSIENT);
  std::vector<std::string> row;
  if (sqlite3_step(st) == SQLITE_ROW)
    for (int k = 0; k < sqlite3_column_count(st); ++k) row.push_back(exact_value(st, k));
  sqlite3_finalize(st);
  return row;
}

void require_known_tables(MergeConnection& c, std::string_view schema, const fs::path& file) {
  for (const std::string& t : c.texts(fmt::format(
           "SELECT name FROM {}.sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' ORDER BY name",
           schema)))
    if (std::find(std::begin(merged_tables), std::end(merged_tables), t) == std::end(merged_tables))
      throw std::runtime_error(fmt::format(
          "merge: {} has a table '{}' that merge does not know (sweep/merge.cpp): refusing to leave its rows "
          "behind",
          file.string(), t));
}

// The input (attached as `src`) read inside the merge's snapshot: the schema version (the file may
// have changed since check_input), the tables and their columns as the output's.
void require_same_schema(MergeConnection& c, const fs::path& in, const fs::path& out, int version) {
  if (const long long v = c.scalar("PRAGMA src.user_version"); v != version)
    throw std::runtime_error(fmt::format("merge: input {} has schema version {}, not {}", in.string(), v, version));
  require_known_tables(c, "src", in);
  for (std::string_view t : merged_tables)
    if (columns(c, "src", t) != columns(c, "main", t))
      throw std::runtime_error(fmt::format("merge: table {} of input {} has other columns than in {} ({} vs {})", t,
                                           in.string(), out.string(), joined(columns(c, "src", t)),
                                           joined(columns(c, "main", t))));
}

// The same key with other parameters: a hash collision or a changed canonical form.
void require_same_parameters(MergeConnection& c, const fs::path& in, const fs::path& out) {
  auto st = c.prepare(
      "SELECT s.run_key, s.params_json, m.params_json FROM src.runs s JOIN main.runs m ON m.run_key = s.run_key "
      "WHERE s.params_json IS NOT m.params_json ORDER BY s.run_key LIMIT 1");
  if (st.step())
    throw std::runtime_error(fmt::format(
        "merge: run {} has other parameters in {} than in {} (merged before):\n  {}: {}\n  {}: {}",
        st.column_text(0), in.string(), out.string(), in.string(), st.column_text(1), out.string(),
        st.column_text(2)));
}

// A run done in both must have the same results, bit for bit in every column (wall times,
// which live in runs and cycles, may differ: the first merged is kept).
void require_same_results(MergeConnection& c, const fs::path& in, const fs::path& out) {
  const std::vector<std::string> cols = columns(c, "main", "results");
  for (const std::string& key : c.texts(fmt::format(
           "SELECT s.run_key FROM src.runs s JOIN main.runs m ON m.run_key = s.run_key WHERE {} = 2 AND {} = 2 "
           "ORDER BY s.run_key",
           finish_rank("src", "s"), finish_rank("main", "m")))) {
    const auto a = result_row(c, "src", cols, key), b = result_row(c, "main", cols, key);
    std::string differ;
    for (std::size_t k = 0; k < cols.size(); ++k)
      if (a.at(k) != b.at(k)) differ += (differ.empty() ? "" : ", ") + cols[k];
    if (!differ.empty())
      throw std::runtime_error(fmt::format(
          "merge: run {} is done in {} and in {} (merged before) with different results (columns {}); refusing "
          "to choose: rerun it, or leave one of the databases out",
          key, in.string(), out.string(), differ));
  }
}

// Sweeps: new ones appended in their input order, every input sweep mapped to its output id;
// a later snapshot of a sweep merged before (it has run on since) updates its row. Returns the
// sweeps added.
int merge_sweeps(MergeConnection& c) {
  const std::vector<std::string> sweep_cols = columns(c, "main", "sweeps");
  std::vector<std::string> sweep_data, sweep_state;   // all but sweep_id; those not identifying
  std::string same_sweep;
  for (const std::string& col : sweep_cols) {
    if (col == "sweep_id") continue;
    sweep_data.push_back(col);
    if (std::find(std::begin(sweep_identity), std::end(sweep_identity), col) != std::end(sweep_identity))
      same_sweep += fmt::format("{}o.{} IS s.{}", same_sweep.empty() ? "" : " AND ", col, col);
    else sweep_state.push_back(col);
  }
  const int added = c.exec_changes(fmt::format(
      "INSERT INTO main.sweeps ({0}) SELECT {1} FROM src.sweeps s WHERE NOT EXISTS (SELECT 1 FROM main.sweeps o "
      "WHERE {2}) ORDER BY s.sweep_id",
      joined(sweep_data), joined(sweep_data, "s."), same_sweep));
  c.exec(fmt::format(
      "DROP TABLE IF EXISTS temp.merge_sweeps; "
      "CREATE TEMP TABLE merge_sweeps (src_id INTEGER PRIMARY KEY, out_id INTEGER NOT NULL); "
      "INSERT INTO temp.merge_sweeps SELECT s.sweep_id, (SELECT min(o.sweep_id) FROM main.sweeps o WHERE {}) "
      "FROM src.sweeps s",
      same_sweep));
  c.exec(fmt::format(
      "UPDATE main.sweeps AS o SET ({0}) = ({1}) FROM src.sweeps AS s JOIN temp.merge_sweeps p ON p.src_id = "
      "s.sweep_id WHERE o.sweep_id = p.out_id AND (coalesce(s.heartbeat_at, '') > coalesce(o.heartbeat_at, '') OR "
      "(o.finished_at IS NULL AND s.finished_at IS NOT NULL))",
      joined(sweep_state), joined(sweep_state, "s.")));
  return added;
}

// The winning runs' rows (temp.merge_winners) into the output: their runs rows inserted or
// updated, with their sweeps mapped, and the rows they own replaced.
void copy_winning_runs(MergeConnection& c) {
  // An input sweep's output id (temp.merge_sweeps, from merge_sweeps).
  const std::string mapped_sweep = "(SELECT p.out_id FROM temp.merge_sweeps p WHERE p.src_id = s.sweep_id)";
  for (std::string_view t : run_tables)
    c.exec(fmt::format(
        "DELETE FROM main.{} WHERE run_key IN (SELECT run_key FROM temp.merge_winners WHERE replaces = 1)", t));
  const std::vector<std::string> run_cols = columns(c, "main", "runs");
  std::string values, assigned, assigned_values;
  for (const std::string& col : run_cols) {
    const std::string v = col == "sweep_id" ? mapped_sweep : "s." + col;
    values += (values.empty() ? "" : ", ") + v;
    if (col == "run_key") continue;
    assigned += (assigned.empty() ? "" : ", ") + col;
    assigned_values += (assigned_values.empty() ? "" : ", ") + v;
  }
  c.exec(fmt::format(
      "INSERT INTO main.runs ({}) SELECT {} FROM src.runs s WHERE s.run_key IN (SELECT run_key FROM "
      "temp.merge_winners WHERE replaces = 0) ORDER BY s.run_key",
      joined(run_cols), values));
  c.exec(fmt::format(
      "UPDATE main.runs AS o SET ({}) = ({}) FROM src.runs AS s WHERE s.run_key = o.run_key AND o.run_key IN "
      "(SELECT run_key FROM temp.merge_winners WHERE replaces = 1)",
      assigned, assigned_values));
  for (std::string_view t : run_tables) {
    const std::string cols = joined(columns(c, "main", t));
    c.exec(fmt::format("INSERT INTO main.{0} ({1}) SELECT {1} FROM src.{0} WHERE run_key IN (SELECT run_key FROM "
                       "temp.merge_winners) ORDER BY rowid",
                       t, cols));
  }
}

// Runs: the input's row wins when the output has none, a less finished one, or (not done
// either) an older one. Counts the runs added and replaced into m.
void merge_runs(MergeConnection& c, MergedInput& m) {
  const std::string rank_src = finish_rank("src", "s"), rank_out = finish_rank("main", "o");
  c.exec(fmt::format(
      "DROP TABLE IF EXISTS temp.merge_winners; "
      "CREATE TEMP TABLE merge_winners (run_key TEXT PRIMARY KEY, replaces INTEGER NOT NULL); "
      "INSERT INTO temp.merge_winners SELECT s.run_key, o.run_key IS NOT NULL FROM src.runs s LEFT JOIN main.runs o "
      "ON o.run_key = s.run_key WHERE o.run_key IS NULL OR {0} > {1} OR ({0} = {1} AND {0} < 2 AND "
      "coalesce(s.updated_at, '') > coalesce(o.updated_at, ''))",
      rank_src, rank_out));
  m.added = static_cast<int>(c.scalar("SELECT count(*) FROM temp.merge_winners WHERE replaces = 0"));
  m.replaced = static_cast<int>(c.scalar("SELECT count(*) FROM temp.merge_winners WHERE replaces = 1"));
  if (m.added + m.replaced > 0) copy_winning_runs(c);
  c.exec(
      "INSERT OR IGNORE INTO main.sweep_runs (sweep_id, run_key) SELECT p.out_id, s.run_key FROM src.sweep_runs s "
      "JOIN temp.merge_sweeps p ON p.src_id = s.sweep_id ORDER BY p.out_id, s.run_key");
}

// Work-precision studies: a new row is added, a finished one replaces one that is not. Returns
// the rows added.
int merge_convergence(MergeConnection& c) {
  const std::vector<std::string> conv_cols = columns(c, "main", "convergence");
  std::string conv_set, conv_values;
  for (const std::string& col : conv_cols) {
    if (col == "study" || col == "integrator" || col == "dt") continue;
    conv_set += (conv_set.empty() ? "" : ", ") + col;
    conv_values += (conv_values.empty() ? "" : ", ") + ("s." + col);
  }
  const char* same_point = "o.study = s.study AND o.integrator = s.integrator AND o.dt = s.dt";
  const int added = c.exec_changes(fmt::format(
      "INSERT INTO main.convergence ({0}) SELECT {1} FROM src.convergence s WHERE NOT EXISTS (SELECT 1 FROM "
      "main.convergence o WHERE {2}) ORDER BY s.study, s.integrator, s.dt",
      joined(conv_cols), joined(conv_cols, "s."), same_point));
  c.exec(fmt::format(
      "UPDATE main.convergence AS o SET ({}) = ({}) FROM src.convergence AS s WHERE {} AND o.status IS NOT 'done' "
      "AND s.status = 'done'",
      conv_set, conv_values, same_point));
  return added;
}

// One input into the output (main), attached as `src`, in one transaction.
MergedInput merge_one(MergeConnection& c, const fs::path& in, const fs::path& out, int version) {
  MergedInput m;
  m.file = in;
  {
    auto attach = c.prepare("ATTACH DATABASE ? AS src");
    attach.bind(1, read_only_uri(in)).run();
  }
  struct Detach {
    MergeConnection& c;
    ~Detach() {
      try {
        c.exec("DETACH DATABASE src");
      } catch (...) {
      }
    }
  } detach{c};

  WriteTransaction tx(c);
  require_same_schema(c, in, out, version);
  m.runs = static_cast<int>(c.scalar("SELECT count(*) FROM src.runs"));
  require_same_parameters(c, in, out);
  require_same_results(c, in, out);
  m.sweeps_added = merge_sweeps(c);
  merge_runs(c, m);
  m.convergence_added = merge_convergence(c);
  // The model's tabulated resistances (shearfarm validate): functions of the model alone, so a
  // row of the input replaces the same point's.
  c.exec(
      "INSERT OR REPLACE INTO main.validation_resistance (ratio, xi, function, value) SELECT ratio, xi, function, "
      "value FROM src.validation_resistance ORDER BY ratio, xi, function");
  tx.commit();
  return m;
}

// Whether every run of every grid swept into the output is there: a shard forgotten shows here.
void check_grids(MergeConnection& c, MergeSummary& summary) {
  auto grids = c.prepare("SELECT grid_name, grid_text FROM sweeps GROUP BY grid_text ORDER BY min(sweep_id)");
  auto find = c.prepare(
      "SELECT status = 'done' AND EXISTS (SELECT 1 FROM results x WHERE x.run_key = r.run_key) FROM runs r WHERE "
      "r.run_key = ?");
  while (grids.step()) {
    const std::string name = grids.column_text(0);
    Grid grid;
    try {
      grid = parse_grid(grids.column_text(1), "grid " + name + " (stored with its sweep)");
    } catch (const std::exception& e) {
      summary.warnings.push_back(fmt::format("grid {}: not checked for missing runs: {}", name, e.what()));
      continue;
    }
    int present = 0, done = 0;
    for (const Scene& s : grid.scenes) {
      find.bind(1, run_key(s));
      if (find.step()) {
        ++present;
        done += find.column_int(0) != 0;
      }
      find.reset();
    }
    const int total = static_cast<int>(grid.scenes.size());
    summary.grids.push_back(fmt::format("grid {}: {} of {} runs, {} done", name, present, total, done));
    if (present < total)
      summary.warnings.push_back(fmt::format(
          "grid {}: {} of its {} runs are in none of the merged databases (a shard not run or not merged yet?)",
          name, total - present, total));
  }
}

}  // namespace

MergeSummary merge_databases(const fs::path& out, const std::vector<fs::path>& inputs) {
  if (out.empty()) throw InputError("--db: the output database is needed");
  if (inputs.empty()) throw InputError("merge: no input databases given (shearfarm merge --db OUT IN1 IN2 ...)");
  const int version = latest_schema_version();
  for (const fs::path& in : inputs) {
    if (!fs::is_regular_file(in)) throw InputError(fmt::format("merge: input {}: no such database file", in.string()));
    if (fs::exists(out) && fs::equivalent(in, out))
      throw InputError(fmt::format("merge: input {} is the output database --db {}", in.string(), out.string()));
  }
  for (const fs::path& in : inputs) check_input(in, version);

  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  DatabaseLock lock(out);
  { Database created(out, OpenMode::write); }   // created or migrated by the sweep's own schema code; refuses a newer one

  MergeConnection c(out);
  require_known_tables(c, "main", out);
  MergeSummary summary;
  for (const fs::path& in : inputs) summary.inputs.push_back(merge_one(c, in, out, version));

  {
    auto st = c.prepare(
        "SELECT count(*), coalesce(sum(status = 'done' AND EXISTS (SELECT 1 FROM results x WHERE x.run_key = "
        "r.run_key)), 0), coalesce(sum(status = 'failed'), 0) FROM runs r");
    st.step();
    summary.runs = static_cast<int>(st.column_int(0));
    summary.done = static_cast<int>(st.column_int(1));
    summary.failed = static_cast<int>(st.column_int(2));
    summary.unfinished = summary.runs - summary.done - summary.failed;
  }
  check_grids(c, summary);
  return summary;
}

}  // namespace shearfarm
