#!/usr/bin/env bash
# Builds the core and the C++ tests with AddressSanitizer and UBSan (gcc) in build/sanitize and runs
# them with CTest. Any report fails its test: UBSan halts on the first error, ASan on any memory error
# or leak. Third-party reports that are not ours to fix are suppressed in tests/sanitizers/ (each with
# its reason).
#
#   scripts/sanitize.sh            configure, build (JOBS=1 parallel jobs by default) and test
#   scripts/sanitize.sh -R Ik      extra arguments go to ctest
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
build=build/sanitize
jobs="${JOBS:-1}"

# The build runs the test binary to list its tests: it needs the same options as the tests.
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$repo/tests/sanitizers/ubsan.supp"
export LSAN_OPTIONS="suppressions=$repo/tests/sanitizers/lsan.supp"

start=$(date +%s)
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAPLAN_SANITIZE=ON -DCMAPLAN_BUILD_TESTS=ON \
  -DCMAPLAN_BUILD_PYTHON=OFF -DCMAPLAN_BUILD_BENCH=OFF > /dev/null
cmake --build "$build" -j"$jobs"
built=$(date +%s)
status=0
ctest --test-dir "$build" --output-on-failure -j"$jobs" "$@" || status=$?
echo "==> sanitizers: build $((built - start)) s, tests $(($(date +%s) - built)) s, ctest exit $status"
exit $status
