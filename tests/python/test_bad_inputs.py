"""Bad arrays, options and files: the CLI's messages and exit codes as evorec.Error subclasses."""

import numpy as np
import pytest

import evorec
from conftest import run_cli


@pytest.mark.parametrize("points, named", [
    (np.zeros((5, 2)), "shape (5, 2)"),
    (np.zeros(6), "shape (6,)"),
    (np.zeros((2, 3, 1)), "shape (2, 3, 1)"),
    (np.zeros((1, 4, 3)), "shape (1, 4, 3)"),  # one row is no image
    (np.zeros((2, 2, 2, 3)), "shape (2, 2, 2, 3)"),
    (np.zeros((5, 3), dtype=np.int64), "dtype int64"),
    (np.zeros((5, 3), dtype=np.float16), "dtype float16"),
])
def test_bad_points_are_value_errors_naming_them(db, points, named):
    with pytest.raises(ValueError, match=r"points: expected an \(N, 3\) or organized \(H, W, 3\) array") as e:
        evorec.recognize(db, points)
    assert named in str(e.value)
    assert isinstance(e.value, evorec.DataError) and e.value.exit_code == 65


def test_unknown_and_file_keywords_are_type_errors(db, scans):
    cloud = evorec.read_cloud(scans["target"])
    with pytest.raises(TypeError, match="unexpected keyword argument 'particle'"):
        evorec.recognize(db, cloud, particle=24)
    with pytest.raises(TypeError, match="'json' .*file option"):
        evorec.detect(db, cloud, json="out.json")
    with pytest.raises(TypeError, match="'device_loop' must be a bool"):
        evorec.recognize(db, cloud, device_loop=1)
    with pytest.raises(TypeError, match="ModelDatabase"):
        evorec.recognize(str(scans["models"]), cloud)


@pytest.mark.parametrize("command, options, flags", [
    ("recognize", {"particles": 2}, ["--particles", "2"]),
    ("recognize", {"backend": "tpu"}, ["--backend", "tpu"]),
    ("recognize", {"seed": -1}, ["--seed", "-1"]),
    ("recognize", {"particles": "many"}, ["--particles", "many"]),
    ("detect", {"min_score": 2}, ["--min-score", "2"]),
    ("detect", {"voxel": 0}, ["--voxel", "0"]),
    ("detect", {"method": "magic"}, ["--method", "magic"]),
])
def test_bad_options_carry_the_cli_message_and_code(db, scans, evorec_bin, command, options,
                                                    flags):
    source = "--target" if command == "recognize" else "--scene"
    cli = run_cli(evorec_bin, command, "--models", scans["models"], source, scans["target"],
                  *flags, check=False)
    with pytest.raises(evorec.Error) as e:
        getattr(evorec, command)(db, evorec.read_cloud(scans["target"]), **options)
    assert e.value.exit_code == cli.returncode == 64
    assert isinstance(e.value, evorec.UsageError) and isinstance(e.value, ValueError)
    assert f"error: {e.value}" in cli.stderr


def test_missing_and_broken_files(tmp_path, evorec_bin):
    missing = tmp_path / "nothing.pcd"
    with pytest.raises(evorec.NoInputError) as e:
        evorec.read_cloud(missing)
    assert e.value.exit_code == 66 and isinstance(e.value, OSError)
    cli = run_cli(evorec_bin, "info", missing, check=False)
    assert cli.returncode == 66 and f"error: {e.value}" in cli.stderr
    empty = tmp_path / "empty.pcd"
    empty.write_bytes(b"")
    with pytest.raises(evorec.DataError, match="empty file"):
        evorec.read_cloud(empty)
    with pytest.raises(evorec.NoInputError):
        evorec.ModelDatabase(tmp_path / "no-models")


def test_empty_and_non_finite_scans(db):
    nan = np.full((50, 3), np.nan)
    with pytest.raises(evorec.DataError, match="target has 0 finite points"):
        evorec.recognize(db, nan, backend="cpu", swarms=1, generations=5)
    result = evorec.detect(db, np.zeros((0, 3)), backend="cpu", method="pso")
    assert result.detections == [] and result.input["points"] == 0
    assert any("no usable points" in w for w in result.warnings), result.warnings
