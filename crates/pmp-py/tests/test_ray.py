"""The distributed path: examples/reachability_ray.py run as a user runs it, on a small map
(two local Ray workers, 1000 targets), gives the map of one single-process `pmp.reach` call,
bit for bit: each target's gesture is its own, wherever it runs."""

import importlib.util
import subprocess
import sys

import numpy as np
import pytest

import pmp

# scripts/test-python.sh installs ray; elsewhere (no wheel for this Python, or not installed)
# the test says why it did not run.
pytest.importorskip("ray", reason="ray is not installed (scripts/test-python.sh installs it)")

GRID, ORIENTATIONS, LIMIT, CHUNK, ATTEMPTS = 8, 8, 1000, 250, 4


def example(root):
    path = root / "crates" / "pmp-py" / "examples" / "reachability_ray.py"
    spec = importlib.util.spec_from_file_location("reachability_ray", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return path, module


def test_ray_map_equals_the_single_process_map(root, tmp_path):
    path, module = example(root)
    out = tmp_path / "map.npz"
    # The example's own command line: 4 tasks of 250 targets on 2 workers.
    subprocess.run([sys.executable, str(path), "--grid", str(GRID), "--orientations", str(ORIENTATIONS),
                    "--limit", str(LIMIT), "--chunk", str(CHUNK), "--attempts", str(ATTEMPTS), "--workers", "2",
                    "--out", str(out)], check=True, timeout=600)
    saved = np.load(out)
    grid, positions, rotations, index = module.targets(GRID, ORIENTATIONS, LIMIT)
    assert len(index) == LIMIT
    np.testing.assert_array_equal(saved["index"], index)
    np.testing.assert_array_equal(saved["positions"], grid)
    chain = pmp.Robot.from_urdf(root / "robots" / "panda.urdf").chain("panda_link8")
    single = pmp.reach(chain, positions[index], rotations[index], attempts=ATTEMPTS, threads=2)
    np.testing.assert_array_equal(saved["reached"], single["reached"])
    np.testing.assert_array_equal(saved["q"], single["q"])
    fraction = module.fraction_reached(single["reached"], index, len(grid), ORIENTATIONS)
    np.testing.assert_array_equal(saved["fraction"], fraction)
    # A map with both outcomes: reached targets and honest misses.
    assert 0 < single["reached"].sum() < LIMIT
