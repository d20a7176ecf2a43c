#!/bin/bash
# Same-card comparison of two trees on the GPU machine (device tool): builds the new tree (.carry/snap) and the
# baseline (.carry/base) without PCL/OpenCL, runs the CUDA unit tests and compute-sanitizer on the new
# one, then the fitness and resident benches on both (same card, same run).
# Make them here with `git ls-files -co --exclude-standard | tar -cT - | tar -x -C .carry/snap` and
# `git archive <base> | tar -x -C .carry/base`, plus the third-party copies device_session.sh names;
# carry .carry. Ends within ~9 minutes (the sanitizer steps share a 260 s budget).
set -o pipefail
export PATH=/usr/local/cuda/bin:$PATH
ROOT=$PWD; C=$ROOT/.carry; OUT=${OUT:-/tmp/out}; L=/tmp/logs; mkdir -p $OUT $L
trap 'tar -czf $OUT/logs.tar.gz -C $L .' EXIT
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm,memory.used --format=csv | tee $L/gpu.txt
t0=$(date +%s)
left() { echo $(( ${1} - ($(date +%s) - t0) )); }  # seconds left of a budget counted from t0
cfg() { cmake -S $1 -B $2 -G Ninja -DCMAKE_BUILD_TYPE=Release -DEVOREC_THIRD_PARTY_DIR=$C -DEVOREC_PCL=OFF \
  -DEVOREC_OPENCL=OFF -DEVOREC_CUDA=ON > $2.cfg.log 2>&1 || { tail -30 $2.cfg.log; exit 1; }; }
cfg $C/snap /tmp/new; cfg $C/base /tmp/base
cmake --build /tmp/new -j16 --target test_fitness test_fitness_fault_batch test_resident test_optim_cuda evorec-bench > $L/build-new.log 2>&1 \
  || { grep -E "error|FAILED" -A5 $L/build-new.log | head -60; exit 1; }
grep -E "warning" $L/build-new.log | sort -u | head
grep -E "ptxas info *: Used|Compiling entry" $L/build-new.log > $L/ptxas-new.txt
echo "== new built $(( $(date +%s) - t0 )) s"
(cmake --build /tmp/base -j16 --target evorec-bench > $L/build-base.log 2>&1; echo "base build rc $?" > $L/base.rc) &
for t in fitness/test_fitness fitness/test_fitness_fault_batch resident/test_resident optim/test_optim_cuda; do
  timeout 240 /tmp/new/tests/$t > $L/unit-$(basename $t).log 2>&1
  echo "$t rc $?: $(grep -E '^\[  (PASSED|FAILED) +\]|^\[  SKIPPED \] [0-9]' $L/unit-$(basename $t).log | tr '\n' ' ')"
  grep -E "^\[  FAILED  \] [A-Z]|Failure|error" -A3 $L/unit-$(basename $t).log | head -12
done
echo "== unit done $(( $(date +%s) - t0 )) s"
for job in "fitness/test_fitness memcheck *cuda*" "resident/test_resident memcheck *cuda*:-*Recognizes*:*Texture*" \
           "resident/test_resident racecheck *LaunchShapes*cuda*:*Stopping*cuda*" "fitness/test_fitness racecheck *cuda_field*"; do
  set -f; set -- $job; set +f; t=$1; tool=$2; f=$3
  [ $(left 260) -gt 30 ] || { echo "skip $t $tool (time)"; continue; }
  x=(); [ $tool = memcheck ] && x=(--leak-check full)
  timeout $(left 260) compute-sanitizer --tool $tool "${x[@]}" --error-exitcode 99 --print-limit 20 /tmp/new/tests/$t --gtest_filter="$f" > $L/san-$(basename $t)-$tool.log 2>&1
  echo "$t $tool rc $? $(grep -Eo '(ERROR|RACECHECK) SUMMARY: [0-9]+ [a-z]+' $L/san-$(basename $t)-$tool.log | tail -1) $(grep -E '^\[  PASSED' $L/san-$(basename $t)-$tool.log)"
done
echo "== sanitize done $(( $(date +%s) - t0 )) s"
wait; cat $L/base.rc
for v in base new; do
  echo "## $v fitness"; timeout 60 /tmp/$v/tools/bench/evorec-bench fitness --backends cuda --no-resolution --no-baseline --budget 0.3 2>&1 | tee $L/fitness-$v.md | grep -E "^\|" | head -40
  echo "## $v resident"; timeout 80 /tmp/$v/tools/bench/evorec-bench resident --host-backends cuda --reps 5 2>&1 | tee $L/resident-$v.md | grep -E "^\|"
done
echo "== done $(( $(date +%s) - t0 )) s"
