#!/usr/bin/python3
"""Turns evorec-experiments CSVs into PNG plots and a Markdown report (tables, statistical tests,
machine, commit, command). Run with /usr/bin/python3: Debian's matplotlib/scipy live there."""
import argparse
import csv
import datetime
import json
import math
import os
import platform
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

METHODS = ["pso-global", "pso-ring", "de", "fpfh", "fpfh-prerejective"]
COLORS = {"pso-global": "tab:blue", "pso-ring": "tab:orange", "de": "tab:green",
          "fpfh": "tab:red", "fpfh-prerejective": "tab:purple"}
NOISE = ["noise0.001", "noise0.002", "noise0.005", "noise0.01"]
OCCL = ["occlusion0.2", "occlusion0.4", "occlusion0.6", "occlusion0.8"]
ALPHA = 0.01  # the paper's significance level


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("noise_m", "occlusion", "budget", "re_deg", "te_m", "add_m", "adds_m",
                  "diameter_m", "fitness", "time_ms"):
            if k in r:
                r[k] = float(r[k])
        for k in ("ar", "ar_vsd", "ar_mssd", "ar_mspd", "ambiguous"):
            if k in r:
                r[k] = float(r[k])
        for k in ("correct", "pose_ok", "symmetric", "generations", "target_seed", "add_ok", "aware_ok"):
            if k in r:
                r[k] = int(r[k])
    return rows


def present(rows, key="method"):
    seen = {r[key] for r in rows}
    return [m for m in METHODS if m in seen] + sorted(seen - set(METHODS))


def pick(rows, **kw):
    return [r for r in rows if all(r[k] == v for k, v in kw.items())]


def fmt(v, digits=3):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return f"{v:.{digits}g}"


def pct(k, n):
    return f"{100.0 * k / n:.1f} % ({k}/{n})" if n else "–"


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out) + "\n"


def pearson(x, y):
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) < 3 or np.std(x) == 0 or np.std(y) == 0:
        return float("nan"), float("nan")
    r, p = stats.pearsonr(x, y)
    return float(r), float(p)


def paired(rows_by_method, key):
    """Errors of each method on the same targets (matched by seed and condition), one row each."""
    common = None
    maps = {}
    for m, rows in rows_by_method.items():
        maps[m] = {(r["target_seed"], r["condition"], r["model"]): r[key] for r in rows}
        common = set(maps[m]) if common is None else common & set(maps[m])
    keys = sorted(common or [])
    return {m: np.array([maps[m][k] for k in keys]) for m in maps}


def dunn_sidak(data):
    """Post-hoc on Friedman mean ranks (Dunn's z), two-sided, Šidák-corrected over all pairs."""
    methods = list(data)
    mat = np.column_stack([data[m] for m in methods])
    n, k = mat.shape
    ranks = np.apply_along_axis(stats.rankdata, 1, mat)
    mean_rank = ranks.mean(axis=0)
    se = math.sqrt(k * (k + 1) / (6.0 * n))
    pairs = []
    m_pairs = k * (k - 1) // 2
    for i in range(k):
        for j in range(i + 1, k):
            z = (mean_rank[i] - mean_rank[j]) / se
            p = 2 * stats.norm.sf(abs(z))
            pairs.append((methods[i], methods[j], 1 - (1 - p) ** m_pairs, mean_rank[i] < mean_rank[j]))
    return dict(zip(methods, mean_rank)), pairs


def wilcoxon_holm(data):
    methods = list(data)
    raw = []
    for i in range(len(methods)):
        for j in range(i + 1, len(methods)):
            a, b = data[methods[i]], data[methods[j]]
            d = a - b
            if np.all(d == 0):
                p = 1.0
            else:
                p = float(stats.wilcoxon(a, b, zero_method="zsplit").pvalue)
            raw.append([methods[i], methods[j], p, float(np.median(d)) < 0])
    order = sorted(range(len(raw)), key=lambda i: raw[i][2])
    m = len(raw)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * raw[i][2]))
        raw[i][2] = running
    return raw


def stat_section(title, rows_by_method):
    """Friedman + Dunn–Šidák and Wilcoxon–Holm on TE and RE of paired runs."""
    out = [f"**{title}**\n"]
    for key, name in (("te_m", "TE"), ("re_deg", "RE")):
        data = paired(rows_by_method, key)
        n = len(next(iter(data.values()))) if data else 0
        if len(data) < 2 or n < 5:
            out.append(f"- {name}: too few paired runs ({n}) for a test\n")
            continue
        if len(data) >= 3:
            chi2, p = stats.friedmanchisquare(*data.values())
            ranks, pairs = dunn_sidak(data)
            sig = [f"{a} {'<' if lower else '>'} {b} (p={p2:.2g})" for a, b, p2, lower in pairs if p2 < ALPHA]
            out.append(f"- {name}: Friedman χ²={chi2:.1f}, p={p:.2g} (n={n}); mean ranks "
                       + ", ".join(f"{m} {r:.2f}" for m, r in ranks.items())
                       + "; Dunn–Šidák p<0.01: " + ("; ".join(sig) if sig else "none") + "\n")
        wh = wilcoxon_holm(data)
        sig = [f"{a} {'<' if lower else '>'} {b} (p={p2:.2g})" for a, b, p2, lower in wh if p2 < ALPHA]
        out.append(f"- {name}: Wilcoxon signed-rank + Holm p<0.01: " + ("; ".join(sig) if sig else "none") + "\n")
    return "".join(out) + "\n"


def summary(rows):
    te = np.array([r["te_m"] for r in rows]) * 1000
    re = np.array([r["re_deg"] for r in rows])
    ok = sum(r["pose_ok"] for r in rows)
    return te, re, ok


# ---------------------------------------------------------------- figures and sections


def fig3(rows, out):
    methods = present(rows)
    fig, axes = plt.subplots(1, len(methods), figsize=(3.2 * len(methods), 3.0), squeeze=False)
    lines = []
    for ax, m in zip(axes[0], methods):
        rs = pick(rows, method=m)
        te, re, ok = summary(rs)
        fit = np.array([r["fitness"] for r in rs])
        sc = ax.scatter(te, re, c=np.log10(np.maximum(fit, 1e-12)), cmap="viridis", s=10)
        ax.set_xscale("symlog", linthresh=1)
        ax.set_yscale("symlog", linthresh=1)
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        ax.set_title(m, fontsize=9)
        ax.set_xlabel("TE (mm)", fontsize=8)
        ax.set_ylabel("RE (deg)", fontsize=8)
        ax.tick_params(labelsize=7)
        fig.colorbar(sc, ax=ax).set_label("log10 fitness (m²)", fontsize=7)
        r_te, p_te = pearson(fit, te)
        r_re, p_re = pearson(fit, re)
        s_te = stats.spearmanr(fit, te)[0] if len(rs) > 2 else float("nan")
        s_re = stats.spearmanr(fit, re)[0] if len(rs) > 2 else float("nan")
        lines.append([m, len(rs), fmt(r_te), fmt(p_te, 2), fmt(r_re), fmt(p_re, 2), fmt(s_te), fmt(s_re),
                      fmt(np.mean(te)), fmt(np.median(te)), fmt(np.mean(re)), fmt(np.median(re)),
                      pct(ok, len(rs))])
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig3.png"), dpi=80)
    plt.close(fig)
    text = ("## Fig. 3 — error against fitness (mallet as target and reference, random poses)\n\n"
            "![fig3](fig3.png)\n\n"
            + table(["method", "runs", "Pearson r(F, TE)", "p", "Pearson r(F, RE)", "p", "Spearman ρ(F, TE)",
                     "Spearman ρ(F, RE)", "TE mean (mm)", "TE median (mm)", "RE mean (°)", "RE median (°)",
                     "pose success"], lines))
    text += "\n" + stat_section("Tests on the errors of the same targets", {m: pick(rows, method=m) for m in methods})
    return text


def fig4(rows, out, time_label="one CPU thread"):
    methods = present(rows)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    lines = []
    for m in methods:
        budgets = sorted({r["budget"] for r in pick(rows, method=m)})
        xs, stats_m = [], []
        for b in budgets:
            rs = [r for r in rows if r["method"] == m and r["budget"] == b]
            te, re, ok = summary(rs)
            t = float(np.median([r["time_ms"] for r in rs]))
            xs.append(t)
            stats_m.append((np.mean(te), np.median(te), np.mean(re), np.median(re)))
            unit = "hypotheses" if m.startswith("fpfh") else "generations"
            lines.append([m, f"{int(b)} {unit}", len(rs), fmt(t), fmt(np.mean(te)), fmt(np.median(te)),
                          fmt(np.mean(re)), fmt(np.median(re)), pct(ok, len(rs))])
        s = np.array(stats_m)
        for ax, col in ((axes[0], 0), (axes[1], 2)):
            ax.plot(xs, s[:, col], "-o", color=COLORS.get(m), ms=3, label=f"{m} mean")
            ax.plot(xs, s[:, col + 1], ":", color=COLORS.get(m), label=f"{m} median")
    for ax, name in ((axes[0], "TE (mm)"), (axes[1], "RE (deg)")):
        ax.set_xscale("log")
        ax.set_yscale("symlog", linthresh=1)
        ax.set_ylim(bottom=0)
        ax.set_xlabel(f"time per run, median (ms, {time_label})", fontsize=8)
        ax.set_ylabel(name, fontsize=8)
        ax.tick_params(labelsize=7)
    axes[1].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig4.png"), dpi=80)
    plt.close(fig)
    text = ("## Fig. 4 — error against the time budget\n\n"
            "The budget is set by generations (evolutionary methods) or by consensus hypotheses with "
            "ICP iterations (FPFH: 10/0, 30/5, 100/10, 300/20, 1000/50; 1000 is the baseline default), so runs are repeatable; "
            f"the x axis is the measured median time per run ({time_label}). The paper's 0.7, 1.3, 2.3 and "
            "3.2 s budgets are 20, 37, 65 and 90 of its GPU generations (3.2 s / 90).\n\n"
            "![fig4](fig4.png)\n\n"
            + table(["method", "budget", "runs", "time median (ms)", "TE mean (mm)", "TE median (mm)",
                     "RE mean (°)", "RE median (°)", "pose success"], lines))
    evo = [m for m in methods if not m.startswith("fpfh")]
    for g in (20, 37, 65, 90):
        by = {m: [r for r in rows if r["method"] == m and r["budget"] == g] for m in evo}
        if all(by.values()):
            text += "\n" + stat_section(f"Tests at {g} generations (evolutionary methods)", by)
    return text


def fig5(rows, clean_rows, out):
    methods = present(rows)
    fig, axes = plt.subplots(2, 2, figsize=(9, 6))
    lines = []
    tests = ""
    for row_i, (levels, key, label) in enumerate(((OCCL, "occlusion", "occlusion (fraction along z)"),
                                                   (NOISE, "noise_m", "uniform noise (m)"))):
        for m in methods:
            xs, st = [], []
            base = pick(clean_rows, method=m)
            for cond in ["clean"] + levels:
                rs = base if cond == "clean" else pick(rows, method=m, condition=cond)
                if not rs:
                    continue
                te, re, ok = summary(rs)
                xs.append(0.0 if cond == "clean" else rs[0][key])
                st.append((np.mean(te), np.median(te), np.mean(re), np.median(re)))
                if cond != "clean":
                    lines.append([cond, m, len(rs), fmt(np.mean(te)), fmt(np.median(te)), fmt(np.mean(re)),
                                  fmt(np.median(re)), pct(ok, len(rs))])
            s = np.array(st)
            for col_i, col in enumerate((0, 2)):
                ax = axes[row_i][col_i]
                ax.plot(xs, s[:, col], "-o", color=COLORS.get(m), ms=3, label=f"{m} mean")
                ax.plot(xs, s[:, col + 1], ":", color=COLORS.get(m), label=f"{m} median")
        for col_i, name in enumerate(("TE (mm)", "RE (deg)")):
            ax = axes[row_i][col_i]
            ax.set_yscale("symlog", linthresh=1)
            ax.set_ylim(bottom=0)
            ax.set_xlabel(label, fontsize=8)
            ax.set_ylabel(name, fontsize=8)
            ax.tick_params(labelsize=7)
    axes[0][1].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig5.png"), dpi=80)
    plt.close(fig)
    lines.sort(key=lambda l: ((OCCL + NOISE).index(l[0]) if l[0] in OCCL + NOISE else 99, methods.index(l[1])))
    for cond in OCCL + NOISE:
        by = {m: pick(rows, method=m, condition=cond) for m in methods}
        if all(by.values()):
            tests += stat_section(f"Tests at {cond}", by)
    return ("## Fig. 5 — error against occlusion (top) and noise (bottom)\n\n"
            "Mallet as target and reference; the same seeds as Fig. 3, whose clean runs are the x = 0 point.\n\n"
            "![fig5](fig5.png)\n\n"
            + table(["condition", "method", "runs", "TE mean (mm)", "TE median (mm)", "RE mean (°)",
                     "RE median (°)", "pose success"], lines) + "\n" + tests)


def recognition(rows, out, points):
    trio = ["clean", "noise0.005", "occlusion0.4"]
    series = [(m, "paper") for m in present(rows) if pick(rows, method=m, config="paper")]
    series += [(m, "evorec") for m in present(rows) if pick(rows, method=m, config="evorec")]
    fig, ax = plt.subplots(figsize=(7, 3.2))
    width = 0.8 / max(1, len(series))
    for i, (m, cfg) in enumerate(series):
        vals = []
        for cond in trio:
            rs = pick(rows, method=m, config=cfg, condition=cond)
            vals.append(100.0 * sum(r["correct"] for r in rs) / len(rs) if rs else 0.0)
        xs = np.arange(len(trio)) + (i - (len(series) - 1) / 2) * width
        ax.bar(xs, vals, width, label=m + (" + restarts/ICP" if cfg == "evorec" else ""),
               color=COLORS.get(m), alpha=1.0 if cfg == "paper" else 0.5, hatch="//" if cfg == "evorec" else None)
    ax.set_xticks(np.arange(len(trio)))
    ax.set_xticklabels(["clean", "noise 0.005 m", "occlusion 40 %"], fontsize=8)
    ax.set_ylabel("correct recognitions (%)", fontsize=8)
    ax.set_ylim(0, 105)
    ax.legend(fontsize=6, loc="lower left")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig7.png"), dpi=80)
    plt.close(fig)
    n_models = len({r["model"] for r in rows})
    lines = []
    for m, cfg in series:
        for cond in trio:
            rs = pick(rows, method=m, config=cfg, condition=cond)
            if rs:
                lines.append([m, cfg, cond, pct(sum(r["correct"] for r in rs), len(rs)),
                              pct(sum(r["pose_ok"] for r in rs), len(rs)), fmt(np.median([r["time_ms"] for r in rs]))])
    text = (f"## Fig. 7 — correct recognition among the ten built-in objects\n\n"
            f"Targets from {n_models} objects (the table gives the count per bar); every reference is searched "
            "for each target, the search on a target subsample of "
            f"{points} points (`--recognition-points`). "
            "\"paper\" = 24 particles × 90 generations, one swarm, no refinement; \"evorec\" = 4 swarms per "
            "reference and ICP on the 3 best references.\n\n![fig7](fig7.png)\n\n"
            + table(["method", "config", "condition", "correct object", "pose success", "time median (ms)"], lines))
    # Issue 6: every level, paper vs evorec.
    conds = ["clean"] + NOISE + OCCL
    lines = []
    for cond in conds:
        cells = [cond]
        for m, cfg in [("pso-global", "paper"), ("pso-global", "evorec"), ("fpfh", "paper")]:
            rs = pick(rows, method=m, config=cfg, condition=cond)
            strict = sum(1 for r in rs if r["correct"] and r["re_deg"] < 5 and r["te_m"] < 0.005)
            cells += [pct(sum(r["correct"] for r in rs), len(rs)) if rs else "–",
                      pct(sum(r["pose_ok"] for r in rs), len(rs)) if rs else "–",
                      pct(strict, len(rs)) if rs else "–"]
        lines.append(cells)
    text += ("\n## Accuracy at each degradation: the paper's budget against evorec's restarts + ICP\n\n"
             "Pose success (\"pose\"): correct object and RE < 5° and TE < 5 mm, or ADD-S < 0.1·d for "
             "symmetric models (mallet, boxes). \"strict\": correct object and RE < 5° and TE < 5 mm for every "
             "model, RE taken up to the model's symmetries. Both pso-global configurations see the same targets.\n\n"
             + table(["condition", "paper: correct", "paper: pose", "paper: strict", "evorec: correct",
                      "evorec: pose", "evorec: strict", "fpfh: correct", "fpfh: pose", "fpfh: strict"], lines))
    # Where the paper's configuration fails: local minima (wrong object or pose, small margin).
    evo = {(r["target_seed"], r["condition"]): r for r in pick(rows, method="pso-global", config="evorec")}
    fails = [(r, evo[(r["target_seed"], r["condition"])]) for r in pick(rows, method="pso-global", config="paper")
             if not r["pose_ok"] and (r["target_seed"], r["condition"]) in evo]
    if fails:
        fixed = sum(1 for _, e in fails if e["pose_ok"])
        wrong = sum(1 for r, _ in fails if not r["correct"])
        text += (f"\nOf the {len(fails)} paper-configuration runs without pose success ({wrong} with the wrong "
                 f"object), evorec's configuration succeeds on {fixed} of the same targets.\n")
    per_obj = []
    for model in sorted({r["model"] for r in rows}):
        cells = [model]
        for cfg in ("paper", "evorec"):
            for cond in ("clean", "noise0.01", "occlusion0.6"):
                rs = pick(rows, method="pso-global", config=cfg, condition=cond, model=model)
                cells.append(pct(sum(r["pose_ok"] for r in rs), len(rs)) if rs else "–")
        per_obj.append(cells)
    text += ("\nPose success per object (pso-global):\n\n"
             + table(["model", "paper clean", "paper noise 0.01", "paper occl. 60 %", "evorec clean",
                      "evorec noise 0.01", "evorec occl. 60 %"], per_obj))
    return text


RAYCUT = ["raycut0.2", "raycut0.4", "raycut0.6", "raycut0.8"]


def honest(rows):
    """Issue 20: evorec's recognize defaults at every level, counted three ways and with BOP's AR."""
    rows = pick([r for r in rows if "aware_ok" in r], method="pso-global", config="evorec")
    conds = [c for c in ["clean"] + NOISE + OCCL + RAYCUT if pick(rows, condition=c)]
    if not conds:
        return ""
    lines = []
    for cond in conds:
        rs = pick(rows, condition=cond)
        n = len(rs)
        mean = lambda k: f"{sum(r[k] for r in rs) / n:.3f}"
        lines.append([cond, str(n), pct(sum(r["pose_ok"] for r in rs), n), pct(sum(r["add_ok"] for r in rs), n),
                      pct(sum(r["aware_ok"] for r in rs), n), str(sum(1 for r in rs if r["ambiguous"] > 0)),
                      mean("ar"), mean("ar_vsd"), mean("ar_mssd"), mean("ar_mspd"),
                      fmt(np.median([r["time_ms"] for r in rs]))])
    return ("\n## Every level, counted honestly (issue 20): ADD(-S), ambiguity-aware, BOP's AR\n\n"
            "evorec's `recognize` defaults (config evorec). \"pose\": RE < 5° and TE < 5 mm, or ADD-S < 0.1·d "
            "for symmetric models; \"ADD(-S)\": `evorec eval`'s success (the right model and ADD, ADD-S if "
            "symmetric, < 0.1·d); \"ambiguity-aware\": that, or the answer is flagged `ambiguous` and one of its "
            "alternatives passes the same test; \"flagged\": answers flagged ambiguous. AR = mean of AR_VSD, "
            "AR_MSSD, AR_MSPD (BOP 2020's thresholds), seen by Linemod's 640×480 camera from the generator's "
            "sensor (eval/target_view.h).\n\n"
            + table(["condition", "targets", "pose", "ADD(-S)", "ambiguity-aware", "flagged", "AR", "AR_VSD",
                     "AR_MSSD", "AR_MSPD", "time median (ms)"], lines))


TIMING_HEADER = ["configuration", "device", "target points", "refs × particles", "generations × repeats",
                 "search (ms, median)", "90 generations", "speed-up", "setup (ms)"]


def timing_lines(rows):
    """Table rows of timing.csv, speed-ups against its own one-thread C++ field row."""
    base = None
    for r in rows:
        if r["backend"] == "cpu" and r["strategy"] == "field" and r["threads"] == "1":
            base = float(r["projected_90_ms"])
    lines = []
    for r in rows:
        t = float(r["projected_90_ms"])
        measured = int(r["generations"]) == 90
        label = f"{r['backend']} {r['strategy']}" + (f" {r['threads']} thr" if r["backend"] == "cpu" else "")
        lines.append([label, r["device"], r["target_points"], f"{r['references']} × {r['particles']}",
                      f"{r['generations']} × {r['repeats']}", fmt(float(r["search_ms"])),
                      fmt(t / 1000.0) + (" s" if measured else " s (projected)"),
                      fmt(base / t) + "×" if base else "–", fmt(float(r["setup_ms"]))])
    return lines


def timing_gpu(rows, source):
    """The same table from a run on a GPU machine (its own CPU rows give the ratios)."""
    return ("\n### §5.2 on the GPU machine\n\n"
            f"{source}. Speed-ups are against that machine's own one-thread C++ field row of the same run.\n\n"
            + table(TIMING_HEADER, timing_lines(rows)))


def timing(rows, out, gpu_note):
    fig, ax = plt.subplots(figsize=(6, 2.8))
    lines = timing_lines(rows)
    labels = [line[0] for line in lines]
    vals = [float(r["projected_90_ms"]) / 1000.0 for r in rows]
    ax.barh(labels, vals, color="tab:blue")
    ax.set_xscale("log")
    ax.set_xlabel("time of 90 generations (s); 10 refs × 24 particles", fontsize=8)
    ax.tick_params(labelsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "timing.png"), dpi=80)
    plt.close(fig)
    return ("## §5.2 — time of 90 generations\n\n"
            "10 references × 24 particles, mallet target of ~4000 points, search only (no refinement). "
            "Speed-up is against one CPU thread with the field strategy. The exact strategy is the paper's "
            "brute force; it is measured over few generations and projected to 90 (generation 0 counts as one "
            "evaluation). The paper: 60.5 s on one i7 thread, 16.4 s on 8 cores, 3.2 s on a GTX 680 "
            "(18.9× one thread).\n\n![timing](timing.png)\n\n"
            + table(TIMING_HEADER, lines)
            + (f"\nGPU (CUDA): {gpu_note}\n" if gpu_note else ""))


def machine():
    model, cpus = platform.processor() or "unknown", os.cpu_count()
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
    except OSError:
        pass
    return f"{model}, {cpus} logical CPUs, {platform.system()} {platform.release()}"


def commit():
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        return subprocess.run(["git", "-C", here, "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True).stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--csv", required=True, help="folder with evorec-experiments output")
    ap.add_argument("--out", required=True, help="folder for README.md and the PNGs")
    ap.add_argument("--gpu-note", default="not measured on this machine (no GPU here)",
                    help="line for the CUDA timing row")
    ap.add_argument("--gpu-timing", default=None,
                    help="timing.csv of a run on a GPU machine, rendered as its own table")
    ap.add_argument("--gpu-timing-source", default="A run of `evorec-experiments --only timing` on a GPU machine",
                    help="where --gpu-timing comes from (machine, commit, command)")
    ap.add_argument("--commit", default=None, help="commit the CSVs were made at (default: HEAD)")
    ap.add_argument("--machine", default=None,
                    help="the machine line for CSVs made elsewhere (default: this machine, worker count, CPU backend)")
    ap.add_argument("--command", default=None, help="the command line for CSVs made elsewhere (default: meta.json's)")
    ap.add_argument("--note", action="append", default=[], help="extra line for the header (repeatable)")
    ap.add_argument("--findings", default=None, help="Markdown file inserted after the header (a summary)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    meta_path = os.path.join(a.csv, "meta.json")
    meta = json.load(open(meta_path)) if os.path.exists(meta_path) else {}
    f3 = read_csv(os.path.join(a.csv, "fig3.csv"))
    f4 = read_csv(os.path.join(a.csv, "fig4.csv"))
    f5 = read_csv(os.path.join(a.csv, "fig5.csv"))
    rec = read_csv(os.path.join(a.csv, "recognition.csv"))
    tim = []
    if os.path.exists(os.path.join(a.csv, "timing.csv")):
        with open(os.path.join(a.csv, "timing.csv"), newline="") as f:
            tim = list(csv.DictReader(f))
    started = meta.get("started_utc")
    when = datetime.datetime.fromtimestamp(started, datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC") if started else "?"
    parts = ["# evorec: the paper's experiments reproduced\n\n",
             f"- Machine: {a.machine}.\n" if a.machine else
             f"- Machine: {machine()}; runs on {meta.get('workers', '?')} worker threads, one CPU thread "
             "each, CPU backend, field strategy (timing table: every backend).\n",
             f"- Commit: {a.commit or commit()}; run started {when}.\n",
             f"- Command: `{a.command or meta.get('command', '?')}`, then "
             f"`/usr/bin/python3 tools/experiments/report.py --csv {a.csv} --out {a.out}`.\n",
             f"- Planned sizes (before the time box): {meta.get('runs', '?')} runs per cell (Figs. 3–5), {meta.get('reps', '?')} repetitions "
             f"per object (recognition); rows: {meta.get('counts', {})}; wall time (s): "
             + ", ".join(f"{k} {v:.0f}" for k, v in meta.get("wall_s", {}).items()) + ".\n",
             "- Errors: RE in degrees, TE in mm at the model centroid (interface.md). Targets: 4000 surface "
             "samples of the model under a uniform random rotation and a shift up to ±0.1 m, then occlusion "
             "(points above a z percentile removed) or uniform noise per coordinate.\n",
             "- RE is taken up to each model's proper symmetries (mallet: 180° about its handle axis; boxes: "
             "180° about each axis; cube: all 24) so that an exact symmetric flip counts as 0°; the CSVs also "
             "hold the raw RE (re_raw_deg).\n",
             f"- Time box: {meta.get('minutes', 0)} min shared by the experiments (0 = none); each stops starting "
             f"runs at its share, so cells hold the first runs of the plan. Planned runs: {meta.get('planned', {})}.\n",
             *[f"- {n}\n" for n in a.note],
             "- Statistical tests at p < 0.01 on paired runs (same targets): Friedman with Dunn–Šidák "
             "post-hoc, and Wilcoxon signed-rank with Holm. `a < b` means a has the lower (better) errors.\n\n"]
    if a.findings:
        with open(a.findings) as f:
            parts.append(f.read().rstrip() + "\n\n")
    if f3:
        parts.append(fig3(f3, a.out))
    if f4:
        on_gpu = meta.get("backend") == "cuda"
        parts.append(fig4(f4, a.out, "one call on the GPU" if on_gpu else "one CPU thread"))
    if f5:
        parts.append(fig5(f5, f3, a.out))
    if rec:
        parts.append(recognition(rec, a.out, meta.get("recognition_points", "?")))
        parts.append(honest(rec))
    if tim:
        parts.append(timing(tim, a.out, None if a.gpu_timing else a.gpu_note))
    if a.gpu_timing:
        with open(a.gpu_timing, newline="") as f:
            parts.append(timing_gpu(list(csv.DictReader(f)), a.gpu_timing_source))
    with open(os.path.join(a.out, "README.md"), "w") as f:
        f.write("".join(parts))
    print(f"wrote {a.out}/README.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
