"""pmp.Observer: intention reading sample by sample, checked against `pmp intent --stream`
(the same Rust stream reached through the command line) on a straight minimum-jerk reach."""

import json
import subprocess

import numpy as np
import pytest

import pmp

START = np.array([0.3, 0.4, 0.6, 1.2, 0.0, 0.1, 0.0])


def reach(paper_arm, goal, seed):
    """A straight minimum-jerk reach of the paper arm's hand from START toward `goal`: onset
    0.05 s, T = 1 s, 100 Hz up to 40 % of the reach, 2 mm of noise."""
    start, _ = paper_arm.fk(START)
    t = np.arange(0.0, 0.45, 0.01)
    tau = np.clip(t - 0.05, 0.0, 1.0)
    xi = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    rng = np.random.default_rng(seed)
    x = start + np.outer(xi, np.asarray(goal) - start) + rng.normal(0.0, 0.002, (len(t), 3))
    return t, x


def candidates(paper_arm):
    hand, _ = paper_arm.fk(START)
    offsets = [[0.25, 0.1, -0.1], [-0.2, 0.15, 0.0], [0.0, -0.25, 0.15], [0.1, 0.3, 0.2], [-0.15, -0.1, -0.25]]
    return hand + np.array(offsets)


def test_observer_streams_the_posterior_as_the_command_line_does(paper_arm, pmp_cli, tmp_path):
    goals = candidates(paper_arm)
    t, x = reach(paper_arm, goals[2], seed=4)
    observer = pmp.Observer(paper_arm, goals, start=START)
    posteriors = []
    for i, (ti, xi) in enumerate(zip(t, x)):
        p = observer.push(ti, xi)
        if i < 4:
            assert p is None and observer.best is None
        else:
            assert p.shape == (5,) and abs(p.sum() - 1.0) < 1e-12
            posteriors.append(p)
    assert observer.samples == len(t) and observer.best == 2
    np.testing.assert_array_equal(observer.posterior, posteriors[-1])

    obs = tmp_path / "observed.csv"
    rows = (f"{float(a)!r},{float(b)!r},{float(c)!r},{float(d)!r}\n" for a, (b, c, d) in zip(t, x))
    obs.write_text("t_s,x,y,z\n" + "".join(rows))
    cands = tmp_path / "candidates.json"
    cands.write_text(json.dumps(goals.tolist()))
    start = ",".join(repr(float(q)) for q in START)
    args = [pmp_cli, "intent", "builtin:paper-arm", "--tip", "hand_tip", "--observed", str(obs)]
    args += ["--candidates", str(cands), "--start", start, "--stream", "--json"]
    lines = [json.loads(l) for l in subprocess.run(args, check=True, capture_output=True, text=True).stdout.splitlines()]
    assert len(lines) == len(posteriors)
    # The same stream through two doors: the same numbers (up to the CSV's shortest-exact
    # round trip, which is exact).
    for line, p in zip(lines, posteriors):
        np.testing.assert_allclose(line["posterior"], p, rtol=0, atol=1e-12)


def test_observer_refuses_bad_input(paper_arm):
    goals = candidates(paper_arm)
    with pytest.raises(pmp.InputError, match="single candidate"):
        pmp.Observer(paper_arm, goals[:1])
    with pytest.raises(pmp.InputError, match="the same goal twice"):
        pmp.Observer(paper_arm, np.vstack([goals, goals[:1]]))
    observer = pmp.Observer(paper_arm, goals, start=START)
    observer.push(0.0, goals[0])
    with pytest.raises(pmp.InputError, match="does not increase"):
        observer.push(0.0, goals[0])
    with pytest.raises(pmp.InputError, match="finite"):
        observer.push(0.1, [np.nan, 0.0, 0.0])
    with pytest.raises(pmp.InputError, match=r"shape \(3,\)"):
        observer.push(0.1, [0.0, 0.0])
    assert observer.samples == 1
