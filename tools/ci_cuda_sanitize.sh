#!/usr/bin/env bash
# On the GPU machine: builds the CUDA-using test binaries (fitness, optim parity, resident
# engine, and the fault-injection binaries) and runs their CUDA tests under compute-sanitizer
# memcheck (with leak checking) and racecheck. Fails on any sanitizer error or test failure.
#   bash tools/ci_cuda_sanitize.sh [BUILD_DIR=/tmp/evorec-cuda-san]
# Needs nvcc and compute-sanitizer (/usr/local/cuda/bin); EVOREC_THIRD_PARTY_DIR=.carry when
# Debian's header packages are absent. Not yet run on a GPU (the session's device time was spent).
set -uo pipefail
export PATH=/usr/local/cuda/bin:$PATH
ROOT=$PWD
B=${1:-/tmp/evorec-cuda-san}
THIRD=${EVOREC_THIRD_PARTY_DIR:-$ROOT/.carry}
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader || exit 69
command -v compute-sanitizer >/dev/null || { echo "compute-sanitizer not found" >&2; exit 69; }
cmake -S . -B "$B" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEVOREC_THIRD_PARTY_DIR="$THIRD" \
  -DEVOREC_PCL=OFF -DEVOREC_OPENCL=OFF -DEVOREC_CUDA=ON \
  ${EVOREC_SKIP_LAYERS:+-DEVOREC_SKIP_LAYERS="$EVOREC_SKIP_LAYERS"} >"$B.configure.log" 2>&1 \
  || { tail -30 "$B.configure.log"; exit 1; }
targets=()
for t in test_fitness test_fitness_fault_build test_fitness_fault_batch test_optim_cuda test_resident; do
  ninja -C "$B" -t targets all 2>/dev/null | grep -q "^$t:" && targets+=("$t")
done
cmake --build "$B" -j"$(nproc)" --target "${targets[@]}" 2>&1 | grep -E "error|FAILED" ; test "${PIPESTATUS[0]}" -eq 0 || exit 1
status=0
for t in "${targets[@]}"; do
  bin=$(find "$B/tests" -name "$t" -type f -perm -u+x | head -1)
  filter='*cuda*:*Cuda*:*CUDA*'
  [ "$t" = test_optim_cuda ] && filter='*'
  for tool in memcheck racecheck; do
    extra=()
    [ "$tool" = memcheck ] && extra=(--leak-check full)
    log="$B/$t.$tool.log"
    start=$(date +%s)
    compute-sanitizer --tool "$tool" "${extra[@]}" --error-exitcode 99 --print-limit 20 \
      "$bin" --gtest_filter="$filter" >"$log" 2>&1
    rc=$?
    errors=$(grep -Eo "ERROR SUMMARY: [0-9]+ error" "$log" | tail -1)
    tests=$(grep -E "^\[  PASSED  \]|^\[  FAILED  \].*tests?, listed|^\[  SKIPPED \] [0-9]" "$log" | tr '\n' ' ')
    printf '%-26s %-9s rc=%-3s %-24s %s (%ss)\n' "$t" "$tool" "$rc" "${errors:-no summary}" "$tests" "$(( $(date +%s) - start ))"
    if [ $rc -ne 0 ]; then status=1; grep -E "=========|FAILED|Failure" "$log" | head -30; fi
  done
done
exit $status
