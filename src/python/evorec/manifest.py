"""The JSON-lines manifest of ``evorec batch`` (interface.md): one scan per line,
``{"scan": PATH, "command": "detect"|"recognize", "id": NAME, "models": DIR, ...options}``,
paths relative to the manifest's folder, the result named DIR/<id>.json (id: the scan's file
stem unless given). Read with the same checks as ``evorec batch``; errors are DataError naming
FILE:LINE."""

import json
import os
import pathlib
import re
from dataclasses import dataclass, field

from ._errors import DataError, NoInputError

_ID = re.compile(r"[A-Za-z0-9._-]{1,200}")
_SET_BY_BATCH = ("json", "scene", "target")


@dataclass
class Scan:
    line: int
    id: str
    command: str
    scan: str
    models: str
    options: dict = field(default_factory=dict)  # the command's options, as keyword arguments


def _resolve(base, path):
    return path if path == "-" or os.path.isabs(path) else os.path.normpath(base / path)


def _parse(text, where, base, models):
    try:
        j = json.loads(text)
    except json.JSONDecodeError as e:
        raise DataError(f"{where}not JSON ({e})") from None
    if not isinstance(j, dict):
        raise DataError(f"{where}expected a JSON object per line")
    if not isinstance(j.get("scan"), str):
        raise DataError(f'{where}missing "scan" (the scan\'s path, a string)')
    command = j.get("command", "detect")
    if command not in ("detect", "recognize"):
        raise DataError(f'{where}"command": expected "detect" or "recognize"')
    scan_id = j["id"] if isinstance(j.get("id"), str) else pathlib.Path(j["scan"]).stem
    if not _ID.fullmatch(scan_id) or scan_id.startswith("."):
        raise DataError(f'{where}result name "{scan_id}": expected letters, digits, \'.\', '
                        f'\'_\', \'-\' (set "id")')
    options = {}
    for key, value in j.items():
        if key in ("scan", "command", "id"):
            continue
        if key in _SET_BY_BATCH:
            raise DataError(f'{where}"{key}" is set by batch')
        if key == "models":
            if not isinstance(value, str):
                raise DataError(f'{where}"models": expected a path')
            models = _resolve(base, value)
        elif isinstance(value, (bool, str, int, float)):
            options[key.replace("-", "_")] = value
        else:
            raise DataError(f'{where}"{key}": expected a string, a number or a boolean')
    if not models:
        raise DataError(f'{where}no model database: set "models" or --models')
    return Scan(0, scan_id, command, _resolve(base, j["scan"]), models, options)


def read_manifest(path, models=None):
    """The scans of the manifest at ``path`` (``models``: the database of lines naming none)."""
    try:
        lines = pathlib.Path(path).read_text().splitlines()
    except OSError as e:
        raise NoInputError(f"--manifest {path}: cannot open ({e.strerror})") from None
    base = pathlib.Path(path).absolute().parent
    scans, line_of = [], {}
    for number, text in enumerate(lines, start=1):
        if not text.strip():
            continue
        scan = _parse(text, f"{path}:{number}: ", base, models)
        scan.line = number
        if scan.id in line_of:
            raise DataError(f'{path}:{number}: result name "{scan.id}" is also line '
                            f'{line_of[scan.id]}\'s (set "id")')
        line_of[scan.id] = number
        scans.append(scan)
    if not scans:
        raise DataError(f"--manifest {path}: no scans")
    return scans
