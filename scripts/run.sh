#!/usr/bin/env bash
# Sets up cmaplan on a Debian 12 machine and runs one of its jobs.
#
#   scripts/run.sh demo    install (if needed), then run the main demo
#   scripts/run.sh test    install (if needed), then run the C++ (CTest) and Python (pytest) suites
#   scripts/run.sh setup   install only
#
# Installs missing Debian packages (with sudo when not root), creates .venv in the repository and
# installs cmaplan into it, building the C++ tests in build/release next to the module. A second run
# with the same sources and settings skips the installation (a fingerprint in .venv).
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
# Only the tests need these: headless Chromium opens the browser replay (tests/python/test_replay.py).
test_debian_packages=(chromium)

install_debian_packages() {
  local missing=()
  for pkg in "$@"; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "==> installing Debian packages: ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

# The test extra and the ray extra: the executor tests run on a local Ray cluster.
pip_args=(-Cbuild-dir=build/release -Ccmake.define.CMAPLAN_BUILD_TESTS=ON ".[test,ray]")
stamp_file=.venv/cmaplan-install.stamp

# A fingerprint of everything the installation is built from: the sources the package and the C++
# tests compile, the build settings and the Python that runs them. Equal fingerprints: nothing to do.
source_stamp() {
  {
    .venv/bin/python -c 'import sys; print(sys.version)'
    echo "${pip_args[*]}"
    find CMakeLists.txt pyproject.toml cmake cpp python urdf tests/cpp bench/cpp scripts/run.sh -type f \
      ! -path '*/__pycache__/*' ! -name '*.pyc' ! -name '_core*.so' -print0 2>/dev/null | sort -z | xargs -0 sha256sum
  } | sha256sum | cut -d' ' -f1
}

install_python_package() {
  local python="${PYTHON:-python3}"
  if [ ! -x .venv/bin/python ]; then
    echo "==> creating .venv"
    "$python" -m venv .venv
  fi
  local stamp
  stamp="$(source_stamp)"
  if [ -f "$stamp_file" ] && [ "$(cat "$stamp_file")" = "$stamp" ] && [ -x .venv/bin/cmaplan ] \
    && [ -f build/release/CTestTestfile.cmake ]; then
    echo "==> cmaplan in .venv is up to date (sources and settings unchanged since it was installed)"
    return 0
  fi
  echo "==> installing cmaplan into .venv"
  rm -f "$stamp_file"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q "${pip_args[@]}"
  echo "$stamp" > "$stamp_file"
}

if [ "$job" = test ]; then
  install_debian_packages "${debian_packages[@]}" "${test_debian_packages[@]}"
else
  install_debian_packages "${debian_packages[@]}"
fi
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
    # The Ray tests fail instead of skipping when Ray is missing: the ray extra is installed above.
    CMAPLAN_REQUIRE_RAY=1 .venv/bin/python -m pytest "$@" || pytest_status=$?
    exit $(( ctest_status != 0 || pytest_status != 0 ))
    ;;
  *) echo "usage: scripts/run.sh setup|demo|test" >&2; exit 2 ;;
esac
