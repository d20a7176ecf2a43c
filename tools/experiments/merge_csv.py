#!/usr/bin/env python3
"""Merges evorec-experiments CSVs of several runs (e.g. the evolutionary rows from a GPU machine,
the FPFH rows from another) into one file for report.py. Columns are the union of the inputs'
(a column an input lacks is left empty); a run present twice (same experiment, method, config,
condition, budget, target seed and model) is an error, so two runs never silently mix."""
import argparse
import csv
import sys

KEY = ("experiment", "method", "config", "condition", "budget", "target_seed", "model")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("inputs", nargs="+", help="CSV files written by evorec-experiments")
    ap.add_argument("--out", required=True, help="merged CSV (refused if it exists)")
    a = ap.parse_args()
    columns, rows, seen = [], [], {}
    for path in a.inputs:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [k for k in KEY if k not in (reader.fieldnames or [])]
            if missing:
                sys.exit(f"merge_csv: {path} has no column {', '.join(missing)}; expected evorec-experiments output")
            columns += [c for c in reader.fieldnames if c not in columns]
            for line, row in enumerate(reader, start=2):
                key = tuple(row[k] for k in KEY)
                if key in seen:
                    sys.exit(f"merge_csv: {path}:{line} repeats the run of {seen[key]} ({dict(zip(KEY, key))})")
                seen[key] = f"{path}:{line}"
                rows.append(row)
    try:
        out = open(a.out, "x", newline="")
    except FileExistsError:
        sys.exit(f"merge_csv: {a.out} exists; remove it or choose another --out")
    with out:
        w = csv.DictWriter(out, fieldnames=columns, restval="")
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {a.out}: {len(rows)} rows from {len(a.inputs)} files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
