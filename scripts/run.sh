#!/usr/bin/env bash
# Sets up cmaplan on a Debian 12 machine and runs one of its jobs.
#
#   scripts/run.sh demo    install (if needed), then run the main demo
#   scripts/run.sh test    install (if needed), then run the C++ (CTest) and Python (pytest) suites
#   scripts/run.sh setup   install only
#
# Installs missing Debian packages (with sudo when not root), creates .venv in the repository and
# installs cmaplan into it, building the C++ tests in build/release next to the module.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
job="${1:-setup}"
shift || true

debian_packages=(
  build-essential cmake python3-dev python3-venv
  libompl-dev libeigen3-dev libfcl-dev liborocos-kdl-dev liburdfdom-dev
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libgtest-dev libbenchmark-dev
)

install_debian_packages() {
  local missing=()
  for pkg in "${debian_packages[@]}"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "==> installing Debian packages: ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

install_python_package() {
  local python="${PYTHON:-python3}"
  if [ ! -x .venv/bin/python ]; then
    echo "==> creating .venv"
    "$python" -m venv .venv
  fi
  echo "==> installing cmaplan into .venv"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q \
    -Cbuild-dir=build/release -Ccmake.define.CMAPLAN_BUILD_TESTS=ON ".[test]"
}

install_debian_packages
install_python_package

case "$job" in
  setup) ;;
  demo) exec .venv/bin/cmaplan demo "$@" ;;
  test)
    echo "==> C++ tests (CTest)"
    ctest_status=0
    ctest --test-dir build/release --output-on-failure -j2 || ctest_status=$?
    echo "==> Python tests (pytest)"
    pytest_status=0
    .venv/bin/python -m pytest "$@" || pytest_status=$?
    exit $(( ctest_status != 0 || pytest_status != 0 ))
    ;;
  *) echo "usage: scripts/run.sh setup|demo|test" >&2; exit 2 ;;
esac
