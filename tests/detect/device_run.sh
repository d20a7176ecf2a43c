#!/bin/bash
# Builds the detection experiment with CUDA on the GPU machine (device tool) and runs it on the
# cuda and cpu backends. Usage (repo root): bash tests/detect/device_run.sh [scenes]
set -o pipefail
export PATH=/usr/local/cuda/bin:$PATH
B=/tmp/evorec-det-build
N=${1:-8}
nvidia-smi --query-gpu=name,driver_version --format=csv,noheader
cmake -S . -B $B -G Ninja -DCMAKE_BUILD_TYPE=Release -DEVOREC_THIRD_PARTY_DIR=$PWD/.carry -DEVOREC_PCL=OFF \
  -DEVOREC_OPENCL=OFF -DEVOREC_CUDA=ON > $B.log 2>&1 || { tail -30 $B.log; exit 1; }
cmake --build $B -j16 --target detect_experiment 2>&1 | grep -E "error|FAILED" ; test ${PIPESTATUS[0]} -eq 0 || exit 1
for backend in cuda cpu; do
  echo "== $backend: $N scenes of 3-8 objects, 4000 samples per instance"
  $B/tests/detect/detect_experiment $N $backend 4000 3 8 | tail -n 1
  echo "== $backend: 5 objects, 6000 samples per instance (~50k points)"
  $B/tests/detect/detect_experiment 3 $backend 6000 5 5 | grep -E "scene|TOTAL"
done
