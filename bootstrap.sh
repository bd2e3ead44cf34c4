#!/usr/bin/env bash
# sievebench set-up and entry point for a fresh Debian 12 machine (run as root, or with sudo).
#   ./bootstrap.sh main   install the main packages, build the `sievebench` binary only (Release: -O3,
#                         no debug information, no tests), run the embedded demo
#   ./bootstrap.sh test   install the main and test packages, build everything, run the whole test suite
#   ./bootstrap.sh build  install the main and test packages and build everything
# Environment: BUILD_DIR (default ./build), JOBS (default: number of cores), CTEST_ARGS (extra ctest args).
set -euo pipefail
cd "$(dirname "$0")"
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}

# What the binary, its charts and the README examples need (sqlite3: the README's SQL example).
MAIN_PACKAGES=(cmake g++ make git pkg-config libeigen3-dev libsqlite3-dev sqlite3 nlohmann-json3-dev
               libceres-dev libcli11-dev libssl-dev gnuplot-nox)
# What the test suite adds: GoogleTest, a local Slurm for the slurm-labelled tests, a headless browser
# for the HTML report test.
TEST_PACKAGES=(libgtest-dev libgmock-dev slurm-wlm munge chromium)

install_packages() {
  local missing=()
  for p in "$@"; do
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

# build [TARGET]: configure and build TARGET or everything, the libraries and the binary as unity
# translation units (CMakeLists.txt, sievebench_build_speed; precompiled headers cost more than they
# save on top of them: BENCHMARKS.md, "Fresh machine").
# The binary alone (main) is a Release build: the same -O3 code as RelWithDebInfo without debug
# information, in about half the compile time; everything (test, build) is RelWithDebInfo with tests.
build() {
  local tests=ON type=RelWithDebInfo
  [ -z "${1:-}" ] || { tests=OFF; type=Release; }
  cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=$type -DSIEVEBENCH_BUILD_TESTS=$tests -DSIEVEBENCH_UNITY=ON >/dev/null
  cmake --build "$BUILD_DIR" -j "$JOBS" ${1:+--target "$1"}
}

case "${1:-}" in
  main)
    install_packages "${MAIN_PACKAGES[@]}"; build sievebench
    "$BUILD_DIR/cli/sievebench" demo
    ;;
  test)
    install_packages "${MAIN_PACKAGES[@]}" "${TEST_PACKAGES[@]}"; build
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" ${CTEST_ARGS:-}
    ;;
  build)
    install_packages "${MAIN_PACKAGES[@]}" "${TEST_PACKAGES[@]}"; build
    ;;
  *)
    echo "usage: ./bootstrap.sh main|test|build" >&2
    exit 2
    ;;
esac
