"""The GIL is released while a run works: another Python thread keeps running meanwhile."""

import threading
import time

import evorec


def test_other_threads_run_during_a_run(db, scans):
    cloud = evorec.read_cloud(scans["clutter"])
    window = {}

    def work():
        window["start"] = time.perf_counter()
        window["result"] = evorec.detect(db, cloud, backend="cpu", method="pso", seed=3)
        window["end"] = time.perf_counter()

    worker = threading.Thread(target=work)
    stamps = []
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    assert window["result"].status == "ok"
    start, end = window["start"], window["end"]
    assert end - start > 0.2, "the run was too short to tell"
    # With the GIL held for the whole run this thread would get no turn between its start and
    # end: one gap as long as the run. Released, it wakes every millisecond or so.
    inside = [start] + [t for t in stamps if start < t < end] + [end]
    gap = max(b - a for a, b in zip(inside, inside[1:]))
    assert len(inside) > 12 and gap < 0.5 * (end - start), (
        f"{len(inside) - 2} turns in a {end - start:.2f} s run, longest gap {gap:.3f} s")
