#!/usr/bin/python3
"""evorec render --html in a real headless browser (Debian's chromium + chromium-driver, through
python3-selenium): the page loads without console errors, draws the scan and the detection,
holds the expected number of objects, and a candidate's toggle draws it.
Usage: viewer_browser_test.py EVOREC EVOREC_SCENE   (exit 77, a skip, without the browser)."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

SKIP = 77


def main():
    evorec, scene_bin = sys.argv[1], sys.argv[2]
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
        from selenium.webdriver.common.by import By
    except ImportError as e:
        print(f"skip: python3-selenium is not installed ({e})")
        return SKIP
    chromium = shutil.which("chromium") or "/usr/bin/chromium"
    driver_bin = shutil.which("chromedriver") or "/usr/bin/chromedriver"
    if not (os.path.exists(chromium) and os.path.exists(driver_bin)):
        print("skip: chromium and chromium-driver are not installed")
        return SKIP
    tmp = tempfile.mkdtemp(prefix="evorec_viewer_")
    try:
        return run(evorec, scene_bin, tmp, chromium, driver_bin, webdriver, Service, By)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def check(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr}")


def run(evorec, scene_bin, tmp, chromium, driver_bin, webdriver, Service, By):
    models = os.path.join(tmp, "models")
    check([scene_bin, "-q", "models", "--out", models])
    target, truth = os.path.join(tmp, "target.pcd"), os.path.join(tmp, "truth.json")
    check([scene_bin, "-q", "target", "--models", models, "--model", "mug", "--seed", "1",
           "--out", target, "--truth", truth])
    obj = json.load(open(truth))["objects"][0]
    det = {"model": "mug", "score": 0.95, "R": obj["R"], "t": obj["t"]}
    cands = [dict(det), {"model": "horse", "score": 0.3, "R": obj["R"], "t": obj["t"]},
             {"model": "box_cube", "score": 0.2, "R": obj["R"], "t": [v + 0.05 for v in obj["t"]]}]
    result = os.path.join(tmp, "result.json")
    json.dump({"command": "recognize", "status": "ok", "models": models, "detections": [det],
               "candidates": cands}, open(result, "w"))
    html = os.path.join(tmp, "viewer.html")
    check([evorec, "-q", "render", "--scene", target, "--result", result, "--html", html])

    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=800,600",
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(driver_bin), options=options)
    try:
        driver.get("file://" + html)
        state = wait_for(driver, "return window.evorec && (window.evorec.ready || window.evorec.error)"
                                 " ? window.evorec : null")
        errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
        failures = []
        if errors:
            failures.append(f"console errors: {errors}")
        if state.get("error"):
            failures.append(f"the page failed: {state['error']}")
        # The scan, the detection and the two candidates that are not the detection.
        expected = {"detections": 1, "candidates": 2, "drawn": 4}
        for key, want in expected.items():
            if state.get(key) != want:
                failures.append(f"{key}: expected {want}, found {state.get(key)}")
        if state.get("calls", 0) < 2:  # the scan and the detection; candidates start hidden
            failures.append(f"draw calls: expected >= 2, found {state.get('calls')}")
        boxes = driver.find_elements(By.CSS_SELECTOR, "#toggles input[type=checkbox]")
        if len(boxes) != 4:
            failures.append(f"toggles: expected 4, found {len(boxes)}")
        else:
            before = state.get("calls", 0)
            boxes[2].click()  # the first candidate
            after = wait_for(driver, f"return window.evorec.calls > {before} ? window.evorec.calls : null")
            if not after:
                failures.append("toggling a candidate drew nothing more")
        print(json.dumps(state))
        for f in failures:
            print("FAIL:", f)
        return 1 if failures else 0
    finally:
        driver.quit()


def wait_for(driver, script, timeout=60):
    end = time.time() + timeout
    while time.time() < end:
        value = driver.execute_script(script)
        if value:
            return value
        time.sleep(0.2)
    return {}


if __name__ == "__main__":
    sys.exit(main())
