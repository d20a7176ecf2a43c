#!/usr/bin/env bash
# The main job on the built-in default: build, generate the built-in models and a target scan,
# recognize it, print the object, its pose and its error against the ground truth, and draw the
# result (demo.png; demo.html, a 3-D viewer) into the output folder.
#   tools/run_demo.sh [OUT_DIR]     (default build/demo; its earlier files are replaced)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-build/demo}
tools/setup.sh build
mkdir -p "$out"
build/tools/scene/evorec-scene models --out "$out/models" --force
# Seed 1 views the mug with its handle in sight, so one pose explains it (RE 0.7 deg); views
# that hide the handle (seed 7) get an "ambiguous" answer listing the other turns, as they should.
build/tools/scene/evorec-scene target --models "$out/models" --model mug --seed 1 \
  --noise 0.001 --occlusion 0.2 --out "$out/target.pcd" --truth "$out/truth.json" --force
build/src/cli/evorec recognize --models "$out/models" --target "$out/target.pcd" \
  --json "$out/result.json"
build/src/cli/evorec eval --models "$out/models" --truth "$out/truth.json" \
  --result "$out/result.json"
build/src/cli/evorec render --scene "$out/target.pcd" --result "$out/result.json" \
  --png "$out/demo.png" --html "$out/demo.html" --width 800 --height 600 --force
echo "picture: $out/demo.png (3-D viewer: $out/demo.html)"
