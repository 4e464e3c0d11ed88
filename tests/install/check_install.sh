#!/bin/sh
# Installs the build tree into a temporary prefix and runs the installed coopnav from elsewhere:
# no build or source path on any search path or inside any installed binary, the prefix still
# works once moved, and COOPNAV_DATA_DIR points the binary at another data tree.
# Usage: check_install.sh CMAKE BUILD_DIR SOURCE_DIR
set -eu
cmake=$1
build=$(cd "$2" && pwd -P)
source=$(cd "$3" && pwd -P)

tmp=$(mktemp -d "${TMPDIR:-/tmp}/coopnav-install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
fail() {
  echo "check_install: FAIL: $*" >&2
  exit 1
}

"$cmake" --install "$build" --prefix "$prefix" >"$tmp/install.log" 2>&1 || {
  cat "$tmp/install.log" >&2
  fail "cmake --install $build --prefix $prefix"
}
exe=$prefix/bin/coopnav
data=$prefix/share/coopnav
scenario=sim/scenarios/paper/mu0_dchi70_r100.yaml
for f in "$exe" "$data/$scenario" "$data/deploy/dds/loopback/cyclonedds.xml" "$data/deploy/swarm/join_leave.yaml" \
         "$data/web/index.html" "$data/web/station.js"; do
  [ -e "$f" ] || fail "$f not installed"
done
# The web station's uPlot, from tests/js/node_modules when npm ci ran there.
if [ -f "$source/tests/js/node_modules/uplot/dist/uPlot.iife.min.js" ]; then
  [ -f "$data/web/vendor/uPlot.iife.min.js" ] || fail "$data/web/vendor/uPlot.iife.min.js not installed"
fi
# Every navigation file an installed scenario or configuration names is installed too.
for name in $(grep -rhoE 'rtklib:[A-Za-z0-9._-]+' "$data/sim" "$data/deploy" | sed 's/^rtklib://' | sort -u); do
  [ -f "$data/data/rtklib/$name" ] || fail "rtklib:$name named by an installed file, $data/data/rtklib/$name missing"
done

# No source or build path in what was installed (strings, the RPATH included).
libs=$(find "$prefix" -name '*.so*' -type f)
[ -n "$libs" ] || fail "no shared library installed under $prefix"
for f in "$exe" $libs; do
  for dir in "$source" "$build" "$2" "$3"; do
    if strings -a "$f" | grep -F -- "$dir" >"$tmp/leak"; then
      head -5 "$tmp/leak" >&2
      fail "$f contains '$dir'"
    fi
  done
  if readelf -d "$f" | grep -E 'R(UN)?PATH' | grep -v -F '$ORIGIN' >"$tmp/rpath"; then
    cat "$tmp/rpath" >&2
    fail "$f has an RPATH entry that is not relative to \$ORIGIN"
  fi
done

# A clean environment: nothing points into the build tree.
run() {
  env -i HOME="$tmp" PATH=/usr/local/bin:/usr/bin:/bin "$@"
}
mkdir "$tmp/work"
cd "$tmp/work"
run ldd "$exe" >"$tmp/ldd"
if grep -q 'not found' "$tmp/ldd"; then
  cat "$tmp/ldd" >&2
  fail "unresolved libraries"
fi
for lib in $(grep -oE 'libcoopnav_[a-z_]+\.so' "$tmp/ldd" | sort -u); do
  grep -F "$lib => $prefix/" "$tmp/ldd" >/dev/null || {
    cat "$tmp/ldd" >&2
    fail "$lib not resolved inside $prefix"
  }
done
grep -q 'libcoopnav_sim\.so' "$tmp/ldd" || fail "ldd lists no coopnav library"

# The installed scenario from another working directory (output there).
sim() {
  run "$@" sim --scenario "$scenario_path" --runs 1 --duration 20 --threads 1 --out out >"$tmp/sim.log" 2>&1 || {
    cat "$tmp/sim.log" >&2
    fail "$* sim --scenario $scenario_path"
  }
  [ -s out/summary.json ] || fail "$* sim wrote no out/summary.json"
  rm -rf out
}
scenario_path=$data/$scenario
sim "$exe"
# coopnav paper's default scenarios: DATA_DIR/sim/scenarios.
run "$exe" paper --case zigzag_chief --runs 1 --duration 10 --threads 1 --out paper >"$tmp/paper.log" 2>&1 || {
  cat "$tmp/paper.log" >&2
  fail "paper on the installed scenarios"
}
[ -s paper/report.md ] || fail "paper wrote no paper/report.md"
run "$exe" launch "$data/deploy/swarm/join_leave.yaml" --dry-run >"$tmp/launch.log" 2>&1 || {
  cat "$tmp/launch.log" >&2
  fail "launch of the installed manifest"
}

# The prefix moved: everything is found relative to the binary.
mv "$prefix" "$tmp/moved"
scenario_path=$tmp/moved/share/coopnav/$scenario
sim "$tmp/moved/bin/coopnav"

# The data elsewhere, named by COOPNAV_DATA_DIR.
mv "$tmp/moved/share/coopnav" "$tmp/data"
scenario_path=$tmp/data/$scenario
sim env COOPNAV_DATA_DIR="$tmp/data" "$tmp/moved/bin/coopnav"
echo "check_install: OK"
