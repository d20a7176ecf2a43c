#!/usr/bin/env bash
# Throughput of `evorec recognize` over many targets (issue 18 item 4): one process per target
# (the baseline: every run loads the database and builds the references' fields) against one
# throughput-mode run (`--target DIR --out RESULTS`: loaded once), on the same targets, at the
# paper's budget and at the defaults. Prints a markdown table and checks that both modes give
# the same detections.
#   tools/bench/throughput.sh [N_TARGETS=20] [BACKEND=cpu]
# Env: BUILD (default build), OUT (scratch folder, default a fresh temporary one), OPTIONS (more
# recognize options for every run, e.g. "--device-loop": throughput mode then batches the
# searches on the device).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
n=${1:-20}
backend=${2:-cpu}
build=${BUILD:-$root/build}
evorec=$build/src/cli/evorec
scene=$build/tools/scene/evorec-scene
[ -x "$evorec" ] && [ -x "$scene" ] || { echo "error: build evorec and evorec-scene first" >&2; exit 69; }
out=${OUT:-$(mktemp -d)}
mkdir -p "$out/targets"
"$scene" -q models --out "$out/models" --force
mapfile -t models < <(python3 -c "import json,sys; print('\n'.join(m['name'] for m in json.load(open('$out/models/models.json'))['models']))")
for ((i = 0; i < n; i++)); do  # the demo's degradations: 1 mm noise, 20 % occluded
  m=${models[$((i % ${#models[@]}))]}
  "$scene" -q target --models "$out/models" --model "$m" --seed $((i + 1)) --noise 0.001 \
    --occlusion 0.2 --out "$out/targets/t$i.pcd" --truth "$out/targets/t$i.json" --force
done

cpu_s() { awk '{print $1 + $2}' "$1"; }
declare -A wall cpu
run_config() {  # label, options...
  local label=$1; shift
  local sep="$out/sep-$label" many="$out/many-$label"
  rm -rf "$sep" "$many"; mkdir -p "$sep"
  local t0 t1
  t0=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$out/time-sep" bash -c '
    for f in "$0"/targets/t*.pcd; do
      "$1" -q recognize --models "$0/models" --target "$f" --json "$2/$(basename "${f%.pcd}").json" "${@:3}"
    done' "$out" "$evorec" "$sep" --backend "$backend" "$@"
  t1=$(date +%s.%N)
  wall[$label,sep]=$(echo "$t1 - $t0" | bc); cpu[$label,sep]=$(cpu_s "$out/time-sep")
  t0=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$out/time-many" "$evorec" -q recognize --models "$out/models" \
    --target "$out/targets" --out "$many" --backend "$backend" "$@"
  t1=$(date +%s.%N)
  wall[$label,many]=$(echo "$t1 - $t0" | bc); cpu[$label,many]=$(cpu_s "$out/time-many")
  python3 - "$sep" "$many" <<'PY'
import json, os, sys
a, b = sys.argv[1], sys.argv[2]
for f in sorted(os.listdir(a)):
    x, y = json.load(open(os.path.join(a, f))), json.load(open(os.path.join(b, f)))
    if x["detections"] != y["detections"]:
        sys.exit(f"error: {f}: throughput mode and a run of its own differ")
PY
}
read -r -a extra <<<"${OPTIONS:-}"
run_config paper --swarms 1 --refine none "${extra[@]}"
run_config defaults "${extra[@]}"

echo "| budget | mode | targets | wall s | CPU s | recognitions/s (wall) | speed-up over one process per target |"
echo "|---|---|---|---|---|---|---|"
for label in paper defaults; do
  for mode in sep many; do
    name=$([ $mode = sep ] && echo "one process per target" || echo "throughput mode (--out)")
    awk -v l="$label" -v m="$name" -v n="$n" -v w="${wall[$label,$mode]}" -v c="${cpu[$label,$mode]}" \
        -v b="${wall[$label,sep]}" \
      'BEGIN { printf "| %s | %s | %d | %.2f | %.2f | %.2f | %.2fx |\n", l, m, n, w, c, n / w, b / w }'
  done
done
echo "backend $backend ${OPTIONS:-}, $(nproc) CPUs, load average $(cut -d' ' -f1-3 /proc/loadavg); same detections in both modes"
