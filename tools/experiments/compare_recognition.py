#!/usr/bin/env python3
"""Before/after table for the recognition experiment (issue 6): pose success and correct object
per condition, over the targets both CSVs hold (same target_seed, model and condition).

usage: compare_recognition.py BEFORE.csv AFTER.csv [--config evorec] [--failures]
"""
import argparse
import csv
import statistics
from collections import defaultdict

ORDER = ["clean", "noise0.001", "noise0.002", "noise0.005", "noise0.01",
         "occlusion0.2", "occlusion0.4", "occlusion0.6", "occlusion0.8"]


def load(path, config):
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["experiment"] == "recognition" and r["config"] == config]
    return {(r["condition"], r["target_seed"], r["model"]): r for r in rows}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--config", default="evorec")
    ap.add_argument("--failures", action="store_true", help="list the failures after the table")
    a = ap.parse_args()
    b, n = load(a.before, a.config), load(a.after, a.config)
    common = sorted(set(b) & set(n))
    by = defaultdict(list)
    for k in common:
        by[k[0]].append(k)
    print("| condition | targets | pose success before | after | correct object before | after | "
          "median time before (s) | after (s) |")
    print("|---|---|---|---|---|---|---|---|")
    for cond in [c for c in ORDER if c in by] + sorted(c for c in by if c not in ORDER):
        ks = by[cond]
        def pct(rows, field):
            k = sum(r[field] == "1" for r in rows)
            return f"{100.0 * k / len(rows):.1f} % ({k}/{len(rows)})"
        rb, ra = [b[k] for k in ks], [n[k] for k in ks]
        tb = statistics.median(float(r["time_ms"]) for r in rb) / 1000
        ta = statistics.median(float(r["time_ms"]) for r in ra) / 1000
        print(f"| {cond} | {len(ks)} | {pct(rb, 'pose_ok')} | {pct(ra, 'pose_ok')} | {pct(rb, 'correct')} | "
              f"{pct(ra, 'correct')} | {tb:.2f} | {ta:.2f} |")
    if a.failures:
        print("\nfailures after (condition, model, recognized, RE deg, TE mm, fitness vs truth_fitness, before ok):")
        for k in common:
            r = n[k]
            if r["pose_ok"] == "1":
                continue
            tf = r.get("truth_fitness", "nan")
            print(f"  {k[0]:13s} {k[2]:10s} seed {k[1]} -> {r['recognized']:10s} RE {float(r['re_deg']):6.1f} "
                  f"TE {1000 * float(r['te_m']):6.1f}  F {float(r['fitness']):.3g} truth {float(tf):.3g}  "
                  f"before_ok {b[k]['pose_ok']}")


if __name__ == "__main__":
    main()
