#!/bin/bash
# shellcheck disable=SC2015  # ok never fails, so "A && ok || fail" is an if-then-else
# The command line's conventions (docs/cli.md, issue 18): usage on a bare `ommpc`, `ommpc help`,
# "did you mean", --version, defaults and examples in every --help wrapped to the terminal,
# usage errors exit 2, the completion scripts, the summary tables in 100 columns.
#   tests/cli/conventions.sh OMMPC
# Each check prints "ok: ..." or "FAIL: ..."; the script exits non-zero if any failed.
set -u
OMMPC=$(realpath "$1")
# shellcheck source=tests/cli/common.sh
source "$(dirname "$(realpath "$0")")/common.sh" conventions
export COLUMNS=100
# expect CODE DESCRIPTION -- COMMAND...: the exit code; stdout in $OUT, stderr in $ERR
expect() {
  local code=$1 what=$2
  shift 3
  timeout "${TIMEOUT:-300}" "$@" >"$WORK/stdout" 2>"$WORK/stderr"
  local rc=$?
  OUT=$(cat "$WORK/stdout")
  ERR=$(cat "$WORK/stderr")
  if [ "$rc" -eq "$code" ]; then ok "$what (exit $rc)"; else fail "$what: exit $rc, expected $code: $OUT $ERR"; fi
}
# has WHERE TEXT: the fixed string TEXT in $OUT (WHERE=out) or $ERR (WHERE=err)
has() {
  local text
  if [ "$1" = out ]; then text=$OUT; else text=$ERR; fi
  if printf '%s' "$text" | grep -qF -- "$2"; then ok "std$1 has '$2'"; else fail "std$1 lacks '$2': $text"; fi
}
# matches WHERE REGEX: an extended regex on one line of $OUT / $ERR
matches() {
  local text
  if [ "$1" = out ]; then text=$OUT; else text=$ERR; fi
  if printf '%s\n' "$text" | grep -qE -- "$2"; then ok "std$1 matches /$2/"; else fail "std$1 does not match /$2/: $text"; fi
}
# flat REGEX: an extended regex on $OUT with its line breaks and runs of spaces made one space
# (a help's descriptions are wrapped to the terminal)
flat() {
  if printf '%s' "$OUT" | tr -s ' \n' '  ' | grep -qE -- "$1"; then ok "help has /$1/"; else fail "help lacks /$1/: $OUT"; fi
}
# widest TEXT: the length of its longest line
widest() { printf '%s\n' "$1" | awk '{ if (length($0) > w) w = length($0) } END { print w + 0 }'; }

# ---- a bare ommpc, a command without its subcommand: the usage on stderr, exit 2
expect 2 "bare ommpc" -- "$OMMPC"
has err "Usage: ommpc [OPTIONS] [COMMAND]"
has err "Commands:"
matches err "^  sim +closed-loop simulations"
[ -z "$OUT" ] && ok "bare ommpc: nothing on stdout" || fail "bare ommpc wrote to stdout: $OUT"
expect 2 "ommpc sim" -- "$OMMPC" sim
has err "Usage: ommpc sim [OPTIONS] [COMMAND]"
matches err "^  quadrotor +fly trajectories"

# ---- ommpc help [COMMAND...]
expect 0 "ommpc help" -- "$OMMPC" help
has out "Usage: ommpc [OPTIONS] [COMMAND]"
has out "Exit codes:"
matches out "^  2  usage error"
expect 0 "ommpc help sim quadrotor" -- "$OMMPC" help sim quadrotor
has out "Usage: ommpc sim quadrotor [OPTIONS]"
has out "--plant ideal|realistic"
expect 0 "ommpc help compare" -- "$OMMPC" help compare
has out "Usage: ommpc compare [OPTIONS]"
expect 2 "ommpc help sim quadrotr" -- "$OMMPC" help sim quadrotr
has err "unknown command 'quadrotr'; did you mean 'quadrotor'?"
expect 2 "ommpc help sim quadrotor extra" -- "$OMMPC" help sim quadrotor extra
has err "'ommpc sim quadrotor' has no command 'extra'"

# ---- did you mean: commands and options (usage errors, exit 2), names (bad input, exit 1)
expect 2 "a misspelt command" -- "$OMMPC" sim quadrotr
has err "ommpc: error: unknown command 'quadrotr'; did you mean 'quadrotor'?"
has err "Run 'ommpc sim --help' for usage."
expect 2 "a misspelt top-level command" -- "$OMMPC" compar
has err "unknown command 'compar'; did you mean 'compare'?"
expect 2 "a misspelt option" -- "$OMMPC" sim quadrotor --plnt ideal
has err "ommpc: error: unknown option '--plnt'; did you mean '--plant'?"
has err "Run 'ommpc sim quadrotor --help' for usage."
expect 2 "a misspelt option with =" -- "$OMMPC" sim ugv -s hills -p s-curve --sped=2
has err "unknown option '--sped'; did you mean '--speed'?"
expect 2 "an unknown short option" -- "$OMMPC" sim quadrotor -x
has err "ommpc: error: unknown option '-x'"
if printf '%s' "$ERR" | grep -qF "did you mean"; then fail "a short option got a did-you-mean: $ERR"; else ok "no did-you-mean for a short option"; fi
expect 2 "an option far from every name" -- "$OMMPC" check --zzzzzz
has err "unknown option '--zzzzzz'"
if printf '%s' "$ERR" | grep -qF "did you mean"; then fail "a far option got a did-you-mean: $ERR"; else ok "no did-you-mean for a far option"; fi
expect 2 "a misspelt --plant" -- "$OMMPC" sim quadrotor -t hover --plant idael
has err "ommpc: error: --plant: 'idael' is not one of ideal, realistic; did you mean 'ideal'?"
expect 2 "a misspelt slung-load controller" -- "$OMMPC" sim slung-load --controllers ommpc-unawar
has err "did you mean 'ommpc-unaware'?"
expect 1 "a misspelt trajectory" -- "$OMMPC" sim quadrotor -t hovr -q
has err "unknown trajectory 'hovr'"
has err "did you mean 'hover'?"
expect 1 "a misspelt surface" -- "$OMMPC" sim ugv -s hils -p figure-eight -q
has err "unknown surface 'hils'"
has err "did you mean 'hills'?"
expect 1 "a misspelt path" -- "$OMMPC" sim ugv -s hills -p figure-eigth -q
has err "unknown path 'figure-eigth'"
has err "did you mean 'figure-eight'?"
expect 1 "a misspelt controller" -- "$OMMPC" compare --controllers geometrc -q --no-figures
has err "unknown controller 'geometrc'; did you mean 'geometric'?"

# ---- usage errors: exit 2, "ommpc: error:" and the hint
expect 2 "a value out of range" -- "$OMMPC" bench --qps -3
has err "ommpc: error: --qps"
has err "Run 'ommpc bench --help' for usage."
expect 2 "a missing required option" -- "$OMMPC" sim ugv -s hills
has err "ommpc: error: "
has err "--path"
expect 2 "a malformed number" -- "$OMMPC" check --samples many
has err "Run 'ommpc check --help' for usage."
expect 2 "an extra argument" -- "$OMMPC" check extra
has err "ommpc: error: "
expect 2 "an unknown shell" -- "$OMMPC" completion fish
has err "Run 'ommpc completion --help' for usage."
# found after parsing (options that do not go together) and malformed seeds: exit 2 and the hint
expect 2 "sim quadrotor without -t" -- "$OMMPC" sim quadrotor
has err "Run 'ommpc sim quadrotor --help' for usage."
expect 2 "--trials without --scenario recovery" -- "$OMMPC" sim quadrotor -t hover --trials 5
has err "Run 'ommpc sim quadrotor --help' for usage."
expect 2 "--replay with --scenario recovery" -- "$OMMPC" sim quadrotor --scenario recovery --replay
has err "ommpc: error: --replay"
for seed in abc -5 1.5; do
  expect 2 "--seed $seed" -- "$OMMPC" sim quadrotor -t hover --seed "$seed"
  has err "Run 'ommpc sim quadrotor --help' for usage."
done
expect 2 "--seeds 1,x" -- "$OMMPC" study --seeds 1,x
has err "Run 'ommpc study --help' for usage."
expect 2 "compare, a controller given twice" -- "$OMMPC" compare --controllers ommpc,ommpc -q --no-figures
has err "'ommpc' given twice"
expect 2 "study, a controller given twice" -- "$OMMPC" study --controllers geometric,geometric -q
has err "'geometric' given twice"

# ---- --version, -V
VERSION_RE='^ommpc [0-9]+\.[0-9]+\.[0-9]+ \(([0-9a-f]+(-dirty)?|unknown), [A-Za-z]+\)$'
for flag in --version -V; do
  expect 0 "ommpc $flag" -- "$OMMPC" $flag
  matches out "$VERSION_RE"
done

# ---- every command's help: defaults, examples, value names, wrapped to $COLUMNS
for cmd in "check" "bench" "sim" "sim quadrotor" "sim ugv" "sim pendulum" "sim slung-load" \
  "compare" "tune" "ablation" "study" "identify" "help" "completion"; do
  # shellcheck disable=SC2086
  expect 0 "ommpc $cmd --help" -- "$OMMPC" $cmd --help
  has out "Examples:"
  for width in 100 80; do
    # shellcheck disable=SC2086
    w=$(widest "$(COLUMNS=$width "$OMMPC" $cmd --help)")
    [ "$w" -le "$width" ] && ok "ommpc $cmd --help fits $width columns ($w)" \
      || fail "ommpc $cmd --help is $w columns wide at COLUMNS=$width"
  done
done
expect 0 "ommpc check --help" -- "$OMMPC" check --help
flat "--samples N random points per manifold .*\[default: 1000\]"
flat "--seed N random seed \[default: 1\]"
expect 0 "ommpc bench --help" -- "$OMMPC" bench --help
flat "--qps N QPs per qp-family case .*\[default: 2000\]"
expect 0 "ommpc sim quadrotor --help" -- "$OMMPC" sim quadrotor --help
matches out "^  -o,--out DIR "
matches out "^  -c,--config FILE "
matches out "^  -t,--trajectory NAME\|FILE"
flat "--trials N recovery: number of seeded trials .*\[default: 1000\]"
flat "--seed N random seed of the plant's noise \[default: the configuration's sim.seed\]"
flat "--plant ideal\|realistic plant model \[default: the configuration's sim.plant \(built in: realistic\)\]"
expect 0 "ommpc sim pendulum --help" -- "$OMMPC" sim pendulum --help
flat "\(built in: ideal\)"
expect 0 "ommpc sim ugv --help" -- "$OMMPC" sim ugv --help
flat "--speed M/S longitudinal speed .*\[default: the configuration's sim.speed\]"
expect 0 "ommpc identify --help" -- "$OMMPC" identify --help
flat "--max-delay S largest command delay searched, s .*\[default: 0.05\]"
w=$(widest "$(COLUMNS=300 "$OMMPC" sim quadrotor --help)")
[ "$w" -le 100 ] && ok "help is capped at 100 columns ($w)" || fail "help at COLUMNS=300 is $w wide"
w=$(widest "$(env -u COLUMNS "$OMMPC" sim quadrotor --help)")
[ "$w" -le 80 ] && [ "$w" -gt 70 ] && ok "help without a terminal or \$COLUMNS: 80 columns ($w)" \
  || fail "help without a terminal or \$COLUMNS is $w wide"
# the terminal's own width (TIOCGWINSZ) when $COLUMNS is not set: a pseudo-terminal of 64 columns
if command -v script >/dev/null; then
  w=$(widest "$(env -u COLUMNS script -qec "stty cols 64 rows 40; '$OMMPC' check --help" /dev/null | tr -d '\r')")
  [ "$w" -le 64 ] && [ "$w" -gt 54 ] && ok "help on a 64-column terminal: $w columns" \
    || fail "help on a 64-column terminal is $w wide"
else
  echo "skip: no script(1) for a pseudo-terminal"
fi

# ---- completion
expect 0 "completion bash" -- "$OMMPC" completion bash
printf '%s\n' "$OUT" >ommpc.bash
PATH="$(dirname "$OMMPC"):$PATH" bash -c 'source ./ommpc.bash && complete -p ommpc' >complete.txt 2>&1 \
  && ok "bash sources the completion script: $(cat complete.txt)" || fail "bash: $(cat complete.txt)"
# complete WORDS...: what _ommpc offers for the last word
complete_words() {
  bash -c 'source ./ommpc.bash; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _ommpc; echo "${COMPREPLY[*]}"' _ "$@"
}
[ "$(complete_words ommpc sim q)" = "quadrotor" ] && ok "bash: 'ommpc sim q' -> quadrotor" \
  || fail "bash: 'ommpc sim q' -> '$(complete_words ommpc sim q)'"
got=$(complete_words ommpc sim "")
[ "$got" = "quadrotor ugv pendulum slung-load --help -h" ] && ok "bash: 'ommpc sim ' -> $got" \
  || fail "bash: 'ommpc sim ' -> '$got'"
got=$(complete_words ommpc co)
[ "$got" = "compare completion" ] && ok "bash: 'ommpc co' -> $got" || fail "bash: 'ommpc co' -> '$got'"
got=$(complete_words ommpc sim quadrotor --plant "")
[ "$got" = "ideal realistic" ] && ok "bash: --plant -> $got" || fail "bash: --plant -> '$got'"
got=$(complete_words ommpc sim quadrotor -q -t helix)
[ "$got" = "helix-flips" ] && ok "bash: -t helix -> $got" || fail "bash: -t helix -> '$got'"
got=$(complete_words ommpc sim ugv --su)
[ "$got" = "--surface" ] && ok "bash: 'ommpc sim ugv --su' -> $got" || fail "bash: --su -> '$got'"
got=$(complete_words ommpc help "")
[ "$got" = "--help -h check bench sim compare tune ablation study identify help completion" ] \
  && ok "bash: 'ommpc help ' -> $got" || fail "bash: 'ommpc help ' -> '$got'"
got=$(complete_words ommpc help sim "")
[ "$got" = "quadrotor ugv pendulum slung-load" ] && ok "bash: 'ommpc help sim ' -> $got" \
  || fail "bash: 'ommpc help sim ' -> '$got'"
# a file name with spaces is one candidate (each candidate in [] here)
mkdir -p spaced && touch "spaced/my traj.csv" "spaced/my other.yaml"
complete_each() {
  bash -c 'source ./ommpc.bash; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _ommpc; printf "[%s]" "${COMPREPLY[@]}"' _ "$@"
}
got=$(complete_each ommpc sim quadrotor -t "spaced/my t")
[ "$got" = "[spaced/my traj.csv]" ] && ok "bash: a file name with spaces -> $got" \
  || fail "bash: a file name with spaces -> '$got'"
got=$(complete_each ommpc compare -c "spaced/my o")
[ "$got" = "[spaced/my other.yaml]" ] && ok "bash: --config, a name with spaces -> $got" \
  || fail "bash: --config, a name with spaces -> '$got'"
expect 0 "completion zsh" -- "$OMMPC" completion zsh
has out "#compdef ommpc"
has out "compdef _ommpc ommpc"
has out '"ommpc help") compadd -- --help -h check bench sim compare'
has out '"ommpc help sim") compadd -- quadrotor ugv pendulum slung-load'
if command -v zsh >/dev/null; then
  printf '%s\n' "$OUT" >_ommpc
  zsh -f -c 'autoload -U compinit && compinit -u -d ./zcompdump && source ./_ommpc && print -r -- ${_comps[ommpc]}' \
    >zsh.txt 2>&1
  [ "$(cat zsh.txt)" = "_ommpc" ] && ok "zsh sources the script and registers _ommpc" \
    || fail "zsh: $(cat zsh.txt)"
else
  echo "skip: zsh is not installed (the zsh script was checked for compdef only)"
fi

# ---- the summary tables: 100 columns by default, --wide for every column
expect 0 "sim quadrotor table" -- "$OMMPC" sim quadrotor -t hover,helix-flips --plant ideal -q
w=$(widest "$OUT")
[ "$w" -le 100 ] && ok "sim quadrotor table fits 100 columns ($w)" || fail "sim quadrotor table is $w wide: $OUT"
has out "pos_mean = pos_err_mean_m (m)"
if printf '%s' "$OUT" | grep -qE "roll|pitch|x_turn"; then fail "narrow table has the turned rotation: $OUT"; else ok "narrow table leaves out the turned rotation"; fi
expect 0 "sim quadrotor table --wide" -- "$OMMPC" sim quadrotor -t hover,helix-flips --plant ideal -q --wide
wide=$(widest "$OUT")
[ "$wide" -gt "$w" ] && ok "--wide is wider ($wide > $w)" || fail "--wide is not wider ($wide <= $w)"
has out "x_turn = roll_turn_deg (deg)"
has out "y_turn = pitch_turn_deg (deg)"
has out "pos_rms"
# a trajectory file named with an escape sequence and a newline: '?' in the table (no ESC byte
# reaches the terminal, one line per row), the full name in the JSON; a long name is cut with "~"
bad=$'bad\x1b[31mRED\nline.csv'
long=a-really-long-trajectory-file-name-for-the-table.csv
printf 't,x,y,z,yaw\n0,0,0,1,0\n0.5,1,0,1,0\n1,2,0,1,0\n' >"$bad" # ends in motion: a warning
cp "$bad" "$long"
expect 0 "sim quadrotor table, hostile names" -- "$OMMPC" sim quadrotor -t "$bad,$long" --plant ideal -q
if printf '%s' "$OUT" | grep -q $'\x1b'; then fail "the table has an ESC byte: $(printf '%s' "$OUT" | cat -v)"; else ok "no ESC byte in the table"; fi
has out 'bad?[31mRED?line.csv'
has out 'a-really-long-trajector~ '
printf '%s\n' "$OUT" | grep 'RED' | grep -q ' ideal ' && ok "one line per row" \
  || fail "rows split: $(printf '%s' "$OUT" | cat -v)"
w=$(widest "$OUT")
[ "$w" -le 100 ] && ok "hostile names: the table fits 100 columns ($w)" || fail "hostile names: $w wide: $OUT"
has err 'bad?[31mRED?line.csv ends in motion'
if printf '%s' "$ERR" | grep -q $'\x1b'; then fail "the warnings have an ESC byte"; else ok "no ESC byte in the warnings"; fi
expect 0 "sim quadrotor --json, hostile names" -- "$OMMPC" sim quadrotor -t "$bad,$long" --plant ideal -q --json
has out '"trajectory": "bad\u001b[31mRED\nline.csv"'
has out "\"trajectory\": \"$long\""
expect 0 "sim ugv table" -- "$OMMPC" sim ugv -s hills -p figure-eight --plant ideal -q
w=$(widest "$OUT")
[ "$w" -le 100 ] && ok "sim ugv table fits 100 columns ($w)" || fail "sim ugv table is $w wide: $OUT"
has out "yaw_mean = yaw_err_mean_deg (deg)"
expect 0 "sim pendulum table" -- "$OMMPC" sim pendulum -q
w=$(widest "$OUT")
[ "$w" -le 100 ] && ok "sim pendulum table fits 100 columns ($w)" || fail "sim pendulum table is $w wide: $OUT"
expect 0 "sim slung-load table" -- "$OMMPC" sim slung-load -t transfer -q
w=$(widest "$OUT")
[ "$w" -le 100 ] && ok "sim slung-load table fits 100 columns ($w)" || fail "sim slung-load table is $w wide: $OUT"
expect 0 "compare table" -- "$OMMPC" compare -t hover,vertical-circle-flips \
  --controllers ommpc-reference,geometric -q --no-figures --out cmp
w=$(widest "$OUT")
[ "$w" -le 100 ] && ok "compare table fits 100 columns ($w)" || fail "compare table is $w wide: $OUT"
expect 0 "study table" -- "$OMMPC" study -t hover --seeds 1 -q
w=$(widest "$OUT")
[ "$w" -le 100 ] && ok "study table fits 100 columns ($w)" || fail "study table is $w wide: $OUT"
expect 0 "study table --wide" -- "$OMMPC" study -t hover --seeds 1 -q --wide
has out "| trajectory |"

if [ "$failures" -eq 0 ]; then
  echo "all CLI convention checks passed"
else
  echo "$failures CLI convention check(s) failed"
  exit 1
fi
