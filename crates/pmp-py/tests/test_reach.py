"""pmp.reach: the same postures as `pmp reach`, the reported errors checked against forward
kinematics, the GIL released during the batch, and the error paths."""

import json
import subprocess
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
    positions, rotations = panda.random_targets(300, seed=7)
    done = threading.Event()
    span = {}

    def work():
        start = time.perf_counter()
        pmp.reach(panda, positions, rotations, threads=1)
        span["s"] = time.perf_counter() - start
        done.set()

    ticks = []
    worker = threading.Thread(target=work)
    worker.start()
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    gaps = np.diff(ticks)
    # With the GIL held for the whole batch this thread would stall for all of it; released, it
    # wakes every ~1 ms (scheduling noise aside: a gap under half the batch is unambiguous).
    assert len(ticks) > 10 and gaps.max() < 0.5 * span["s"], (gaps.max(), span["s"])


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
