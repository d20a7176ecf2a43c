"""The Ray recipe (evorec.ray_batch) on a local 2-worker Ray cluster gives evorec batch's
results, resumes, and fails a bad scan alone. Skipped where ray is not installed."""

import json

import pytest

ray = pytest.importorskip("ray", reason="ray is not installed (pip install ray): the Ray "
                                        "recipe evorec.ray_batch is not tested here")
from ray.cluster_utils import Cluster  # noqa: E402

from conftest import run_cli, without_timing  # noqa: E402
from evorec import manifest, ray_batch  # noqa: E402


@pytest.fixture(scope="module")
def cluster():
    """A head and one more node, one CPU each: two workers, two scans at once."""
    node = {"num_cpus": 1, "object_store_memory": 100 * 1024 * 1024}  # results are small
    c = Cluster(initialize_head=True, head_node_args=node)
    c.add_node(**node)
    ray.init(address=c.address, log_to_driver=False)
    yield c
    ray.shutdown()
    c.shutdown()


@pytest.fixture
def scan_manifest(scans, tmp_path):
    lines = [
        {"scan": str(scans["target"]), "command": "recognize", "id": "mug", "backend": "cpu",
         "seed": 4, "swarms": 1, "generations": 40, "covering": 0},
        {"scan": str(scans["clutter"]), "id": "clutter", "backend": "cpu", "method": "pso",
         "seed": 2, "max-instances": 2},
        {"scan": "missing.pcd", "command": "recognize", "backend": "cpu"},
    ]
    path = tmp_path / "scans.jsonl"
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    return path


def test_same_results_as_evorec_batch(cluster, scans, scan_manifest, evorec_bin, tmp_path):
    single, spread = tmp_path / "batch", tmp_path / "ray"
    batch = run_cli(evorec_bin, "batch", "--manifest", scan_manifest, "--out", single,
                    "--models", scans["models"], check=False)
    assert batch.returncode == 66, batch.stderr  # the missing scan, alone
    lines = []
    code = ray_batch.run(scan_manifest, spread, models=str(scans["models"]), log=lines.append)
    assert code == 66 and "missing (line 3, exit 66)" in lines[-1]
    for name in ("mug", "clutter"):
        a = json.loads((single / f"{name}.json").read_text())
        b = json.loads((spread / f"{name}.json").read_text())
        assert without_timing(b) == without_timing(a)
    assert json.loads((spread / "mug.json").read_text())["detections"][0]["model"] == "mug"
    assert not (spread / "missing.json").exists()
    assert "error: " in (spread / "missing.log").read_text()
    assert "cannot" in (single / "missing.log").read_text() or "missing" in (
        single / "missing.log").read_text()

    # A rerun runs only the scan without a result, and rewrites nothing finished.
    stamp = (spread / "mug.json").stat().st_mtime_ns
    lines.clear()
    assert ray_batch.run(scan_manifest, spread, models=str(scans["models"]),
                         log=lines.append) == 66
    assert "3 scans, 2 already done, 1 to run" in lines[0]
    assert (spread / "mug.json").stat().st_mtime_ns == stamp


def test_bad_manifests_name_the_line(tmp_path):
    path = tmp_path / "bad.jsonl"
    for text, message in [("{\"scan\": 1}\n", 'missing "scan"'), ("[1]\n", "JSON object"),
                          ('{"scan": "a.pcd", "command": "x"}\n', '"command"'),
                          ('{"scan": "a.pcd", "json": "o"}\n', "set by batch"),
                          ('{"scan": "a.pcd"}\n', "no model database")]:
        path.write_text(text)
        with pytest.raises(ValueError, match=message) as e:
            manifest.read_manifest(path)
        assert str(e.value).startswith(f"{path}:1: ") and e.value.exit_code == 65
    assert ray_batch.main(["--manifest", str(tmp_path / "none.jsonl"), "--out",
                           str(tmp_path / "o")]) == 66
