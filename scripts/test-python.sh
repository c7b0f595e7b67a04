#!/usr/bin/env bash
# The Python suite: a throw-away venv under target/, pmp installed into it by pip (maturin is its
# PEP 517 build backend: a release build of crates/pmp-py), then pytest on crates/pmp-py/tests.
# The tests compare the bindings with the `pmp` command line, which they build first (after
# `cargo test --workspace`, a no-op) unless $PMP_CLI names one. mujoco is for tests/test_mujoco.py
# (a 53 MB install, ~20 s from PyPI; the test itself runs in ~2 s).
set -euo pipefail
cd "$(dirname "$0")/.."
venv=target/py-venv
python3 -m venv "$venv"
# pin (Pinocchio) and example-robot-data are test_dynamics.py's reference (rnea on their robots),
# mujoco test_mujoco.py's physics (a Panda following pmp's gestures); their wheels install in
# under a minute. ray runs examples/reachability_ray.py in test_ray.py (two local workers, 1000
# targets): its wheel (cp311, manylinux x86_64) adds RAY_INSTALL to the install, the test RAY_TEST.
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check ./crates/pmp-py pytest numpy pin example-robot-data mujoco ray
# pytest exits with 5 when it collects no test: under `set -e` that fails the run, as it should.
"$venv/bin/python" -m pytest -q crates/pmp-py/tests
