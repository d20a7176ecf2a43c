#!/usr/bin/env bash
# A benchmark set of piles (issue 16): seeds 1..N, each pile scanned by both sensors.
# Usage: tools/scene/make_piles.sh OUT_DIR [N]        (N defaults to 100)
#   Environment: EVOREC_SCENE (default build/tools/scene/evorec-scene),
#                STANFORD (default: shared/data/tombari-retrieval/models beside or above the
#                checkout; "none" to leave them out),
#                ELEVATION ("MIN MAX" degrees of the sensor above the table, default "15 45";
#                "8 15" gives the heavier occlusion of a low viewpoint)
# Writes OUT_DIR/models (the built-in set, plus the six Stanford models by absolute path when
# their folder exists), OUT_DIR/piles/pile_SEED_{laser,depth-camera}.{pcd,json} and
# OUT_DIR/manifest.csv (seed, sensor, objects, distractors, cloud, truth, points, seconds).
# Seed s has 4 + (s-1) % 3 modelled objects and ((s-1) / 3) % 3 distractors: every combination
# of 4-6 objects and 0-2 distractors, in turn. The same N gives the same bytes.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
out=${1:?usage: make_piles.sh OUT_DIR [N]}
n=${2:-100}
tool=${EVOREC_SCENE:-$root/build/tools/scene/evorec-scene}
stanford=${STANFORD:-}
read -r el_min el_max <<< "${ELEVATION:-15 45}"
if [ -z "$stanford" ]; then
  for d in "$root/../shared/data" "$root/../../shared/data"; do
    [ -d "$d/tombari-retrieval/models" ] && { stanford="$d/tombari-retrieval/models"; break; }
  done
fi
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "error: N must be a positive whole number, got '$n'" >&2; exit 64; }
[ -x "$tool" ] || { echo "error: $tool not found; build the evorec-scene target first" >&2; exit 69; }

mkdir -p "$out/piles"
"$tool" -q models --out "$out/models" --force
if [ -n "$stanford" ] && [ "$stanford" != none ] && [ -d "$stanford" ]; then
  # models.json: the built-in entries plus one per Stanford model (metres, not symmetric).
  python3 - "$out/models/models.json" "$stanford" <<'PY'
import glob, json, os, sys
path, folder = sys.argv[1], os.path.abspath(sys.argv[2])
db = json.load(open(path))
for name in sorted(os.listdir(folder)):
    files = sorted(glob.glob(os.path.join(folder, name, "*.ply")))
    if files:
        db["models"].append({"name": name, "file": files[0], "units": "m", "symmetric": False,
                             "points": 4000, "description": "Stanford scan (tombari-retrieval)"})
json.dump(db, open(path, "w"), indent=2)
open(path, "a").write("\n")
PY
fi

manifest="$out/manifest.csv"
echo "seed,sensor,objects,distractors,cloud,truth,points,seconds" > "$manifest"
for ((s = 1; s <= n; ++s)); do
  objects=$((4 + (s - 1) % 3))
  distractors=$((((s - 1) / 3) % 3))
  for sensor in laser depth-camera; do
    stem="piles/pile_${s}_${sensor}"
    start=$(date +%s.%N)
    "$tool" -q pile --models "$out/models" --objects "$objects" --distractors "$distractors" \
      --sensor "$sensor" --elevation "$el_min" "$el_max" --seed "$s" --out "$out/$stem.pcd" --truth "$out/$stem.json" --force
    seconds=$(printf '%.3f' "$(echo "$(date +%s.%N) - $start" | bc)")
    points=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['points'])" "$out/$stem.json")
    echo "$s,$sensor,$objects,$distractors,$stem.pcd,$stem.json,$points,$seconds" >> "$manifest"
  done
done
echo "make_piles: $((2 * n)) scans of $n piles in $out (manifest.csv)" >&2
