"""evorec: recognize known objects in 3D scans and tell their 6-DoF pose.

    db = evorec.ModelDatabase("scenes/models")
    result = evorec.recognize(db, points, seed=1)   # points: (N, 3) float32/float64
    best = result.detections[0]; best.model, best.R, best.t, best.score
    result = evorec.detect(db, evorec.read_cloud("scan.pcd"), remove_plane=True)

An organized scan (a depth camera's PCD; ``cloud.grid`` is its (height, width)) keeps its
image grid, so detect filters its depth as ``evorec detect`` does (``depth_filter=False``: off).

The options are the CLI's flags (``--time-budget-ms`` is ``time_budget_ms=``); results carry
every field of the CLI's result JSON (``result.json``). Errors are evorec.Error subclasses with
the CLI's message and exit code. The GIL is released while a run works (one run at a time per
process; other Python threads go on).
"""

import json as _json

import numpy as _np

from . import _evorec
from ._errors import (CantCreateError, DataError, Error, InternalError, InterruptedRun,
                      NoInputError, ResourceError, UnavailableError, UsageError, WriteError)
from ._evorec import Cloud, ModelDatabase, read_cloud
from ._result import Detection, Result

__version__ = _evorec.__version__
__all__ = ["ModelDatabase", "Cloud", "read_cloud", "recognize", "detect", "Result", "Detection",
           "Error", "UsageError", "DataError", "NoInputError", "UnavailableError", "InternalError",
           "CantCreateError", "WriteError", "ResourceError", "InterruptedRun"]


def _as_cloud(points):
    """An evorec.Cloud, an (N, 3) float array or an organized (H, W, 3) one (``cloud.grid``),
    or anything with a ``points`` attribute that converts to one (an
    open3d.geometry.PointCloud: open3d itself is not needed)."""
    if isinstance(points, Cloud):
        return points
    if not isinstance(points, _np.ndarray) and hasattr(points, "points"):
        points = points.points
    if not isinstance(points, _np.ndarray):
        points = _np.asarray(points)
    return Cloud(_np.ascontiguousarray(points))


def _check_db(db):
    if not isinstance(db, ModelDatabase):
        raise TypeError(f"db: expected an evorec.ModelDatabase, got {type(db).__name__}")


def recognize(db, points, **options):
    """Which of ``db``'s models ``points`` show, and in which pose (``evorec recognize``)."""
    _check_db(db)
    text = _evorec.recognize(db, _as_cloud(points), options)
    return Result(_json.loads(text), text)


def detect(db, points, **options):
    """Every known object, every instance, in the scan ``points`` (``evorec detect``)."""
    _check_db(db)
    text = _evorec.detect(db, _as_cloud(points), options)
    return Result(_json.loads(text), text)
