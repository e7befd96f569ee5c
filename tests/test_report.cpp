// `shearfarm report` end to end: a sweep database in, tables and figures out. Every tabulated
// number must equal the SQL view's, every figure must be a real PNG, the Markdown must parse,
// gaps (a failed run, a protocol not swept) must be stated, and another schema version refused.
#include <catch2/catch.hpp>

#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const fs::path source_dir = SHEARFARM_SOURCE_DIR;
const fs::path report_script = source_dir / "reports" / "make_report.py";

std::string quoted(const std::string& s) {   // for /bin/sh
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Output {
  int code = -1;
  std::string text;   // stdout and stderr together
};

Output run(const std::string& command) {
  Output out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) throw std::runtime_error("popen failed: " + command);
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, pipe)) out.text.append(buf, n);
  const int status = pclose(pipe);
  out.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return out;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// The one step that produces the database the report reads. Synthetic rows today (the
// engine cannot sweep yet); to test on real data, replace the body by a tiny real sweep
// (`shearfarm sweep` on a small grid writing `db`): every check below reads only the database.
void make_sweep_database(const fs::path& db) {
  const Output r = run("/usr/bin/python3 " +
                       quoted((source_dir / "reports" / "tests" / "synthetic_sweep.py").string()) +
                       " --db " + quoted(db.string()));
  INFO(r.text);
  REQUIRE(r.code == 0);
}

// Through the real binary when it was built, else the script it runs.
Output run_report(const fs::path& db, const fs::path& out) {
  const fs::path binary = SHEARFARM_BINARY;
  const std::string args = " --db " + quoted(db.string()) + " --out " + quoted(out.string());
  if (fs::exists(binary)) return run(quoted(binary.string()) + " report" + args);
  return run("/usr/bin/python3 " + quoted(report_script.string()) + args);
}

// --- SQLite, straight through the C API ---------------------------------------------------

class Database {
 public:
  explicit Database(const fs::path& file) {
    if (sqlite3_open(file.c_str(), &db_) != SQLITE_OK) throw std::runtime_error(sqlite3_errmsg(db_));
  }
  ~Database() { sqlite3_close(db_); }
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      std::string msg = err ? err : "?";
      sqlite3_free(err);
      throw std::runtime_error(msg + " in: " + sql);
    }
  }

  // Rows of a query with text parameters; each column as text (NULL -> nullopt).
  std::vector<std::vector<std::optional<std::string>>> rows(const std::string& sql,
                                                            const std::vector<std::string>& params = {}) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string(sqlite3_errmsg(db_)) + " in: " + sql);
    for (size_t i = 0; i < params.size(); ++i)
      sqlite3_bind_text(st, static_cast<int>(i + 1), params[i].c_str(), -1, SQLITE_TRANSIENT);
    std::vector<std::vector<std::optional<std::string>>> out;
    while (sqlite3_step(st) == SQLITE_ROW) {
      auto& row = out.emplace_back();
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const auto* t = sqlite3_column_text(st, c);
        row.push_back(t ? std::optional<std::string>(reinterpret_cast<const char*>(t)) : std::nullopt);
      }
    }
    sqlite3_finalize(st);
    return out;
  }

 private:
  sqlite3* db_ = nullptr;
};

std::optional<double> as_double(const std::optional<std::string>& s) {
  if (!s || s->empty()) return std::nullopt;
  return std::stod(*s);
}

// CSV numbers are printed at full precision (shortest round trip), so they equal the stored
// doubles; the tolerance only absorbs SQLite's own text conversion of REALs.
bool same(const std::optional<double>& a, const std::optional<double>& b) {
  if (!a || !b) return !a && !b;
  return std::abs(*a - *b) <= 1e-12 * std::max(std::abs(*a), std::abs(*b)) + 1e-300;
}

// --- file formats -----------------------------------------------------------------------------

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {   // RFC 4180 quoting
  const std::string text = read_text(p);
  std::vector<std::vector<std::string>> rows(1);
  std::string field;
  bool in_quotes = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_quotes) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') field += '"', ++i;
      else if (c == '"') in_quotes = false;
      else field += c;
    } else if (c == '"') {
      in_quotes = true;
    } else if (c == ',') {
      rows.back().push_back(field), field.clear();
    } else if (c == '\n') {
      rows.back().push_back(field), field.clear();
      rows.emplace_back();
    } else if (c != '\r') {
      field += c;
    }
  }
  if (!field.empty() || !rows.back().empty()) rows.back().push_back(field);
  if (rows.back().empty()) rows.pop_back();
  return rows;
}

size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  throw std::runtime_error("no column " + name);
}

// Cells of a Markdown table row: split on pipes not escaped by a backslash.
std::vector<std::string> markdown_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (size_t i = 1; i < line.size(); ++i) {
    if (line[i] == '|' && line[i - 1] != '\\') cells.push_back(cell), cell.clear();
    else cell += line[i];
  }
  return cells;   // the text after the closing pipe is dropped
}

// Checks every table in a Markdown file; returns how many there were.
int check_markdown_tables(const fs::path& p) {
  std::istringstream in(read_text(p));
  std::vector<std::string> block;
  int tables = 0;
  auto check = [&] {
    if (block.empty()) return;
    INFO(p.string() << ": " << block[0]);
    REQUIRE(block.size() >= 2);
    const size_t width = markdown_cells(block[0]).size();
    REQUIRE(width > 0);
    for (const auto& c : markdown_cells(block[1])) CHECK(std::regex_match(c, std::regex("-{3,}:?")));
    for (const auto& line : block) CHECK(markdown_cells(line).size() == width);
    ++tables;
    block.clear();
  };
  for (std::string line; std::getline(in, line);) {
    if (line.rfind('|', 0) == 0) block.push_back(line);
    else check();
  }
  check();
  return tables;
}

void check_png(const fs::path& p) {
  INFO(p.string());
  REQUIRE(fs::is_regular_file(p));
  const std::string data = read_text(p);
  REQUIRE(data.size() > 5000);
  CHECK(data.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
  CHECK(data.compare(12, 4, "IHDR") == 0);
  auto be32 = [&](size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(data[at])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(data[at + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(data[at + 2])) << 8) |
           static_cast<unsigned>(static_cast<unsigned char>(data[at + 3]));
  };
  CHECK(be32(16) > 100);   // width
  CHECK(be32(20) > 100);   // height
}

// --- the report under test ------------------------------------------------------------------

struct Quantity {
  const char* key;
  const char* view;
  bool has_error;
};
const Quantity quantities[] = {
    {"eta_star", "viscosity", true},        {"eta_prime", "viscosity", true},
    {"eta_dprime", "viscosity", true},      {"eta_star_hydro", "viscosity", true},
    {"eta_star_contact", "viscosity", true}, {"N1", "normal_stresses", true},
    {"N2", "normal_stresses", true},        {"Z", "coordination", true},
    {"D_eff", "diffusivity", true},         {"msd_slope", "diffusivity", false}};
const char* const figures[] = {"viscosity", "viscosity_budget", "normal_stresses", "msd",
                               "diffusivity", "coordination", "pair_distribution",
                               "protocol_comparison", "error_vs_walltime", "work_precision"};

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("shearfarm-test-report-" + std::to_string(getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

struct Built {
  fs::path db, out;
  Output result;
};

// The complete report, built once for all the checks that read it.
const Built& complete_report() {
  static const Built built = [] {
    Built b;
    const fs::path dir = scratch("complete");
    b.db = dir / "sweep.sqlite";
    b.out = dir / "report";
    make_sweep_database(b.db);
    b.result = run_report(b.db, b.out);
    return b;
  }();
  return built;
}

// Compares one pivot table (gamma0 rows, one value/error column pair per (phi, mu)) with the
// view; returns the number of values compared.
int compare_quantity_table(Database& db, const Quantity& q, const std::string& protocol,
                           const fs::path& csv) {
  const auto rows = read_csv(csv);
  REQUIRE(rows.size() >= 2);
  const auto& header = rows[0];
  REQUIRE(header[0] == "gamma0");
  const std::regex key(R"(phi=([0-9.]+) mu=([0-9.]+))");
  int compared = 0, nonempty = 0;
  const std::string cols = std::string(q.key) + (q.has_error ? std::string(", ") + q.key + "_err" : "");
  for (size_t r = 1; r < rows.size(); ++r) {
    const auto& row = rows[r];
    REQUIRE(row.size() == header.size());
    const bool steady = row[0].rfind("SS", 0) == 0;
    for (size_t c = 1; c < header.size(); c += q.has_error ? 2 : 1) {
      std::smatch m;
      REQUIRE(std::regex_match(header[c], m, key));
      std::string sql = "SELECT " + cols + " FROM " + q.view +
                        " WHERE abs(phi - ?) < 1e-12 AND abs(mu - ?) < 1e-12 AND ";
      std::vector<std::string> params{m[1], m[2]};
      if (steady) {
        sql += "protocol = 'ss'";
      } else {
        sql += "protocol = ? AND abs(gamma0 - ?) < 1e-12";
        params.push_back(protocol);
        params.push_back(row[0]);
      }
      const auto found = db.rows(sql, params);
      INFO(csv.string() << " row " << row[0] << " column " << header[c]);
      if (!steady && !row[c].empty()) ++nonempty;
      if (found.empty()) {
        CHECK(row[c].empty());
        continue;
      }
      REQUIRE(found.size() == 1);
      CHECK(same(as_double(row[c]), as_double(found[0][0])));
      if (q.has_error) CHECK(same(as_double(row[c + 1]), as_double(found[0][1])));
      ++compared;
    }
  }
  // Nothing the view has is left out of the table.
  const auto n = db.rows(std::string("SELECT count(*) FROM ") + q.view + " WHERE protocol = ? AND " +
                         q.key + " IS NOT NULL", {protocol});
  CHECK(std::to_string(nonempty) == *n[0][0]);
  return compared;
}

}  // namespace

TEST_CASE("report of a complete sweep: exit status and index", "[report]") {
  const Built& b = complete_report();
  INFO(b.result.text);
  REQUIRE(b.result.code == 0);
  CHECK(b.result.text.find((b.out / "index.md").string()) != std::string::npos);
  CHECK(fs::is_regular_file(b.out / "index.html"));
  const std::string index = read_text(b.out / "index.md");
  CHECK(index.find("synthetic-tiny") != std::string::npos);    // grid name
  CHECK(index.find("abc1234") != std::string::npos);           // commit
  CHECK(index.find("testhost") != std::string::npos);          // host
  CHECK(index.find("104 done, 0 failed, 0 missing") != std::string::npos);
  for (const char* f : figures) CHECK(index.find(std::string("figures/") + f + ".png") != std::string::npos);
}

TEST_CASE("every tabulated number equals the SQL view's", "[report]") {
  const Built& b = complete_report();
  REQUIRE(b.result.code == 0);
  Database db(b.db);
  int compared = 0;
  for (const Quantity& q : quantities)
    for (const std::string protocol : {"os", "rs", "rrs"})
      compared += compare_quantity_table(db, q, protocol,
                                         b.out / "tables" / (std::string(q.key) + "_" + protocol + ".csv"));
  CHECK(compared > 500);

  SECTION("the cost table equals run_cost") {
    const auto rows = read_csv(b.out / "tables" / "run_cost.csv");
    const auto& h = rows[0];
    REQUIRE(rows.size() == 1 + 104);
    for (size_t r = 1; r < rows.size(); ++r) {
      const auto v = db.rows("SELECT wall_seconds, strain, steps, eta_star, eta_star_err, rel_err "
                             "FROM run_cost WHERE run_key = ?", {rows[r][column(h, "run_key")]});
      REQUIRE(v.size() == 1);
      const char* cols[] = {"wall_seconds", "strain", "steps", "eta_star", "eta_star err", "rel_err"};
      for (int k = 0; k < 6; ++k) {
        INFO(rows[r][0] << " " << cols[k]);
        CHECK(same(as_double(rows[r][column(h, cols[k])]), as_double(v[0][k])));
      }
    }
  }
  SECTION("the work-precision table lists the convergence study") {
    const auto rows = read_csv(b.out / "tables" / "work_precision.csv");
    const auto n = db.rows("SELECT count(*) FROM convergence");
    CHECK(std::to_string(rows.size() - 1) == *n[0][0]);
  }
}

TEST_CASE("derived quantities: Pine et al. amplitude and the minimum-viscosity amplitude", "[report]") {
  const Built& b = complete_report();
  REQUIRE(b.result.code == 0);
  const auto pine = read_csv(b.out / "tables" / "pine_critical_amplitude.csv");
  REQUIRE(pine.size() == 3);   // phi = 0.40, 0.55
  for (size_t r = 1; r < pine.size(); ++r) {
    const double phi = std::stod(pine[r][0]);
    const double g = std::stod(pine[r][column(pine[0], "gamma_0c")]);
    CHECK(g == Approx(0.14 * std::pow(phi, -1.93)));
    CHECK(std::stod(pine[r][column(pine[0], "gamma_0c_low")]) < g);
    CHECK(std::stod(pine[r][column(pine[0], "gamma_0c_high")]) > g);
  }
  const auto gm = read_csv(b.out / "tables" / "minimum_viscosity_amplitude.csv");
  REQUIRE(gm.size() == 1 + 2 * 2 * 3 + 2);   // OS and RS at 2 phi x 3 mu, RRS at 2 mu
  for (size_t r = 1; r < gm.size(); ++r) {
    INFO(gm[r][0] << " " << gm[r][1] << " " << gm[r][2]);
    const double g = std::stod(gm[r][column(gm[0], "gamma_0m")]);
    CHECK(g > 0.05);
    CHECK(g < 5.0);
    CHECK(std::stod(gm[r][column(gm[0], "gamma_0m_low")]) <= g);
    CHECK(std::stod(gm[r][column(gm[0], "gamma_0m_high")]) >= g);
  }
  const auto fit = read_csv(b.out / "tables" / "error_vs_walltime_fit.csv");
  REQUIRE(fit.size() >= 2);
  CHECK(fit[1][0] == "all protocols");
  // Synthetic batch means: the error shrinks roughly like 1/sqrt(t).
  CHECK(std::stod(fit[1][column(fit[0], "exponent")]) == Approx(-0.5).margin(0.15));
}

TEST_CASE("every figure is a PNG of real size, with an SVG beside it", "[report]") {
  const Built& b = complete_report();
  REQUIRE(b.result.code == 0);
  for (const char* f : figures) {
    check_png(b.out / "figures" / (std::string(f) + ".png"));
    CHECK(fs::is_regular_file(b.out / "figures" / (std::string(f) + ".svg")));
  }
}

TEST_CASE("the Markdown tables parse", "[report]") {
  const Built& b = complete_report();
  REQUIRE(b.result.code == 0);
  int tables = check_markdown_tables(b.out / "index.md");
  for (const auto& e : fs::directory_iterator(b.out / "tables"))
    if (e.path().extension() == ".md") tables += check_markdown_tables(e.path());
  CHECK(tables > 60);
  CHECK(fs::is_regular_file(b.out / "tables" / "eta_star_os.tex"));
  CHECK(read_text(b.out / "tables" / "eta_star_os.tex").find("\\toprule") != std::string::npos);
}

TEST_CASE("a failed run and a protocol not swept leave stated gaps, not a crash", "[report]") {
  const fs::path dir = scratch("gaps");
  const fs::path db_path = dir / "sweep.sqlite", out = dir / "report";
  make_sweep_database(db_path);
  std::string failed, pending;
  {
    Database db(db_path);
    failed = *db.rows("SELECT run_key FROM runs WHERE protocol = 'os' AND phi = 0.55 AND mu = 0.5 "
                      "AND gamma0 = 0.5")[0][0];
    pending = *db.rows("SELECT run_key FROM runs WHERE protocol = 'rs' AND phi = 0.4 AND mu = 0 "
                       "AND gamma0 = 0.2")[0][0];
    const std::string gone = "run_key IN ('" + failed + "', '" + pending +
                             "') OR run_key IN (SELECT run_key FROM runs WHERE protocol = 'rrs')";
    for (const char* t : {"results", "cycles", "msd", "gofr"})
      db.exec(std::string("DELETE FROM ") + t + " WHERE " + gone);
    db.exec("DELETE FROM runs WHERE protocol = 'rrs'");   // reversible rotary shear not swept
    db.exec("DELETE FROM convergence");                   // no integrator study of its own
    db.exec("UPDATE runs SET status = 'failed', attempts = 3, error = 'engine: particle overlap "
            "exceeded 10% of a1 | dt halved 4 times' WHERE run_key = '" + failed + "'");
    db.exec("UPDATE runs SET status = 'pending', steps = NULL, strain = NULL, wall_seconds = NULL "
            "WHERE run_key = '" + pending + "'");
  }
  const Output r = run_report(db_path, out);
  INFO(r.text);
  REQUIRE(r.code == 0);
  const std::string index = read_text(out / "index.md");
  CHECK(index.find("88 done, 1 failed, 1 missing") != std::string::npos);
  CHECK(index.find(failed) != std::string::npos);
  CHECK(index.find("particle overlap exceeded") != std::string::npos);   // the error text
  CHECK(index.find(pending) != std::string::npos);
  CHECK(index.find("RRS (reversible rotary shear) not swept") != std::string::npos);
  CHECK(index.find("protocol_comparison not made") != std::string::npos);
  CHECK(read_text(out / "tables" / "eta_star_os.md").find("| failed |") != std::string::npos);
  CHECK(read_text(out / "tables" / "eta_star_rs.md").find("| pending |") != std::string::npos);
  CHECK_FALSE(fs::exists(out / "tables" / "eta_star_rrs.csv"));
  // Without a study of its own the report shows the bundled one of the default scenes.
  CHECK(index.find("holds no integrator study: shown is the one bundled") != std::string::npos);
  const auto study = read_csv(out / "tables" / "work_precision.csv");
  CHECK(study.size() > 1 + 4);
  for (const char* f : {"viscosity", "viscosity_budget", "normal_stresses", "msd", "diffusivity",
                        "coordination", "error_vs_walltime", "work_precision"})
    check_png(out / "figures" / (std::string(f) + ".png"));
  check_markdown_tables(out / "index.md");
  // The failed run is no number in the table.
  Database db(db_path);
  compare_quantity_table(db, quantities[0], "os", out / "tables" / "eta_star_os.csv");
}

TEST_CASE("a database of another schema version is refused with a clear message", "[report]") {
  const fs::path dir = scratch("version");
  const fs::path db_path = dir / "sweep.sqlite", out = dir / "report";
  make_sweep_database(db_path);
  Database(db_path).exec("PRAGMA user_version = 99");
  const Output r = run_report(db_path, out);
  INFO(r.text);
  CHECK(r.code != 0);
  CHECK(r.text.find("schema version 99") != std::string::npos);
  CHECK(std::regex_search(r.text, std::regex("supports schema version [0-9]+")));   // the expected one
  CHECK_FALSE(fs::exists(out / "index.md"));
}
