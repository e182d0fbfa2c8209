#!/bin/sh
# Installs, from Debian packages, whatever ommpc needs that is missing. Idempotent:
# packages already present are left alone and nothing is downloaded when all are there.
# Run as root on Debian bookworm (or with sudo available).
set -eu
PKGS="build-essential cmake pkg-config libeigen3-dev googletest libgtest-dev libgmock-dev \
libbenchmark-dev libyaml-cpp-dev libcli11-dev python3-matplotlib python3-numpy clang \
libclang-rt-14-dev nlohmann-json3-dev libfuzzer-14-dev python3-dev pybind11-dev python3-pybind11 \
python3-pytest python3-setuptools python3-wheel python3-pip python3-yaml python3-distributed \
python3-tqdm chromium libhdf5-dev python3-h5py zsh"
# node and npm bundle the 3-D replay viewer (web/): Debian's nodejs and npm, unless a node with
# npm is installed already (NodeSource's nodejs ships npm and conflicts with Debian's npm).
if ! command -v node >/dev/null 2>&1; then PKGS="$PKGS nodejs"; fi
if ! command -v npm >/dev/null 2>&1; then PKGS="$PKGS npm"; fi
missing=""
for p in $PKGS; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done
if [ -z "$missing" ]; then
  echo "setup: all packages present"
else
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "setup: installing$missing"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  # shellcheck disable=SC2086
  $SUDO apt-get install -y -qq --no-install-recommends $missing
fi

# The npm packages of the replay viewer (three.js, esbuild; versions pinned by
# web/package-lock.json) into web/node_modules: only when missing or older than the lock file.
web="$(cd "$(dirname "$0")/.." && pwd)/web"
stamp="$web/node_modules/.package-lock.json"
if [ ! -f "$stamp" ] || [ -n "$(find "$web/package-lock.json" -newer "$stamp")" ]; then
  echo "setup: npm ci in web/ (three.js, esbuild)"
  (cd "$web" && npm ci --no-audit --no-fund)
else
  echo "setup: web/node_modules up to date"
fi
