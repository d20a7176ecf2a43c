"""Spread an ``evorec batch`` manifest over a Ray cluster: one Ray task per scan.

    python -m evorec.ray_batch --manifest scans.jsonl --out results [--models DIR]
                               [--address auto|HOST:PORT|ray://HOST:10001]
                               [--cpus-per-scan 1] [--gpus-per-scan 1]

The manifest is ``evorec batch``'s (evorec.manifest): one JSON object per line, options as the
command's flags (``{"scan": "a.pcd", "command": "recognize", "backend": "cuda", "seed": 2}``).
Each scan runs evorec.recognize / evorec.detect in a Ray task on a worker (which needs the
evorec package installed and the scans and model folders at the same paths: a shared file
system); a scan with ``"backend": "cuda"`` asks Ray for ``--gpus-per-scan`` GPUs, the others for
none. Results are written by this driver as each task finishes, as ``evorec batch`` writes them:
DIR/<id>.json (the CLI's result JSON, written atomically) and DIR/<id>.log (its warnings, or
its error). A rerun skips every scan whose result exists, so an interrupted run loses nothing
finished; a bad scan fails alone, and the exit code is the first failure's (interface.md).
Without --address a local Ray instance is started (``ray.init()``); ``--address auto`` joins the
cluster started by ``ray start`` on this machine. Needs ``pip install ray``.
"""

import argparse
import os
import pathlib
import sys

from . import manifest as _manifest
from ._errors import Error

_DATABASES = {}  # per worker process: a database is loaded once for all its scans


def _run_scan(scan):
    """On a worker: ("ok", JSON text, warnings) or ("error", exit code, message)."""
    import evorec

    try:
        if scan.models not in _DATABASES:
            _DATABASES[scan.models] = evorec.ModelDatabase(scan.models)
        cloud = evorec.read_cloud(scan.scan)
        run = evorec.recognize if scan.command == "recognize" else evorec.detect
        result = run(_DATABASES[scan.models], cloud, **scan.options)
    except evorec.Error as e:
        return ("error", e.exit_code, str(e))
    except TypeError as e:  # an option the command does not take
        return ("error", 64, str(e))
    return ("ok", result.json_text, result.warnings)


def _write_atomic(path, text):
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _record(out, scan, outcome):
    """Writes a finished scan's files; returns its exit code (0: done)."""
    if outcome[0] == "ok":
        _, text, warnings = outcome
        _write_atomic(out / f"{scan.id}.log", "".join(f"warning: {w}\n" for w in warnings))
        _write_atomic(out / f"{scan.id}.json", text)
        return 0
    _, code, message = outcome
    _write_atomic(out / f"{scan.id}.log", f"error: {message}\n")
    return code


def run(manifest, out, models=None, address=None, cpus_per_scan=1, gpus_per_scan=1,
        log=lambda line: print(line, file=sys.stderr)):
    """Runs every scan of ``manifest`` without a result in ``out``; returns the exit code (0,
    or the first failed scan's). Uses the Ray instance already initialised, if any."""
    import ray

    scans = _manifest.read_manifest(manifest, models)
    out = pathlib.Path(out)
    out.mkdir(parents=True, exist_ok=True)
    todo = [s for s in scans if not (out / f"{s.id}.json").exists()]
    log(f"ray_batch: {len(scans)} scans, {len(scans) - len(todo)} already done, "
        f"{len(todo)} to run")
    if todo and not ray.is_initialized():
        ray.init(address=address, log_to_driver=False)
    task = ray.remote(_run_scan)
    pending = {}
    for s in todo:
        gpus = gpus_per_scan if s.options.get("backend") == "cuda" else 0
        pending[task.options(num_cpus=cpus_per_scan, num_gpus=gpus).remote(s)] = s
    failed = []
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            s = pending.pop(ref)
            code = _record(out, s, ray.get(ref))
            done = len(todo) - len(pending)
            log(f"ray_batch: [{done}/{len(todo)}] {s.id}: " + ("done" if code == 0 else f"exit {code}"))
            if code:
                failed.append((s, code))
    if not failed:
        return 0
    names = ", ".join(f"{s.id} (line {s.line}, exit {c})" for s, c in failed)
    log(f"error: ray_batch: {len(failed)} of {len(todo)} scans failed: {names}; each one's "
        f"error is in {out}/<name>.log, and a rerun runs only the scans without a result")
    return failed[0][1]


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m evorec.ray_batch", description=__doc__.split("\n\n")[0])
    p.add_argument("--manifest", required=True, help="JSON lines, as for evorec batch")
    p.add_argument("--out", required=True, help="folder for NAME.json and NAME.log")
    p.add_argument("--models", help="model database for lines that name none")
    p.add_argument("--address", help="Ray cluster address (default: start a local one)")
    p.add_argument("--cpus-per-scan", type=float, default=1)
    p.add_argument("--gpus-per-scan", type=float, default=1, help="for scans with backend cuda")
    a = p.parse_args(argv)
    try:
        return run(a.manifest, a.out, a.models, a.address, a.cpus_per_scan, a.gpus_per_scan)
    except Error as e:
        print(f"error: {e}", file=sys.stderr)
        return e.exit_code
    except ImportError as e:
        print(f"error: {e}: the Ray recipe needs ray (pip install ray)", file=sys.stderr)
        return 69


if __name__ == "__main__":
    sys.exit(main())
