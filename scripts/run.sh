#!/usr/bin/env bash
# The main job: set up, build, run the default (quick) sweep into results.sqlite and write the
# report. Usage: scripts/run.sh [GRID] [extra sweep flags]; GRID defaults to quick.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > build.configure.log 2>&1 || { cat build.configure.log; exit 1; }
cmake --build build -j"$(nproc)" --target shearfarm
grid="${1:-quick}"
shift || true
db="${SHEARFARM_DB:-results.sqlite}"
status=0
build/shearfarm sweep "$grid" --db "$db" "$@" || status=$?
if [ "$status" -ne 0 ] && [ "$status" -ne 3 ]; then
  exit "$status"   # interrupted: the sweep printed how to resume (run this command again)
fi
build/shearfarm report --db "$db" --out report
exit "$status"
