#!/bin/bash
# Builds and runs the device-loop targets on the GPU machine (device tool), from a snapshot of
# committed sources in .res-snap (others' work in progress cannot break it; make it with
#   rm -rf .res-snap && mkdir .res-snap && git archive HEAD <paths> | tar -x -C .res-snap):
# test_resident, compute-sanitizer memcheck and racecheck on its CUDA tests, the resident table.
# Usage (repo root, carry .carry and .res-snap): bash tools/bench/device_run_resident.sh [bench args...]
set -o pipefail
export PATH=/usr/local/cuda/bin:$PATH
ROOT=$PWD
S=$ROOT/.res-snap
B=/tmp/evorec-res-build
OUT=${OUT:-/tmp/evorec-res-out}
mkdir -p $OUT
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm,memory.used --format=csv
cmake -S $S -B $B -G Ninja -DCMAKE_BUILD_TYPE=Release -DEVOREC_THIRD_PARTY_DIR=$ROOT/.carry -DEVOREC_PCL=OFF \
  -DEVOREC_OPENCL=OFF -DEVOREC_CUDA=ON > $OUT/configure.log 2>&1 || { tail -30 $OUT/configure.log; exit 1; }
cmake --build $B -j16 --target test_resident evorec-bench > $OUT/build.log 2>&1 || { grep -E "error|FAILED" -A5 $OUT/build.log | head -60; exit 1; }
grep -E "warning" $OUT/build.log | head -10
echo "== test_resident"
timeout 60 $B/tests/resident/test_resident 2>&1 | tee $OUT/test.log | grep -vE "^\[ +(RUN|OK) +\]|Skipped|^no device|SKIPPED"
echo "test rc ${PIPESTATUS[0]}"
echo "== memcheck"
timeout 90 compute-sanitizer --tool memcheck --error-exitcode 9 $B/tests/resident/test_resident \
  --gtest_filter='*cuda:-*Recognizes*:*Texture*' > $OUT/memcheck.log 2>&1
echo "memcheck rc $?"; grep -E "ERROR SUMMARY|PASSED|FAILED" $OUT/memcheck.log | head -5
echo "== racecheck"
timeout 60 compute-sanitizer --tool racecheck --error-exitcode 9 $B/tests/resident/test_resident \
  --gtest_filter='*Initial*cuda:*LaunchShapes*cuda' > $OUT/racecheck.log 2>&1
echo "racecheck rc $?"; grep -E "RACECHECK SUMMARY|ERROR SUMMARY|PASSED|FAILED" $OUT/racecheck.log | head -5
echo "== bench"
timeout 120 $B/tools/bench/evorec-bench resident "$@" 2>&1 | tee $OUT/bench.md
if [ -n "$EVOREC_NCU" ]; then
  echo "== ncu (per-kernel durations, paper workload)"
  for k in 'evorec_search_fused$' 'evorec_search_(eval|step)$' 'evorec_search_fused_tex$'; do
    timeout 90 ncu --clock-control none --metrics gpu__time_duration.sum -k "regex:$k" --launch-skip 20 --launch-count 4 \
      $B/tools/bench/evorec-bench resident --reps 1 --no-ceilings --host-backends none 2>&1 | grep -E "evorec_search|gpu__time_duration" | head -8
  done
fi
