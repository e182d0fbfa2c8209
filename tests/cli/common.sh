# shellcheck shell=bash
# Shared by the shell tests of tests/cli (hostile.sh, conventions.sh); sourced after `set -u`:
#   source common.sh NAME
# makes and enters a scratch directory $WORK (/tmp/ommpc-NAME.XXXXXX, removed at exit) and
# defines ok and fail, which print "ok: ..." / "FAIL: ..." and count the failures in $failures.
WORK=$(mktemp -d "/tmp/ommpc-$1.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
cd "$WORK" || exit 1
failures=0
ok() { echo "ok: $*"; }
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}
