#!/bin/bash
# Builds and runs the fitness targets on the GPU machine (device tool): copies only the layers the
# fitness build needs (others' work in progress cannot break it), then test_fitness and the bench.
# Usage (repo root): [FIELD_QPT_VARIANTS="4 8"] bash tools/bench/device_run.sh [bench args...]
# Each variant rebuilds the bench with EVOREC_FIELD_QPT=<n> and times the field strategy alone.
set -o pipefail
export PATH=/usr/local/cuda/bin:$PATH
ROOT=$PWD
S=/tmp/evorec-src
B=/tmp/evorec-build
mkdir -p $S
for p in CMakeLists.txt cmake kernels_cl kernels_cuda src/CMakeLists.txt src/core src/fitness tests/CMakeLists.txt \
         tests/core tests/fitness tools/CMakeLists.txt tools/bench; do
  mkdir -p "$S/$(dirname $p)"
  if [ -d "$p" ]; then mkdir -p "$S/$p" && cp -a "$p/." "$S/$p/"; else cp -p "$p" "$S/$p"; fi
done
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm,memory.used --format=csv
cmake -S $S -B $B -G Ninja -DCMAKE_BUILD_TYPE=Release -DEVOREC_THIRD_PARTY_DIR=$ROOT/.carry -DEVOREC_PCL=OFF \
  -DEVOREC_OPENCL=OFF -DEVOREC_CUDA=ON || exit 1
cmake --build $B -j16 --target test_fitness evorec-bench 2>&1 | grep -E "error|warning|ptxas info *: Used|FAILED" ; test ${PIPESTATUS[0]} -eq 0 || exit 1
$B/tests/fitness/test_fitness 2>&1 | grep -vE "^\[ +(RUN|OK) +\]"
$B/tools/bench/evorec-bench fitness "$@"
for q in $FIELD_QPT_VARIANTS; do
  echo "## variant EVOREC_FIELD_QPT=$q"
  cmake -S $S -B $B-q$q -G Ninja -DCMAKE_BUILD_TYPE=Release -DEVOREC_THIRD_PARTY_DIR=$ROOT/.carry -DEVOREC_PCL=OFF \
    -DEVOREC_OPENCL=OFF -DEVOREC_CUDA=ON -DEVOREC_TESTS=OFF "-DCMAKE_CXX_FLAGS=-DEVOREC_FIELD_QPT=$q" \
    "-DCMAKE_CUDA_FLAGS=-DEVOREC_FIELD_QPT=$q" > /dev/null || exit 1
  cmake --build $B-q$q -j16 --target evorec-bench 2>&1 | grep -E "error|evorec_field'" -A3 | grep -E "error|Used"
  $B-q$q/tools/bench/evorec-bench fitness --backends cuda --strategies field --sizes 4000,16000 --batches 240,4096 \
    --no-baseline --no-resolution
done
