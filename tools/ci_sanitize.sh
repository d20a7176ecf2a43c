#!/usr/bin/env bash
# Builds evorec with AddressSanitizer + UBSan (EVOREC_SANITIZE=ON; CUDA and PCL off, OpenCL on
# through PoCL) in its own build folder and runs the ctest suite there.
#   tools/ci_sanitize.sh [CTEST_ARGS...]      e.g. tools/ci_sanitize.sh -L sanitize
# Env: BUILD (default build-asan), JOBS (default: nproc), EVOREC_SKIP_LAYERS (passed through).
# Leaks: LeakSanitizer stays on; PoCL/LLVM's own compiler state is suppressed by
# tools/sanitize/lsan.supp (leaks with an evorec frame are still reported). POCL_CACHE_DIR
# points at a fresh folder so kernels are really built (and checked) in this run.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD=${BUILD:-build-asan}
JOBS=${JOBS:-$(nproc)}
start=$(date +%s)

mkdir -p "$BUILD"
# Build time: -g1 (line tables, all that ASan/UBSan reports symbolize) instead of RelWithDebInfo's
# -g, whose variable tracking was about a third of each compile; the test code (not the code under
# test) at -O1; each test binary one unity translation unit; nothing that no test runs here
# (evorec-soak, evorec-bench's throughput tables).
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEVOREC_SANITIZE=ON \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  -DEVOREC_UNITY_TESTS=ON -DEVOREC_TEST_COMPILE_OPTIONS=-O1 -DEVOREC_PCL=OFF -DEVOREC_CUDA=OFF -DEVOREC_OPENCL=ON \
  ${EVOREC_SKIP_LAYERS:+-DEVOREC_SKIP_LAYERS="$EVOREC_SKIP_LAYERS"} >"$BUILD/configure.log" 2>&1 \
  || { cat "$BUILD/configure.log"; exit 1; }
cmake --build "$BUILD" -j"$JOBS"
built=$(date +%s)

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}
# use_tls=0: LeakSanitizer's tracer crashed ("Tracer caught signal 11") reading the TLS of PoCL's
# threads in a process that exits right after building an OpenCL backend; without TLS as roots
# the check is, if anything, stricter (a block only a thread-local points to counts as leaked).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$ROOT/tools/sanitize/lsan.supp:use_tls=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
POCL_CACHE_DIR=$(mktemp -d)
export POCL_CACHE_DIR
trap 'rm -rf "$POCL_CACHE_DIR"' EXIT

rc=0
ctest --test-dir "$BUILD" --output-on-failure -j"$JOBS" --timeout 1800 "$@" || rc=$?
end=$(date +%s)
echo "ci_sanitize: build $((built - start)) s, tests $((end - built)) s, exit $rc"
exit $rc
