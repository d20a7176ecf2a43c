#!/usr/bin/env bash
# CI's check of the Python package as a user installs it: `pip install .` into a fresh virtual
# environment (scikit-build-core from PyPI, Debian's pybind11), then tests/python against the
# installed package (its pip-only part: the Ray recipe's test, with ray from PyPI, on a local
# 2-worker cluster; and a few of the others).
# Run after tools/run_tests.sh: the tests call build/'s CLI, and with CCACHE_DIR / the compiler
# launchers of .ci/run the wheel's build reuses build/'s objects (build-pip/ has build/'s depth,
# so ccache's base-relative paths match).
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${EVOREC_VENV:-build-venv}
t0=$(date +%s)
rm -rf "$venv"
# Debian's interpreter (not whatever python3 is first on PATH), with its numpy and pytest.
/usr/bin/python3 -m venv --system-site-packages "$venv"
"$venv/bin/pip" install -q ray
t1=$(date +%s)
echo "ci_python: ray installed in $((t1 - t0)) s"
# build/'s compilers by path (ccache keys on the compiler; pip's build may find another name of
# the same g++), and build/'s generator (ccache's relative paths depend on the working folder).
compiler() { sed -n "s/^CMAKE_$1_COMPILER:[A-Z]*=//p" build/CMakeCache.txt; }
ccache -z >/dev/null 2>&1 || true
CMAKE_GENERATOR="Unix Makefiles" CMAKE_BUILD_PARALLEL_LEVEL="$(nproc)" \
  "$venv/bin/pip" install -q --config-settings=build-dir=build-pip \
  --config-settings=cmake.define.CMAKE_CXX_COMPILER="$(compiler CXX)" \
  --config-settings=cmake.define.CMAKE_C_COMPILER="$(compiler C)" .
t2=$(date +%s)
echo "ci_python: pip install . took $((t2 - t1)) s"
ccache -s 2>/dev/null | grep -E "Hits|Misses" || true
# ctest already ran all of tests/python on build/python (the same sources and objects): here the
# Ray recipe (its workers import the installed package), the error mapping and one CLI match.
EVOREC_BUILD_DIR="$PWD/build" "$venv/bin/python" -m pytest -q -p no:cacheprovider -rs \
  tests/python/test_ray_batch.py tests/python/test_bad_inputs.py \
  tests/python/test_api.py::test_recognize_matches_cli
echo "ci_python: tests/python against the installed package took $(( $(date +%s) - t2 )) s"
