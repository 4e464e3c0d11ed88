#!/usr/bin/env bash
# Every command that writes a summary: its output parsed by a strict JSON parser (node's
# JSON.parse, which refuses nan and Infinity), including a run whose statistics are undefined
# (a sim too short for one 10 Hz sample: its RMS, maximum and NEES are NaN in the program, null in
# the file).
#   check_summaries.sh COOPNAV_EXE SOURCE_DIR WORK_DIR
set -euo pipefail
exe=$1 src=$2 work=$3
check="node $src/tests/js/strict_json.cjs"
scenario=$src/sim/scenarios/paper/mu0_dchi70_r100.yaml
rm -rf "$work" && mkdir -p "$work" && cd "$work"
fail() { echo "check_summaries: $*" >&2; exit 1; }

# coopnav sim past rms_from_s (60 s): finite statistics.
"$exe" sim --scenario "$scenario" --runs 2 --duration 70 --threads 2 --out sim >sim.log 2>&1 || { cat sim.log; fail "sim"; }
$check sim/summary.json --schema sim --number coop.rms.att_deg.0 --number nocoop.max.acc_bias_mps2.2

# coopnav sim too short for a sample: no sample in the window, NaN -> null.
"$exe" sim --scenario "$scenario" --runs 1 --duration 0.05 --threads 1 --out short >short.log 2>&1 || { cat short.log; fail "short sim"; }
grep -q "att RMS \[nan nan nan\]" short.log || { cat short.log; fail "the short run's RMS is not NaN in the program"; }
$check short/summary.json --schema sim --null coop.rms.att_deg.0 --null nocoop.max.gyro_bias_radps.1 \
  --null coop.mean_final_nees_biases

# coopnav paper: one summary.json per case.
"$exe" paper --case zigzag_chief --runs 1 --duration 70 --threads 1 --out paper >paper.log 2>&1 || { cat paper.log; fail "paper"; }
$check paper/zigzag_chief/summary.json --schema sim --number coop.rms.acc_bias_mps2.0

# coopnav monitor --json: every line (the closing summary included) is JSON; and its JSON log lines.
"$exe" monitor --domain 232 --until 0.5 --json >monitor.jsonl 2>monitor.err || { cat monitor.err; fail "monitor"; }
grep -q '"event":"summary"' monitor.jsonl || fail "monitor wrote no summary line"
$check monitor.jsonl --lines
"$exe" monitor --domain 232 --until 0.5 --log-format json >monitor_log.jsonl 2>&1 || fail "monitor --log-format json"
$check monitor_log.jsonl --lines
echo "check_summaries: every summary parses strictly"
