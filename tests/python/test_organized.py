"""Organized scans (a depth camera's PCD): evorec.read_cloud keeps the image grid, and
evorec.detect then filters the depth as `evorec detect` does (flying pixels dropped, depth
smoothed along the rays); an unorganized cloud is never filtered."""

import numpy as np
import pytest

import evorec
from conftest import cli_json, without_timing
from test_api import flags

# Light but real: the swarms alone, two instances at most, a 4 mm voxel grid after the filters.
OPTIONS = {"backend": "cpu", "seed": 3, "method": "pso", "max_instances": 2, "voxel": 0.004,
           "remove_plane": True}


def cli_detect(evorec_bin, scans, scene, *extra):
    args = ["detect", "--models", scans["models"], "--scene", scene, *extra]
    for k, v in OPTIONS.items():
        args += [f"--{k.replace('_', '-')}"] if v is True else flags({k: v})
    return cli_json(evorec_bin, *args)


@pytest.fixture(scope="module")
def cli_filtered(evorec_bin, scans, depth_pile):
    """`evorec detect` on the depth pile with its defaults: the depth filter on."""
    return cli_detect(evorec_bin, scans, depth_pile)


def same_run(a, b):
    """What the scene and the detections were, whatever the cloud's name and warnings."""
    return all(a[k] == b[k] for k in ("input", "search", "detections", "candidates"))


def test_read_cloud_keeps_the_grid_of_an_organized_file_only(scans, depth_pile):
    cloud = evorec.read_cloud(depth_pile)
    assert cloud.grid == (480, 640) and len(cloud) == 480 * 640
    assert cloud.viewpoint is not None and "organized 640 x 480" in repr(cloud)
    image = cloud.points.reshape(*cloud.grid, 3)  # NaN where nothing returned
    assert np.isnan(image).any() and np.isfinite(image).any()
    assert evorec.Cloud(image).grid == (480, 640)
    assert evorec.Cloud(image.astype(np.float32)).grid == (480, 640)
    assert evorec.Cloud(cloud.points).grid is None
    assert evorec.read_cloud(scans["target"]).grid is None  # a PCD of HEIGHT 1


def test_detect_on_an_organized_scan_filters_as_the_cli_does(db, depth_pile, cli_filtered):
    cli = cli_filtered
    assert cli["input"]["dropped_flying"] > 0
    cloud = evorec.read_cloud(depth_pile)
    result = evorec.detect(db, cloud, **OPTIONS)
    assert without_timing(result.json) == without_timing(cli)
    assert result.detections  # a run that found something, not only an empty scene
    # The same image as an (H, W, 3) array, with the file's viewpoint given.
    image = evorec.Cloud(cloud.points.reshape(*cloud.grid, 3))
    assert same_run(evorec.detect(db, image, viewpoint=cloud.viewpoint, **OPTIONS).json, cli)


def test_no_depth_filter_and_unorganized_clouds_are_not_filtered(db, scans, depth_pile,
                                                                   evorec_bin, cli_filtered):
    cli = cli_detect(evorec_bin, scans, depth_pile, "--no-depth-filter")
    assert cli["input"]["dropped_flying"] == 0
    cloud = evorec.read_cloud(depth_pile)
    off = evorec.detect(db, cloud, depth_filter=False, **OPTIONS)
    assert without_timing(off.json) == without_timing(cli)
    # The filter did something: the flying pixels are gone from the scene the stages see.
    assert cli_filtered["search"]["scene_points"] != off.search["scene_points"]
    # The same points without their grid: untouched by the filters, as with them off.
    flat = evorec.detect(db, cloud.points, viewpoint=cloud.viewpoint, **OPTIONS)
    assert same_run(flat.json, off.json)
    # An unorganized scan is the same whatever the flag says.
    clutter = evorec.read_cloud(scans["clutter"])
    a = evorec.detect(db, clutter, depth_filter=True, **OPTIONS)
    b = evorec.detect(db, clutter, depth_filter=False, **OPTIONS)
    assert without_timing(a.json) == without_timing(b.json)
