#!/usr/bin/env bash
# libFuzzer campaign for the parsers and loaders (fuzz/README.md).
#
#   scripts/fuzz.sh TARGET SECONDS [libFuzzer options…]   build fuzz_TARGET and fuzz it
#   scripts/fuzz.sh --replay                              build all, replay corpora + regressions
#   scripts/fuzz.sh --list                                the targets
#
# Builds in build-fuzz/ with clang (CXX overrides) and -DOMMPC_FUZZ=ON. A campaign works on a
# copy of the seeds in build-fuzz/corpus/TARGET (the repository's fuzz/corpus stays small) and
# writes crashes to build-fuzz/artifacts/TARGET/; add a finding's input to
# fuzz/regressions/TARGET/ once it is fixed. The replay runs every file once (libFuzzer runs
# files given as arguments once each) and fails on any crash, sanitizer report or hang.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${OMMPC_FUZZ_BUILD:-$ROOT/build-fuzz}"
TARGETS=(trajectory_csv waypoint_csv path_csv quadrotor_yaml ugv_yaml pgm grid_csv ply xyz cli)
OPTS=(-max_len=4096 -timeout=10 -rss_limit_mb=2048)

configure() {
  if [[ ! -f "$BUILD/CMakeCache.txt" ]]; then
    cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
      -DCMAKE_CXX_COMPILER="${CXX:-clang++}" -DOMMPC_FUZZ=ON -DOMMPC_BUILD_TESTS=OFF \
      -DOMMPC_BUILD_BENCH=OFF -DOMMPC_BUILD_APPS=OFF >/dev/null
  fi
}
build() { configure; cmake --build "$BUILD" -j"${JOBS:-2}" --target "$@"; }

replay_one() {  # BINARY TARGET
  local bin="$1" t="$2" files=()
  for d in "$ROOT/fuzz/corpus/$t" "$ROOT/fuzz/regressions/$t"; do
    [[ -d "$d" ]] && while IFS= read -r -d '' f; do files+=("$f"); done \
      < <(find "$d" -type f ! -name '.*' -print0 | sort -z)
  done
  if [[ ${#files[@]} -eq 0 ]]; then echo "$t: no inputs"; return 1; fi
  (cd "${TMPDIR:-/tmp}" && "$bin" "${OPTS[@]}" "${files[@]}" >"$BUILD/replay_$t.log" 2>&1) || {
    tail -n 40 "$BUILD/replay_$t.log"; echo "$t: FAILED (log: $BUILD/replay_$t.log)"; return 1; }
  echo "$t: ${#files[@]} inputs replayed, no findings"
}

case "${1:-}" in
  --list) printf '%s\n' "${TARGETS[@]}" ;;
  --replay)
    build "${TARGETS[@]/#/fuzz_}"
    status=0
    for t in "${TARGETS[@]}"; do replay_one "$BUILD/fuzz/fuzz_$t" "$t" || status=1; done
    exit $status ;;
  --replay-one) mkdir -p "$BUILD"; replay_one "$2" "$3" ;;
  ""|-h|--help) sed -n '2,13p' "$0"; exit 2 ;;
  *)
    t="$1"; secs="${2:?usage: fuzz.sh TARGET SECONDS}"; shift 2
    [[ " ${TARGETS[*]} " == *" $t "* ]] || { echo "unknown target '$t' (--list)"; exit 2; }
    build "fuzz_$t"
    mkdir -p "$BUILD/corpus/$t" "$BUILD/artifacts/$t"
    cp -n "$ROOT/fuzz/corpus/$t"/* "$BUILD/corpus/$t/" 2>/dev/null || true
    dict=(); [[ -f "$ROOT/fuzz/dict/$t.dict" ]] && dict=(-dict="$ROOT/fuzz/dict/$t.dict")
    cd "${TMPDIR:-/tmp}"
    exec "$BUILD/fuzz/fuzz_$t" "${OPTS[@]}" -max_total_time="$secs" -print_final_stats=1 \
      -artifact_prefix="$BUILD/artifacts/$t/" "${dict[@]}" "$@" "$BUILD/corpus/$t" ;;
esac
