"""Fixtures of the Python package's tests: the package (installed, else the build tree's
build/python), the CLI binaries of the build tree, and seeded scans made by evorec-scene."""

import json
import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("EVOREC_BUILD_DIR", ROOT / "build"))

try:
    import evorec  # noqa: F401  (an installed package, or PYTHONPATH=build/python)
except ImportError:
    sys.path.insert(0, str(BUILD / "python"))
    import evorec  # noqa: F401


def pytest_report_header(config):
    return f"evorec {evorec.__version__} from {pathlib.Path(evorec.__file__).parent}; CLI in {BUILD}"


def _binary(name):
    path = BUILD / ("src/cli" if name == "evorec" else "tools/scene") / name
    if not path.exists():
        pytest.skip(f"{path} is not built (set EVOREC_BUILD_DIR)")
    return str(path)


@pytest.fixture(scope="session")
def evorec_bin():
    return _binary("evorec")


def run_cli(evorec_bin, *args, check=True):
    """Runs `evorec ARGS...`; returns the CompletedProcess (stdout, stderr as text)."""
    p = subprocess.run([evorec_bin, *map(str, args)], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"evorec {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
    return p


def cli_json(evorec_bin, *args):
    return json.loads(run_cli(evorec_bin, *args).stdout)


@pytest.fixture(scope="session")
def scans(tmp_path_factory):
    """The built-in models, a seeded mug target (1 mm noise, 20 % occluded) and a seeded
    3-object clutter scene."""
    scene_bin = _binary("evorec-scene")
    d = tmp_path_factory.mktemp("scans")
    models, target, clutter = d / "models", d / "mug.pcd", d / "clutter.pcd"
    subprocess.run([scene_bin, "models", "--out", models], check=True, capture_output=True)
    subprocess.run([scene_bin, "target", "--models", models, "--model", "mug", "--out", target,
                    "--truth", d / "mug.json", "--seed", "3", "--noise", "0.001",
                    "--occlusion", "0.2"], check=True, capture_output=True)
    subprocess.run([scene_bin, "clutter", "--models", models, "--objects", "3", "--out", clutter,
                    "--truth", d / "clutter.json", "--seed", "2"], check=True, capture_output=True)
    return {"dir": d, "models": models, "target": target, "clutter": clutter}


@pytest.fixture(scope="session")
def depth_pile(scans):
    """A seeded pile of 3 built-in models seen by the depth camera: an organized 640 x 480 PCD
    (NaN where nothing returned, the viewpoint in its header), flying pixels at its depth edges."""
    path = scans["dir"] / "pile_depth.pcd"
    subprocess.run([_binary("evorec-scene"), "pile", "--models", scans["models"], "--objects", "3",
                    "--sensor", "depth-camera", "--seed", "4", "--out", path, "--truth",
                    scans["dir"] / "pile_depth.json"], check=True, capture_output=True)
    return path


@pytest.fixture(scope="session")
def db(scans):
    return evorec.ModelDatabase(scans["models"])


def without_timing(result_json):
    """A result JSON without what differs from run to run (the wall times)."""
    return {k: v for k, v in result_json.items() if k != "timing_ms"}
