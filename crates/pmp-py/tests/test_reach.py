"""pmp.reach: the same postures as `pmp reach`, the reported errors checked against forward
kinematics, the GIL released during the batch (counted), chunking and progress, and the error
paths."""

import json
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import pmp


def rotation_angle(a, b):
    c = (np.trace(a.T @ b) - 1) / 2
    return np.arccos(np.clip(c, -1, 1))


@pytest.mark.parametrize("mode", ["pose", "position"])
def test_reach_matches_pmp_reach(mode, panda, pmp_cli, root):
    count = 30
    positions, rotations = panda.random_targets(count, seed=1)
    out = pmp.reach(panda, positions, rotations if mode == "pose" else None, mode=mode, threads=2)
    cli = subprocess.run(
        [pmp_cli, "reach", str(root / "robots" / "panda.urdf"), "--tip", "panda_link8", "--random", str(count),
         "--seed", "1", "--mode", mode, "--json"],
        check=True, capture_output=True, text=True)
    results = json.loads(cli.stdout)["results"]
    assert len(results) == count
    # One reacher, one deterministic gesture per target: the same postures bit for bit.
    np.testing.assert_array_equal(out["q"], [r["q"] for r in results])
    assert out["reached"].tolist() == [r["reached"] for r in results]
    assert out["evaluations"].tolist() == [r["evaluations"] for r in results]
    assert out["reached"].mean() >= 0.9
    # The reported errors are those of the final postures (forward kinematics here).
    p, r = panda.fk(out["q"])
    np.testing.assert_allclose(out["position_error_m"], np.linalg.norm(p - positions, axis=1), rtol=1e-9, atol=1e-15)
    if mode == "pose":
        angles = [rotation_angle(r[i], rotations[i]) for i in range(count)]
        # arccos near 1 loses half the digits: |δθ| ≈ ε/θ, 1e-7 rad at the reach's 1e-9 rad.
        np.testing.assert_allclose(out["orientation_error_rad"], angles, atol=1e-7)
    else:
        assert np.isnan(out["orientation_error_rad"]).all()
    reached = out["reached"]
    assert (out["position_error_m"][reached] <= 1e-4).all() and out["within_limits"][reached].all()
    assert out["errors"] == [None] * count


def test_single_target_and_start(paper_arm):
    p, _ = paper_arm.fk(np.radians([10, 20, 0, 60, 0, 0, 0]))
    one = pmp.reach(paper_arm, p, mode="position")
    assert one["q"].shape == (7,) and bool(one["reached"])
    # Another start posture is another gesture: another final posture, the same hand position.
    other = pmp.reach(paper_arm, p, mode="position", start=np.radians([0, 0, 0, 90, 0, 0, 0]))
    assert bool(other["reached"]) and np.abs(other["q"] - one["q"]).max() > 1e-3
    zero = pmp.reach(paper_arm, p, mode="position", start="zero", attempts=1)
    assert zero["attempts"] == 1


def test_batch_releases_the_gil(panda):
    # Another Python thread runs bursts of bytecode, each ending in sleep(0), which hands the
    # GIL back. Counted, not timed: a call holding the GIL would let it run no burst while Rust
    # works, only at most one just before the call and one just after (a forced switch of the
    # interpreter between reading the count and entering or leaving the call): ≤ 2. Released,
    # the thread gets the GIL back after every burst, thousands of times over the batch.
    positions, rotations = panda.random_targets(300, seed=7)
    bursts = [0]
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            for _ in range(1000):
                pass
            bursts[0] += 1
            time.sleep(0)

    spinner = threading.Thread(target=spin)
    spinner.start()
    try:
        before = bursts[0]
        # One chunk: no Python runs on this thread between the targets.
        pmp.reach(panda, positions, rotations, threads=1, chunk=len(positions))
        during = bursts[0] - before
    finally:
        stop.set()
        spinner.join()
    assert during > 10 * 2, during


def test_chunks_and_progress_leave_the_results_unchanged(panda):
    positions, rotations = panda.random_targets(50, seed=2)
    whole = pmp.reach(panda, positions, rotations, threads=2, chunk=50)
    calls = []
    chunked = pmp.reach(panda, positions, rotations, threads=2, chunk=7, progress=lambda d, t: calls.append((d, t)))
    automatic = pmp.reach(panda, positions, rotations, threads=2)
    # Each target's gesture is its own: how the batch is cut cannot change a bit of it.
    for out in (chunked, automatic):
        for key in ("q", "reached", "position_error_m", "orientation_error_rad", "evaluations", "attempts"):
            np.testing.assert_array_equal(out[key], whole[key], err_msg=key)
    assert calls == [(min(7 * (i + 1), 50), 50) for i in range(8)]

    class Stop(Exception):
        pass

    def stop(done, total):
        raise Stop

    # The callback's exception ends the batch after the first chunk, noted.
    with pytest.raises(Stop) as caught:
        pmp.reach(panda, positions, rotations, chunk=5, progress=stop)
    if sys.version_info >= (3, 11):  # notes: PEP 678
        assert caught.value.__notes__ == ["pmp.reach: stopped after 5 of 50 targets"]


def test_reach_errors(panda):
    positions, rotations = panda.random_targets(2, seed=1)
    with pytest.raises(pmp.InputError, match="pose mode needs rotations"):
        pmp.reach(panda, positions)
    with pytest.raises(pmp.InputError, match="mode"):
        pmp.reach(panda, positions, rotations, mode="elbow")
    bad = rotations.copy()
    bad[1] *= 2
    with pytest.raises(pmp.InputError, match=r"targets\[1\]\.rotation"):
        pmp.reach(panda, positions, bad)
    with pytest.raises(pmp.InputError, match=r"positions\[0, 1\] is NaN"):
        pmp.reach(panda, [[0, float("nan"), 0]], mode="position")
    with pytest.raises(pmp.InputError, match="threads"):
        pmp.reach(panda, positions, rotations, threads=0)
    with pytest.raises(pmp.InputError, match="chunk"):
        pmp.reach(panda, positions, rotations, chunk=0)
    with pytest.raises(pmp.InputError, match="start"):
        pmp.reach(panda, positions, rotations, start=np.zeros(3))
    with pytest.raises(pmp.InputError, match="gains"):
        pmp.reach(panda, positions, rotations, gains={"k9": 1.0})
    with pytest.raises(pmp.InputError, match="shape"):
        pmp.reach(panda, positions, rotations[:1])


def test_unreachable_target_is_an_honest_miss(paper_arm):
    # 5 m from an arm 1.24 m long (shoulder to hand tip): no error, a miss with the distance
    # left, which is at least 5 − 1.24 m.
    out = pmp.reach(paper_arm, [[5.0, 0.0, 0.0]], mode="position", attempts=2)
    assert not out["reached"][0] and out["errors"] == [None]
    p, _ = paper_arm.fk(out["q"][0])
    assert out["position_error_m"][0] == pytest.approx(np.linalg.norm(p - [5, 0, 0]), rel=1e-12)
    assert out["position_error_m"][0] >= 5.0 - 1.24
