#!/bin/bash
# The command line against hostile input and faults (docs/reliability.md).
#   tests/cli/hostile.sh OMMPC SOURCE_DIR
# Each check prints "ok: ..." or "FAIL: ..."; the script exits non-zero if any failed.
set -u
OMMPC=$(realpath "$1")
SRC=$(realpath "$2")
# shellcheck source=tests/cli/common.sh
source "$(dirname "$(realpath "$0")")/common.sh" hostile
# expect CODE DESCRIPTION -- COMMAND...: the exit code and, in $OUT, stdout+stderr
expect() {
  local code=$1 what=$2
  shift 3
  OUT=$(timeout "${TIMEOUT:-120}" "$@" 2>&1)
  local rc=$?
  if [ "$rc" -eq "$code" ]; then ok "$what (exit $rc)"; else fail "$what: exit $rc, expected $code: $OUT"; fi
}
contains() {
  if printf '%s' "$OUT" | grep -qF -- "$1"; then ok "message names '$1'"; else fail "message lacks '$1': $OUT"; fi
}
json_ok() {
  if /usr/bin/python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$1" 2>/dev/null; then
    ok "valid JSON: $1"
  else
    fail "invalid JSON: $1"
  fi
}
no_injection() {
  if [ -e "$WORK/P" ] || [ -e "$WORK/Q" ]; then fail "a shell ran data: $1"; else ok "no shell ran data: $1"; fi
}

# ---- no shell anywhere in the sources
if grep -rnE '\b(std::)?(system|popen)\s*\(' "$SRC/src" "$SRC/apps" --include='*.cpp' --include='*.hpp' \
  | grep -vE '\.system\(|mpc\.system|\bsystem\(\) const'; then
  fail "system( or popen( in src/ or apps/"
else
  ok "no system( or popen( in src/ or apps/"
fi

# ---- hostile output directory and file names, with figures (the Python helper is spawned)
HOSTILE="out/x';touch P;'\$(touch Q)"
expect 0 "sim quadrotor --plot --out with a hostile name" -- \
  "$OMMPC" sim quadrotor -t hover --plant ideal -q --plot --out "$HOSTILE"
no_injection "sim quadrotor --out"
[ -f "$HOSTILE/hover_tracking.png" ] && ok "figure written into the hostile directory" || fail "no figure in $HOSTILE"

mkdir -p paths
cp "$SRC/examples/paths/yard-loop.csv" "paths/p';touch P;'\$(touch Q).csv"
expect 0 "sim ugv --path with a hostile file name --plot" -- \
  "$OMMPC" sim ugv -s plane -p "paths/p';touch P;'\$(touch Q).csv" --plant ideal -q --plot --out "$HOSTILE-ugv"
no_injection "sim ugv --path"
ls "$HOSTILE-ugv"/*.csv >/dev/null 2>&1 && ok "ugv log written" || fail "no ugv log"

mkdir -p "trajs/a';touch P;'"
cp "$SRC/examples/trajectories/figure-eight.csv" "trajs/a';touch P;'/we\"ird\\x.csv"
expect 0 "compare with hostile trajectory and output names, figures on" -- \
  "$OMMPC" compare -t "trajs/a';touch P;'/we\"ird\\x.csv" --controllers geometric -q --out "$HOSTILE-cmp"
no_injection "compare --out and trajectory"
json_ok "$HOSTILE-cmp/summary.json"
[ -f "$HOSTILE-cmp/report.html" ] && ok "report.html written" || fail "no report.html"

# ---- machine output is valid JSON whatever the names
if timeout 120 "$OMMPC" sim quadrotor -t "trajs/a';touch P;'/we\"ird\\x.csv" --plant ideal -q --json \
  --out weird >weird.stdout 2>/dev/null; then
  ok "sim quadrotor --json with a quote and a backslash in the file name"
else
  fail "sim quadrotor --json with a quote and a backslash in the file name"
fi
json_ok weird.stdout
json_ok weird/summary.json

# ---- equal base names get distinct logs
mkdir -p a b
cp "$SRC/examples/trajectories/figure-eight.csv" a/good.csv
cp "$SRC/examples/trajectories/figure-eight.csv" b/good.csv
expect 0 "two trajectories with the same base name" -- \
  "$OMMPC" sim quadrotor -t a/good.csv,b/good.csv --plant ideal -q --out same
if [ -f same/good.csv ] && [ -f same/good-2.csv ]; then ok "logs good.csv and good-2.csv"; else fail "logs: $(ls same)"; fi
/usr/bin/python3 - same/summary.json <<'EOF' && ok "summary names both logs" || fail "summary logs not distinct"
import json, sys
rows = json.load(open(sys.argv[1]))
assert [r["log"] for r in rows] == ["good.csv", "good-2.csv"], rows
EOF

# ---- a disk that fills up: exit 4, a clear message, no complete-looking summary
expect 0 "a first complete run" -- "$OMMPC" sim quadrotor -t hover --plant ideal -q --out full
[ -f full/summary.json ] && ok "first run wrote summary.json" || fail "first run: no summary.json"
expect 4 "the same run on a full disk (file-size limit)" -- \
  bash -c "trap '' XFSZ; ulimit -f 8; exec \"\$0\" sim quadrotor -t hover --plant ideal -q --out full" "$OMMPC"
contains "cannot write"
[ ! -e full/summary.json ] && ok "no stale summary.json beside the cut run" || fail "stale summary.json left"
[ ! -e full/config.yaml ] && ok "no stale config.yaml" || fail "stale config.yaml left"
if ls -a full | grep -q '\.tmp-'; then fail "temporary files left: $(ls -a full)"; else ok "no temporary files left"; fi
expect 4 "compare on a full disk" -- \
  bash -c "trap '' XFSZ; ulimit -f 8; exec \"\$0\" compare -t hover --controllers geometric -q --no-figures --out fullc" "$OMMPC"
contains "cannot write"
[ ! -e fullc/summary.json ] && ok "compare: no summary.json" || fail "compare: summary.json on a full disk"
touch afile
expect 4 "--out under a regular file" -- "$OMMPC" sim quadrotor -t hover --plant ideal -q --out afile/sub
contains "cannot create the output directory afile/sub"

# ---- a run that fails on its second trajectory writes nothing
printf 't,x,y,z,yaw\n0,0,0,1,0\n1,nan,0,1,0\n' >bad.csv
expect 1 "a bad second trajectory" -- "$OMMPC" sim quadrotor -t hover,bad.csv --plant ideal -q --out failed
contains "bad.csv"
[ ! -e failed/hover.csv ] && [ ! -e failed/summary.json ] && ok "nothing written for a run that cannot start" \
  || fail "files written by a failed run: $(ls failed)"

# ---- values: one range for the command line and the configuration file
expect 2 "sim ugv --speed 1e308" -- "$OMMPC" sim ugv -s plane -p figure-eight --speed 1e308 -q
contains "--speed"
expect 2 "sim ugv --speed nan" -- "$OMMPC" sim ugv -s plane -p figure-eight --speed nan -q
expect 2 "sim ugv --speed -1" -- "$OMMPC" sim ugv -s plane -p figure-eight --speed -1 -q
expect 1 "sim ugv --speed 30 (in sim.speed's range, above mpc.speed_max)" -- \
  "$OMMPC" sim ugv -s plane -p figure-eight --speed 30 --plant ideal -q
contains "mpc.speed_max"
expect 0 "sim ugv --speed 4.5" -- \
  "$OMMPC" sim ugv -s plane -p figure-eight --speed 4.5 --plant ideal -q --out fast
expect 0 "its config.yaml reads back" -- \
  "$OMMPC" sim ugv -s plane -p figure-eight --plant ideal -q -c fast/config.yaml
expect 0 "a quadrotor config.yaml reads back" -- \
  "$OMMPC" sim quadrotor -t hover --plant ideal -q -c full/../weird/config.yaml
expect 2 "--seed -1" -- "$OMMPC" sim quadrotor -t hover -q --seed -1
contains "--seed"
expect 2 "--seed 2^64" -- "$OMMPC" sim quadrotor -t hover -q --seed 18446744073709551616
expect 0 "--seed 2^64 - 1" -- "$OMMPC" sim quadrotor -t hover --plant ideal -q --seed 18446744073709551615
expect 2 "--seeds 1,-2" -- "$OMMPC" study -t hover --controllers geometric --seeds 1,-2 -q
expect 2 "--waypoints without the min-snap trajectory" -- \
  "$OMMPC" sim quadrotor -t hover -q --waypoints "$SRC/examples/trajectories/waypoints.csv"
contains "min-snap"
expect 2 "identify --max-delay nan" -- "$OMMPC" identify weird/summary.json --max-delay nan
expect 2 "an unknown option" -- "$OMMPC" sim quadrotor -t hover --plnt ideal
expect 0 "--help" -- "$OMMPC" --help

# ---- a FIFO as the configuration: an error, not a hang
mkfifo fifo.yaml
TIMEOUT=20 expect 1 "--config FIFO" -- "$OMMPC" sim quadrotor -t hover -q -c fifo.yaml
contains "fifo.yaml"
TIMEOUT=20 expect 1 "identify on a FIFO" -- "$OMMPC" identify fifo.yaml
contains "fifo.yaml"

if [ "$failures" -ne 0 ]; then
  echo "$failures check(s) failed"
  exit 1
fi
echo "all hostile-input checks passed"
