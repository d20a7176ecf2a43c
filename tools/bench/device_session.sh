#!/bin/bash
# One GPU-machine session (device tool) over a snapshot of the tree in $SNAP (default .snap; make
# it with `git ls-files -co --exclude-standard | tar -cT - | tar -x -C .snap`, then carry .snap and
# .carry): a CUDA build without PCL/OpenCL, then the steps named in $STEPS:
#   test      ctest of the whole build (CUDA tests run here, not in CI)
#   unit      only test_fitness, test_resident and test_optim_cuda
#   sanitize  compute-sanitizer memcheck (+leaks) and racecheck on the CUDA tests
#   fitness   evorec-bench fitness ($FITNESS_ARGS; default CUDA) and EVOREC_FIELD_QPT variants in $FIELD_QPT_VARIANTS
#   resident  evorec-bench resident (host loop vs device loop, ceilings)
#   recognize evorec-bench recognize ($RECOGNIZE_ARGS)
#   detect    tests/detect/detect_experiment on cuda ($DETECT_SCENES scenes, and 3 of ~50k points)
#   experiments evorec-experiments fig3,fig4,fig5 for the evolutionary methods ($EXPERIMENT_RUNS runs)
#   timing    evorec-experiments --only timing (the paper's §5.2 row with the GPU)
# Logs and tables go to $LOGS, packed into $OUT/logs.tar.gz at the end (the device tool returns
# at most 8 files). Usage: STEPS="test fitness" bash tools/bench/device_session.sh
set -o pipefail
export PATH=/usr/local/cuda/bin:$PATH
ROOT=$PWD
S=${SNAP:-$ROOT/.snap}
B=/tmp/evorec-build
OUT=${OUT:-/tmp/evorec-out}
LOGS=/tmp/evorec-logs
STEPS=${STEPS:-test sanitize fitness resident}
mkdir -p "$OUT" $LOGS
trap 'tar -czf "$OUT/logs.tar.gz" -C $LOGS .' EXIT
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm,memory.used --format=csv | tee "$LOGS/gpu.txt"
configure() {  # build dir, extra flags
  cmake -S "$S" -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=Release -DEVOREC_THIRD_PARTY_DIR="$ROOT/.carry" -DEVOREC_PCL=OFF \
    -DEVOREC_OPENCL=OFF -DEVOREC_CUDA=ON "${@:2}" > "$1.configure.log" 2>&1 || { tail -30 "$1.configure.log"; exit 1; }
}
start=$(date +%s)
configure $B
cmake --build $B -j16 > "$LOGS/build.log" 2>&1 || { grep -E "error|FAILED" -A5 "$LOGS/build.log" | head -60; exit 1; }
grep -E "warning" "$LOGS/build.log" | sort -u | head -10
echo "== built in $(( $(date +%s) - start )) s"
has() { [[ " $STEPS " == *" $1 "* ]]; }
if has unit; then  # only the CUDA-carrying unit tests
  for t in test_fitness test_resident test_optim_cuda; do
    bin=$(find $B/tests -name $t -type f -perm -u+x | head -1)
    [ -n "$bin" ] || continue
    timeout 180 "$bin" > "$LOGS/unit-$t.log" 2>&1
    echo "$t rc $?: $(grep -E "^\[  (PASSED|FAILED) +\]|^\[  SKIPPED \] [0-9]" "$LOGS/unit-$t.log" | tr '\n' ' ')"
    grep -E "^\[  FAILED  \] [A-Z]|Failure" "$LOGS/unit-$t.log" | head -5
  done
fi
if has test; then
  (cd $B && timeout 300 ctest -j12 --timeout 240 -E "experiments_quick|soak" > "$LOGS/ctest.log" 2>&1)
  echo "ctest rc $?"; grep -E "tests passed|tests failed|Failed|\*\*\*|Timeout" "$LOGS/ctest.log" | head -20
  grep -h -E "^\[  (PASSED|SKIPPED|FAILED) " $B/Testing/Temporary/LastTest.log 2>/dev/null | sort | uniq -c | head
fi
if has sanitize; then
  for t in test_fitness test_resident test_optim_cuda; do
    bin=$(find $B/tests -name $t -type f -perm -u+x | head -1)
    [ -n "$bin" ] || continue
    filter='*cuda*:*Cuda*:*CUDA*'
    [ $t = test_optim_cuda ] && filter='*'
    [ $t = test_resident ] && filter='*cuda*:-*Recognizes*'
    for tool in memcheck racecheck; do
      extra=()
      [ $tool = memcheck ] && extra=(--leak-check full)
      s0=$(date +%s)
      timeout 120 compute-sanitizer --tool $tool "${extra[@]}" --error-exitcode 99 --print-limit 20 "$bin" \
        --gtest_filter="$filter" > "$LOGS/san-$t-$tool.log" 2>&1
      rc=$?
      printf '%-26s %-9s rc=%-3s %s | %s (%ss)\n' $t $tool $rc \
        "$(grep -Eo "(ERROR|RACECHECK) SUMMARY: [0-9]+ [a-z]+" "$LOGS/san-$t-$tool.log" | tail -1)" \
        "$(grep -E "^\[  PASSED  \]|^\[  FAILED  \] [0-9]" "$LOGS/san-$t-$tool.log" | tr '\n' ' ')" $(( $(date +%s) - s0 ))
    done
  done
fi
if has fitness; then
  timeout 150 $B/tools/bench/evorec-bench fitness ${FITNESS_ARGS:---backends cuda --no-resolution --budget 0.5} 2>&1 | tee "$LOGS/fitness.md" | grep -vE "^$"
  for q in $FIELD_QPT_VARIANTS; do
    echo "## variant EVOREC_FIELD_QPT=$q"
    configure $B-q$q -DEVOREC_TESTS=OFF "-DCMAKE_CXX_FLAGS=-DEVOREC_FIELD_QPT=$q" "-DCMAKE_CUDA_FLAGS=-DEVOREC_FIELD_QPT=$q"
    cmake --build $B-q$q -j16 --target evorec-bench > "$LOGS/build-q$q.log" 2>&1 || { tail "$LOGS/build-q$q.log"; continue; }
    timeout 60 $B-q$q/tools/bench/evorec-bench fitness --backends cuda --strategies field --sizes 4000,16000 \
      --batches 240,4096 --no-baseline --no-resolution 2>&1 | tee "$LOGS/fitness-q$q.md"
  done
fi
if has resident; then
  timeout 150 $B/tools/bench/evorec-bench resident 2>&1 | tee "$LOGS/resident.md"
fi
if has recognize; then
  timeout 300 $B/tools/bench/evorec-bench recognize $RECOGNIZE_ARGS 2>&1 | tee "$LOGS/recognize.md"
fi
if has detect; then
  cmake --build $B -j16 --target detect_experiment > "$LOGS/build-detect.log" 2>&1 || tail "$LOGS/build-detect.log"
  echo "== detect: ${DETECT_SCENES:-8} scenes of 3-8 objects, 4000 samples per instance (cuda)"
  timeout 200 $B/tests/detect/detect_experiment ${DETECT_SCENES:-8} cuda 4000 3 8 2>&1 | tee "$LOGS/detect.log" | tail -n 2
  echo "== detect: 5 objects, 6000 samples per instance (~50k points, cuda)"
  timeout 120 $B/tests/detect/detect_experiment 3 cuda 6000 5 5 2>&1 | tee "$LOGS/detect50k.log" | grep -E "scene|TOTAL"
fi
if has experiments; then  # the evolutionary rows of Figs. 3-5 at full size on all cores (no PCL here)
  timeout ${EXPERIMENT_TIMEOUT:-300} $B/tools/experiments/evorec-experiments --only fig3,fig4,fig5 --methods pso-global,pso-ring,de \
    --runs ${EXPERIMENT_RUNS:-100} --out "$LOGS/exp-full" 2>&1 | tail -3
fi
if has timing; then
  timeout 200 $B/tools/experiments/evorec-experiments --only timing --out "$LOGS/exp" 2>&1 | tail -5
  cat "$LOGS/exp/timing.csv" 2>/dev/null
fi
echo "== session done in $(( $(date +%s) - start )) s"
