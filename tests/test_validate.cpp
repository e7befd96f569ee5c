// `shearfarm validate`: the model's resistances it tabulates are Jeffrey & Onishi's singular
// terms, bad --grid is refused, and the quick validation (the CI run, about 2-3 minutes on 2
// cores) writes a report in which every check has its claim, source, tolerance and a verdict.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <regex>
#include <string>

#include "process_support.hpp"
#include "sweep/database.hpp"
#include "sweep/grid.hpp"
#include "sweep/merge.hpp"
#include "sweep/validation.hpp"

using namespace shearfarm;
using namespace shearfarm::test;   // scratch, run, read_file, Outcome
namespace fs = std::filesystem;

TEST_CASE("the tabulated model resistances are Jeffrey & Onishi's singular terms", "[validate]") {
  const auto values = model_resistances({1.0, 1.4});
  REQUIRE(values.size() == 2 * 41 * 5);
  int checked = 0;
  for (const ResistanceValue& v : values) {
    const double L = std::log(1 / v.xi), l = v.ratio, b = 1 + l;
    double exact = 0;   // Jeffrey & Onishi (1984) near-contact forms without their O(1) constants
    if (v.function == "X11A") exact = 2 * l * l / (b * b * b) / v.xi + l * (1 + 7 * l + l * l) / (5 * b * b * b) * L;
    if (v.function == "Y11A") exact = 4 * l * (2 + l + 2 * l * l) / (15 * b * b * b) * L;
    if (v.function == "Y11B") exact = -l * (4 + l) / (5 * b * b) * L;
    if (v.function == "Y11C") exact = 2 * l / (5 * b) * L;
    if (v.function == "Y12C") exact = l * l / (10 * b) * L;
    INFO(v.function << " ratio " << v.ratio << " xi " << v.xi << ": " << v.value << " vs " << exact);
    REQUIRE(exact != 0);
    CHECK(std::abs(v.value - exact) <= 1e-12 * std::abs(exact));
    ++checked;
  }
  CHECK(checked == static_cast<int>(values.size()));
  // Equal spheres: X11A = 1/(4 xi) + 9/40 ln(1/xi), the leading terms the issue quotes.
  const ResistanceValue& x = values.front();
  REQUIRE(x.function == "X11A");
  CHECK(x.value == Approx(1 / (4 * x.xi) + 0.225 * std::log(1 / x.xi)).epsilon(1e-12));
}

TEST_CASE("the validation grids parse and record what the checks need", "[validate]") {
  const Grid quick = load_grid("validate-quick");
  CHECK(quick.scenes.size() == 14);   // OS, RS x 4 gamma0; SS x 4; dilute SS x 2
  CHECK(quick.farm.pair_distribution);
  for (const Scene& s : quick.scenes) CHECK(s.particles == 50);
  const Grid full = load_grid("validate-full");
  CHECK(full.farm.pair_distribution);
  int periodic = 0;
  for (const Scene& s : full.scenes) {
    if (s.protocol == Protocol::steady) continue;
    ++periodic;
    // Seed 2: never a run of the paper grid (seed 1, no g), so g is recorded in any order.
    CHECK(s.seed == 2);
    CHECK(s.phi == 0.40);
    CHECK(s.particles == 500);
  }
  CHECK(periodic == 24);
}

TEST_CASE("merge carries the tabulated resistances", "[validate][merge]") {
  const fs::path dir = scratch("shearfarm-validate") / "merge";
  fs::create_directories(dir);
  {
    Database in(dir / "in.sqlite");
    store_resistances(in, model_resistances({1.0, 1.4}));
  }
  merge_databases(dir / "out.sqlite", {dir / "in.sqlite"});
  CHECK(count(dir / "out.sqlite", "SELECT count(*) FROM validation_resistance") == 2 * 41 * 5);
  CHECK(dump(dir / "out.sqlite", "SELECT * FROM validation_resistance ORDER BY ratio, xi, function") ==
        dump(dir / "in.sqlite", "SELECT * FROM validation_resistance ORDER BY ratio, xi, function"));
}

TEST_CASE("validate refuses a grid other than quick and full", "[validate]") {
  CHECK(validation_grids("quick") == std::vector<std::string>{"validate-quick"});
  CHECK(validation_grids("full") == std::vector<std::string>{"validate-full", "paper"});
  CHECK_THROWS_AS(validation_grids("paper"), InputError);
  const fs::path dir = scratch("shearfarm-validate");
  const Outcome o = run(dir, {"validate", "--db", (dir / "bad.sqlite").string(), "--grid", "huge"}, "bad",
                        std::chrono::seconds(60));
  CHECK(o.code == 2);
  CHECK(o.err.find("--grid huge") != std::string::npos);
  CHECK(!fs::exists(dir / "bad.sqlite"));
}

TEST_CASE("validate refuses a notes file that names no check, before it runs the grid", "[validate][notes]") {
  const fs::path dir = scratch("shearfarm-validate") / "notes";
  fs::create_directories(dir);
  const fs::path notes = dir / "notes.md";
  {
    std::ofstream f(notes);
    f << "# explanations\n\n## os-minimum\nA model difference.\n\n## os-minimun\nA typo.\n";
  }
  const Outcome o = run(dir, {"validate", "--db", (dir / "notes.sqlite").string(), "--notes", notes.string()},
                        "bad-notes", std::chrono::seconds(60));
  INFO(o.out << o.err);
  CHECK(o.code == 2);
  CHECK(o.err.find("line 6: 'os-minimun' is not a check") != std::string::npos);
  CHECK(!fs::exists(dir / "notes.sqlite"));
  const Outcome missing = run(dir, {"validate", "--db", (dir / "notes.sqlite").string(), "--notes",
                                    (dir / "absent.md").string()}, "absent-notes", std::chrono::seconds(60));
  CHECK(missing.code == 2);
  CHECK(missing.err.find("absent.md: cannot read it") != std::string::npos);
  CHECK(!fs::exists(dir / "notes.sqlite"));
}

namespace {

void exec_sql(const fs::path& db, const char* sql) {
  sqlite3* c = nullptr;
  REQUIRE(sqlite3_open(db.c_str(), &c) == SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(c, sql, nullptr, nullptr, &err);
  INFO((err ? err : ""));
  sqlite3_free(err);
  sqlite3_close(c);
  REQUIRE(rc == SQLITE_OK);
}

// The validation report of `db` as the full grid (its one sweep renamed 'paper').
std::string full_report(const fs::path& dir, const fs::path& db) {
  const std::string script = std::string(SHEARFARM_SOURCE_DIR) + "/reports/make_validation.py";
  const std::string cmd = "/usr/bin/python3 '" + script + "' --db '" + db.string() + "' --grid full --out '" +
                          (dir / "report").string() + "' > '" + (dir / "log").string() + "' 2>&1";
  INFO(cmd);
  REQUIRE(std::system(cmd.c_str()) == 0);
  return read_file(dir / "report" / "validation.md");
}

}  // namespace

TEST_CASE("the verdicts follow the data, and no data decides nothing", "[validate]") {
  const fs::path dir = scratch("shearfarm-validate") / "synthetic";
  fs::create_directories(dir);
  const fs::path db = dir / "synthetic.sqlite";
  const std::string gen = "/usr/bin/python3 '" + std::string(SHEARFARM_SOURCE_DIR) +
                          "/reports/tests/synthetic_sweep.py' --db '" + db.string() + "' > /dev/null";
  REQUIRE(std::system(gen.c_str()) == 0);
  exec_sql(db, "UPDATE sweeps SET grid_name = 'paper'; INSERT INTO sweep_runs SELECT 1, run_key FROM runs;");
  // The synthetic sweep is paper-shaped: gamma_0,m falls with phi in both protocols and the
  // protocols' gamma_0,m approach each other, with small errors.
  const std::string md = full_report(dir, db);
  CHECK(md.find("### gm-trends: **PASS**") != std::string::npos);
  CHECK(md.find(": **FAIL**") != std::string::npos);   // its RS minimum is not higher: a FAIL shows
  // Without the grid's runs every check is UNDECIDED (the resistance table is absent too).
  exec_sql(db, "DELETE FROM sweep_runs;");
  const std::string none = full_report(dir, db);
  CHECK(none.find(": **PASS**") == std::string::npos);
  CHECK(none.find(": **FAIL**") == std::string::npos);
  CHECK(none.find("0 PASS, 0 FAIL, 15 UNDECIDED") != std::string::npos);
}

TEST_CASE("the quick validation writes every check with a verdict", "[validate][slow]") {
  const fs::path dir = scratch("shearfarm-validate");
  const fs::path db = dir / "quick.sqlite", out = dir / "report";
  const Outcome o = run(dir, {"validate", "--db", db.string(), "--grid", "quick", "--out", out.string(), "--jobs", "2"},
                        "quick", std::chrono::seconds(1200));
  INFO(o.out << o.err);
  REQUIRE(o.code == 0);
  const std::string md = read_file(out / "validation.md");
  const char* checks[] = {"os-minimum", "rs-minimum", "gm-trends", "large-amplitude", "normal-stresses",
                          "os-absorbing", "os-transition", "rs-contacts", "rs-diffusive", "rrs", "pair-distribution", "ss-viscosity",
                          "ss-normal-stresses", "resistances", "dilute"};
  for (const char* c : checks) {
    INFO(c);
    CHECK(std::regex_search(md, std::regex(std::string("### ") + c + ": \\*\\*(PASS|FAIL|UNDECIDED)\\*\\*")));
  }
  // Every check states its claim, source, measurement and tolerance; an UNDECIDED one, what
  // would decide it.
  const auto count = [&](const std::string& s) {
    std::size_t n = 0;
    for (std::size_t p = md.find(s); p != std::string::npos; p = md.find(s, p + 1)) ++n;
    return n;
  };
  const std::size_t n = std::size(checks);
  CHECK(count("- **Claim:**") == n);
  CHECK(count("- **Source:**") == n);
  CHECK(count("- **Measured:**") == n);
  CHECK(count("- **Tolerance:**") == n);
  CHECK(count("- **What would decide it:**") == count(": **UNDECIDED**"));
  // Checks a short run decides: the resistances are exact, Einstein's term is imposed.
  CHECK(md.find("### resistances: **PASS**") != std::string::npos);
  CHECK(md.find("### dilute: **PASS**") != std::string::npos);
  // Checks that need the paper's long runs cannot pass on the quick grid.
  CHECK(md.find("### os-minimum: **PASS**") == std::string::npos);
  CHECK(md.find("### large-amplitude: **PASS**") == std::string::npos);
  CHECK(fs::exists(out / "viscosity.png"));
  CHECK(fs::exists(out / "resistances.png"));
  // Resumable: a second run finds every run done and computes none.
  const Outcome again = run(dir, {"validate", "--db", db.string(), "--grid", "quick", "--out", out.string()},
                            "again", std::chrono::seconds(300));
  INFO(again.out << again.err);
  CHECK(again.code == 0);
  CHECK(again.out.find(" 0 done now") != std::string::npos);
  CHECK(again.out.find(" 0 done before") == std::string::npos);
}
