"""evorec.recognize / evorec.detect give the CLI's results on the same seeded scans."""

import numpy as np

import evorec
from conftest import cli_json, without_timing

# Smaller than the defaults (the suite runs in CI) but the same on both sides.
RECOGNIZE = {"backend": "cpu", "seed": 7, "swarms": 2, "generations": 45}
DETECT = {"backend": "cpu", "seed": 5, "method": "pso", "max_instances": 3}
# For the runs that compare the forms of the points: the search and one ICP, no multi-start.
LIGHT = {**RECOGNIZE, "swarms": 1, "covering": 0, "multistart_step": 0}


def flags(options):
    out = []
    for k, v in options.items():
        out += [f"--{k.replace('_', '-')}", str(v)]
    return out


def test_database(db, scans):
    assert len(db) == 10 and "mug" in db.names
    assert db.path == str(scans["models"])


def test_recognize_matches_cli(db, scans, evorec_bin):
    cli = cli_json(evorec_bin, "recognize", "--models", scans["models"], "--target",
                   scans["target"], *flags(RECOGNIZE))
    result = evorec.recognize(db, evorec.read_cloud(scans["target"]), **RECOGNIZE)
    assert without_timing(result.json) == without_timing(cli)
    best = result.detections[0]
    assert best.model == "mug" and result.status == "ok" and result.seed == 7
    assert best.R.shape == (3, 3) and best.t.shape == (3,) and best.T.shape == (4, 4)
    assert np.allclose(best.R @ best.R.T, np.eye(3), atol=1e-9)
    assert np.array_equal(best.R.ravel(), cli["detections"][0]["R"])
    assert np.array_equal(best.T[:3, 3], best.t)
    assert 0 <= best.score <= 1 and best.fitness == cli["detections"][0]["fitness"]
    assert best.ambiguous == cli["detections"][0]["ambiguous"]  # every JSON field is there
    assert [c.model for c in result.candidates] == [c["model"] for c in cli["candidates"]]


def test_numpy_points_float32_float64_and_open3d_like(db, scans, evorec_bin):
    cloud = evorec.read_cloud(scans["target"])
    points = cloud.points
    assert points.dtype == np.float64 and points.shape == (len(cloud), 3)
    cli = cli_json(evorec_bin, "recognize", "--models", scans["models"], "--target",
                   scans["target"], *flags(LIGHT))

    class PointCloud:  # what open3d.geometry.PointCloud offers: .points, convertible to (N, 3)
        def __init__(self, p):
            self.points = [tuple(row) for row in p]

    for given in (points, points.astype(np.float32), np.asfortranarray(points),
                  PointCloud(points)):
        result = evorec.recognize(db, given, **LIGHT)
        got = without_timing(result.json)
        # The scan's points were float32 in the file, so every form holds the same numbers.
        assert got["detections"] == cli["detections"]
        assert got["candidates"] == cli["candidates"]


def test_detect_matches_cli(db, scans, evorec_bin):
    cli = cli_json(evorec_bin, "detect", "--models", scans["models"], "--scene",
                   scans["clutter"], *flags(DETECT))
    result = evorec.detect(db, evorec.read_cloud(scans["clutter"]), **DETECT)
    assert without_timing(result.json) == without_timing(cli)
    assert len(result.detections) >= 2
    for d in result.detections:
        assert d.R.shape == (3, 3) and d.t.shape == (3,)
        assert isinstance(d.scene_points, int) and 0 <= d.clutter_fraction <= 1


def test_flags_and_lists(db, scans):
    cloud = evorec.read_cloud(scans["clutter"])
    lo = cloud.points.min(axis=0) - 1
    hi = cloud.points.max(axis=0) + 1
    a = evorec.detect(db, cloud, crop=[*lo, *hi], remove_plane=False, **DETECT)
    b = evorec.detect(db, cloud, **DETECT)
    assert without_timing(a.json)["detections"] == without_timing(b.json)["detections"]
    empty = evorec.detect(db, cloud, crop=(9, 9, 9, 10, 10, 10), **DETECT)
    assert empty.detections == [] and empty.status == "ok"
