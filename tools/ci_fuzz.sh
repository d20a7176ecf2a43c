#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang, ASan+UBSan, libraries instrumented for
# coverage) in their own build folder and runs each for a bounded time from the seed corpus in
# tests/fuzz/corpus/<target>/. Fails on any finding (crash, sanitizer report, leak, OOM,
# timeout); the reproducer is left in $BUILD/artifacts/.
#   tools/ci_fuzz.sh [SECONDS_PER_TARGET=60] [TARGET...]
# Env: BUILD (default build-fuzz), CXX/CC (default clang++-14/clang-14 when present), JOBS (2).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-60}
[ "$SECONDS_PER_TARGET" -ge 1 ] 2>/dev/null || { echo "seconds per target must be >= 1" >&2; exit 64; }
shift || true
BUILD=${BUILD:-build-fuzz}
JOBS=${JOBS:-2}
CXX=${CXX:-$(command -v clang++-14 || command -v clang++)}
CC=${CC:-$(command -v clang-14 || command -v clang)}
SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"

mkdir -p "$BUILD"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_C_COMPILER="$CC" \
  -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_C_FLAGS="$SAN" \
  -DEVOREC_FUZZ=ON -DEVOREC_CUDA=OFF -DEVOREC_PCL=OFF -DEVOREC_OPENCL=OFF \
  ${EVOREC_SKIP_LAYERS:+-DEVOREC_SKIP_LAYERS="$EVOREC_SKIP_LAYERS"} >"$BUILD/configure.log" 2>&1 \
  || { cat "$BUILD/configure.log"; exit 1; }
cmake --build "$BUILD" -j"$JOBS" --target evorec_fuzz_all

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$BUILD"/tests/fuzz/fuzz_*; do [ -x "$f" ] && targets+=("$(basename "$f")"); done
fi
mkdir -p "$BUILD/artifacts" "$BUILD/corpus"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
# Each target is one libFuzzer process: run $JOBS of them at a time (the machine's cores), each for
# the full SECONDS_PER_TARGET, then print the table in target order.
fuzz_one() {
  local t=$1 work="$BUILD/corpus/$1" log="$BUILD/artifacts/$1.log" seeds="tests/fuzz/corpus/$1"
  mkdir -p "$work"
  [ -d "$seeds" ] || { echo "missing seed corpus $seeds" >"$log"; echo missing >"$log.result"; return; }
  if "$BUILD/tests/fuzz/$t" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$BUILD/artifacts/$t-" "$work" "$seeds" >"$log" 2>&1; then
    echo ok >"$log.result"
  else
    echo "FINDING (see $log)" >"$log.result"
  fi
}
running=0
for t in "${targets[@]}"; do
  fuzz_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then wait -n || true; running=$((running - 1)); fi
done
wait
status=0
printf '%-20s %10s %10s %8s %s\n' target execs exec/s corpus result
for t in "${targets[@]}"; do
  log="$BUILD/artifacts/$t.log"
  result=$(cat "$log.result" 2>/dev/null || echo "no result")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  printf '%-20s %10s %10s %8s %s\n' "$t" "${execs:-?}" "${rate:-?}" "$(ls "$BUILD/corpus/$t" | wc -l)" "$result"
  [ "$result" = ok ] || { status=1; tail -40 "$log"; }
done
exit $status
