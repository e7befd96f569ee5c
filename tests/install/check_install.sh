#!/bin/sh
# The installed program on its own: `cmake --install` into a fresh prefix, then a tiny sweep and
# its report run by the installed binary from a folder outside the source tree, with the source
# and build trees hidden (a private mount namespace with an empty tmpfs over the source tree,
# where the machine allows one; said so otherwise). Usage: check_install.sh SOURCE_DIR BUILD_DIR
set -eu
src=$1
build=$2
top=$(mktemp -d "${TMPDIR:-/tmp}/shearfarm-install-XXXXXX")
trap 'rm -rf "$top"' EXIT
prefix=$top/prefix
work=$top/work
mkdir -p "$work"

fail() { echo "check_install: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" > "$top/install.log" || { cat "$top/install.log"; fail "cmake --install failed"; }
bin=$prefix/bin/shearfarm
data=$prefix/share/shearfarm
for f in "$bin" "$data/reports/make_report.py" "$data/reports/make_validation.py" \
         "$data/reports/shearfarm_report/report.py" "$data/reports/shearfarm_report/validation/document.py" \
         "$data/reports/queries/viscosity.sql" \
         "$data/reports/data/work_precision.sql" "$data/schema/001_init.sql" "$data/grids/quick.toml" \
         "$data/grids/paper.toml"; do
  [ -e "$f" ] || fail "not installed: $f"
done
[ ! -e "$data/reports/tests" ] || fail "the report's tests were installed"

# Two runs of 20 particles, a few strain units each.
cat > "$work/tiny.toml" <<'TOML'
name = "tiny"
description = "The install test: SS and OS at N = 20"
[scene]
particles = 20
phi = 0.4
mu = 0.0
preshear_strain = 0.5
strain = 8
[axes]
protocol = ["ss", "os"]
gamma0 = [1.0]
TOML

# The commands, run from $work by the installed binary alone.
cat > "$work/commands.sh" <<SH
set -eu
cd "$work"
"$bin" sweep tiny.toml --db tiny.sqlite --jobs 1 > sweep.log 2>&1 || { cat sweep.log; exit 1; }
"$bin" report --db tiny.sqlite --out report > report.log 2>&1 || { cat report.log; exit 1; }
/usr/bin/python3 "$data/reports/make_validation.py" --db tiny.sqlite --grid quick --out validation > validation.log 2>&1 \
  || { cat validation.log; exit 1; }
[ ! -e "$src" ] || [ -z "\$(ls -A "$src")" ] && echo "source tree hidden" || echo "source tree visible"
SH

hidden=no
if unshare -m sh -c "mount -t tmpfs none '$build' && mount -t tmpfs none '$src' && sh '$work/commands.sh'" \
     > "$top/run.log" 2>&1; then
  hidden=yes
elif grep -q "source tree" "$top/run.log"; then
  cat "$top/run.log"; fail "the installed binary failed with the source tree hidden"
else
  echo "check_install: no private mount namespace here ($(head -1 "$top/run.log")): the source tree stays visible"
  sh "$work/commands.sh" > "$top/run.log" 2>&1 || { cat "$top/run.log"; fail "the installed binary failed"; }
fi
cat "$top/run.log"
[ $hidden = no ] || grep -q "source tree hidden" "$top/run.log" || fail "the source tree was not hidden"

sqlite3_count() { /usr/bin/python3 -c "import sqlite3,sys; print(sqlite3.connect(sys.argv[1]).execute(sys.argv[2]).fetchone()[0])" "$@"; }
[ "$(sqlite3_count "$work/tiny.sqlite" "SELECT count(*) FROM runs WHERE status = 'done'")" = 2 ] || fail "the sweep did not finish its 2 runs"
[ "$(sqlite3_count "$work/tiny.sqlite" "SELECT count(*) FROM results")" = 2 ] || fail "the sweep stored no results"
[ -s "$work/report/index.md" ] || fail "no report/index.md"
[ -s "$work/report/index.html" ] || fail "no report/index.html"
ls "$work/report"/figures/*.png > /dev/null 2>&1 || fail "the report drew no figure"
[ -s "$work/validation/validation.md" ] || fail "no validation/validation.md"
echo "check_install: installed into $prefix; sweep, report and the validation report ran from $work (source tree hidden: $hidden)"
