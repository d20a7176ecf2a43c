#!/usr/bin/env bash
# ctest driver: evorec-experiments --quick, then report.py, then checks that every CSV has rows,
# the report has tables and each PNG starts with the PNG signature.
set -euo pipefail
bin=$1
out=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$out"
mkdir -p "$out"
"$bin" --quick --out "$out/csv"
for name in fig3 fig4 fig5 recognition timing; do
  f="$out/csv/$name.csv"
  [ -s "$f" ] || { echo "FAIL: $f missing or empty"; exit 1; }
  rows=$(($(wc -l < "$f") - 1))
  [ "$rows" -ge 1 ] || { echo "FAIL: $f has no data rows"; exit 1; }
  if grep -q ',error' "$f"; then echo "FAIL: $f has error rows"; exit 1; fi
  echo "ok: $name.csv ($rows rows)"
done
[ -s "$out/csv/meta.json" ] || { echo "FAIL: meta.json missing"; exit 1; }
# evorec eval's criteria and BOP's AR on every recognition row (issue 20).
head -1 "$out/csv/recognition.csv" | grep -q ',add_ok,aware_ok,ar_vsd,ar_mssd,ar_mspd,ar$' ||
  { echo "FAIL: recognition.csv lacks the add_ok .. ar columns"; exit 1; }

py=/usr/bin/python3
if [ ! -x "$py" ] || ! "$py" -c "import matplotlib, numpy, scipy" 2>/dev/null; then
  echo "SKIP report.py: $py with matplotlib, numpy and scipy is not available (apt-get install python3-matplotlib python3-scipy)"
  exit 0
fi
"$py" "$here/report.py" --csv "$out/csv" --out "$out/report"
report="$out/report/README.md"
[ -s "$report" ] || { echo "FAIL: $report missing"; exit 1; }
tables=$(grep -c '^|' "$report" || true)
[ "$tables" -ge 20 ] || { echo "FAIL: $report has only $tables table lines"; exit 1; }
grep -q '^## Every level, counted honestly' "$report" || { echo "FAIL: $report lacks the issue 20 table"; exit 1; }
for png in fig3 fig4 fig5 fig7 timing; do
  f="$out/report/$png.png"
  [ -s "$f" ] || { echo "FAIL: $f missing"; exit 1; }
  magic=$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')
  [ "$magic" = "89504e470d0a1a0a" ] || { echo "FAIL: $f is not a PNG ($magic)"; exit 1; }
done
echo "ok: report with $tables table lines and 5 PNGs"
