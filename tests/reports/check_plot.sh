#!/usr/bin/env bash
# scripts/plot on a coopnav sim output: both figures drawn (matplotlib, Debian's python3), and a
# folder without runs refused with a message.
#   check_plot.sh COOPNAV_EXE SOURCE_DIR WORK_DIR
set -euo pipefail
exe=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "check_plot: $*" >&2; exit 1; }
"$exe" sim --scenario "$src/sim/scenarios/paper/mu0_dchi70_r100.yaml" --runs 1 --duration 80 --threads 1 --out sim \
  >sim.log 2>&1 || { cat sim.log; fail "sim"; }
"$src/scripts/plot" sim >plot.log 2>&1 || { cat plot.log; fail "scripts/plot"; }
for f in bias_error attitude_error consistency; do
  size=$(stat -c %s "sim/figures/$f.png")
  [ "$size" -gt 30000 ] || fail "sim/figures/$f.png has $size bytes"
  head -c 8 "sim/figures/$f.png" | od -An -c | grep -q "P   N   G" || fail "sim/figures/$f.png is not a PNG"
done
mkdir -p empty/runs
if "$src/scripts/plot" empty >empty.log 2>&1; then fail "a folder without runs was accepted"; fi
grep -q "holds no run_<seed>_coop.csv" empty.log || { cat empty.log; fail "no reason given for the empty folder"; }
echo "check_plot: both figures drawn, an empty folder refused"
