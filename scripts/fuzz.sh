#!/usr/bin/env bash
# Builds the libFuzzer targets of bench/fuzz with clang, ASan and UBSan in build/fuzz and runs each
# for a bounded time, starting from the committed seeds in bench/fuzz/corpus/<target>. The corpus
# the fuzzer grows stays in build/fuzz/corpus/<target>; inputs that fail land in build/fuzz/findings.
#
#   scripts/fuzz.sh              every target for 60 s
#   scripts/fuzz.sh 300 urdf     one target for 300 s
#
# Needs clang and libFuzzer (Debian 12: apt-get install clang-14 libclang-rt-14-dev).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo"
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(urdf demonstration)
build=build/fuzz

clangxx="$(command -v clang++-14 || command -v clang++ || true)"
if [ -z "$clangxx" ]; then
  echo "fuzz.sh: clang++ not found; install clang-14 and libclang-rt-14-dev" >&2
  exit 2
fi
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER="$clangxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAPLAN_BUILD_FUZZ=ON \
  -DCMAPLAN_BUILD_TESTS=OFF -DCMAPLAN_BUILD_PYTHON=OFF -DCMAPLAN_BUILD_BENCH=OFF > /dev/null
cmake --build "$build" -j"${JOBS:-1}" --target "${targets[@]/#/fuzz_}"

export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$repo/tests/sanitizers/ubsan.supp"
export LSAN_OPTIONS="suppressions=$repo/tests/sanitizers/lsan.supp"
status=0
for target in "${targets[@]}"; do
  mkdir -p "$build/corpus/$target" "$build/findings"
  echo "==> fuzz_$target for $seconds s"
  # -rss_limit_mb and -timeout turn runaway allocations and hangs into findings.
  log="$build/fuzz_$target.log"
  rc=0
  "$build/fuzz_$target" "$build/corpus/$target" "bench/fuzz/corpus/$target" -max_total_time="$seconds" \
    -dict="bench/fuzz/$target.dict" -max_len=65536 -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 \
    -print_final_stats=1 \
    -artifact_prefix="$build/findings/$target-" > "$log" 2>&1 || rc=$?
  grep -v -E '^#[0-9]+.*(NEW|REDUCE|pulse)|NEW_FUNC' "$log" | tail -n 60
  [ "$rc" -eq 0 ] || { echo "==> fuzz_$target: finding (exit $rc), log $log"; status=1; }
done
exit $status
