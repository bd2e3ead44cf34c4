#!/usr/bin/env bash
# sievebench set-up and entry point for a fresh Debian 12 machine (run as root, or with sudo).
#   ./bootstrap.sh main   install missing packages, build (RelWithDebInfo), run the embedded demo
#   ./bootstrap.sh test   install missing packages, build, run the whole test suite with ctest
#   ./bootstrap.sh build  install missing packages and build only
# Environment: BUILD_DIR (default ./build), JOBS (default: number of cores), CTEST_ARGS (extra ctest args).
set -euo pipefail
cd "$(dirname "$0")"
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}

PACKAGES=(cmake g++ make git pkg-config libeigen3-dev libsqlite3-dev sqlite3 nlohmann-json3-dev
          libceres-dev libgtest-dev libgmock-dev libcli11-dev libssl-dev gnuplot-nox
          slurm-wlm munge)

install_packages() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "bootstrap: installing ${missing[*]}" >&2
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo=sudo
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}

build() {
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

case "${1:-}" in
  main)
    install_packages; build
    "$BUILD_DIR/cli/sievebench" demo
    ;;
  test)
    install_packages; build
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" ${CTEST_ARGS:-}
    ;;
  build)
    install_packages; build
    ;;
  *)
    echo "usage: ./bootstrap.sh main|test|build" >&2
    exit 2
    ;;
esac
