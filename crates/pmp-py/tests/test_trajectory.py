"""The gesture as joint trajectories from Python (``trajectory_rate=``, ``trajectory_out=``):
the same numbers and the same files as ``pmp run --trajectory``, and the error paths."""

import json
import subprocess

import numpy as np
import pytest

import pmp


def test_trajectory_matches_the_record_and_pmp_run(pmp_cli, root, tmp_path):
    scenario = root / "scenarios" / "panda_reach.toml"
    cli = tmp_path / "cli.json"
    subprocess.run(
        [pmp_cli, "run", str(scenario), "--out", str(tmp_path / "cli"), "--quiet", "--trajectory", str(cli)], check=True
    )
    report, record, trajectory = pmp.run_scenario(scenario, trajectory_out=tmp_path / "py.json")
    # The file is pmp run's, byte for byte (default rate 1000 Hz both).
    assert (tmp_path / "py.json").read_text() == cli.read_text()
    body = trajectory["panda"]
    assert body["joint_names"] == [f"panda_joint{j}" for j in range(1, 8)]
    t, q = body["t"], body["positions"]
    # 1.5 s at 1 kHz, the last point at the end.
    assert t.shape == (1501,) and q.shape == body["velocities"].shape == body["accelerations"].shape == (1501, 7)
    assert t[-1] == 1.5 and np.allclose(np.diff(t), 1e-3, rtol=0, atol=1e-12)
    # panda_reach records every 5 ms: every 5th point is a recorded posture.
    recorded = np.stack([record[f"panda.q{j}_rad"] for j in range(1, 8)], axis=1)
    np.testing.assert_allclose(q[::5], recorded, rtol=0, atol=1e-13)
    # The dicts' arrays are the JSON's numbers (shortest round trip both ways).
    msg = json.loads(cli.read_text())["panda"]
    assert msg["joint_names"] == body["joint_names"]
    point = msg["points"][700]
    assert point["time_from_start"] == {"sec": 0, "nanosec": 700_000_000}
    assert point["positions"] == q[700].tolist()
    assert point["accelerations"] == body["accelerations"][700].tolist()


def test_velocity_and_acceleration_are_the_derivatives_of_the_positions(root):
    # Independent of the interpolation's own formulas: central differences of its q at 1 kHz.
    _, _, trajectory = pmp.run_scenario(root / "scenarios" / "panda_reach.toml", trajectory_rate=1000)
    b = trajectory["panda"]
    q, v, a, h = b["positions"], b["velocities"], b["accelerations"], 1e-3
    fd_v = (q[2:] - q[:-2]) / (2 * h)
    fd_a = (v[2:] - v[:-2]) / (2 * h)
    # The interpolant is C² with a piecewise-continuous jerk j, estimated as |Δq̈|/h (doubled:
    # the estimate is a mean over a tick). Peano's kernel bounds the central difference of q by
    # h²/6·|j| (q ∈ C³ piecewise) and that of q̇, whose derivative of order 2 is j, by h/2·|j|.
    jerk = 2 * np.abs(np.diff(a, axis=0)).max() / h
    assert np.abs(fd_v - v[1:-1]).max() <= h * h / 6 * jerk
    assert np.abs(fd_a - a[1:-1]).max() <= h / 2 * jerk
    # And the check is not empty: the gesture moves.
    assert np.abs(v).max() > 0.3 and np.abs(a).max() > 1.0


def test_csv_from_a_scene_and_from_text(root, tmp_path):
    text = (root / "scenarios" / "panda_reach.toml").read_text()
    _, _, trajectory = pmp.run_scenario_str(
        text, base_dir=root / "scenarios", trajectory_rate=200, trajectory_out=tmp_path / "t.csv"
    )
    lines = (tmp_path / "t.csv").read_text().splitlines()
    head = lines[0].split(",")
    assert head[:2] == ["t_s", "panda.panda_joint1_q_rad"] and head[-1] == "panda.panda_joint7_qdd_rad/s^2"
    rows = np.array([[float(c) for c in line.split(",")] for line in lines[1:]])
    assert rows.shape == (301, 22)
    b = trajectory["panda"]
    np.testing.assert_array_equal(rows[:, 0], b["t"])
    np.testing.assert_array_equal(rows[:, 1:8], b["positions"])
    np.testing.assert_array_equal(rows[:, 15:22], b["accelerations"])


def test_scene_run_exports_too():
    scene = pmp.Scene("paper arm", record_interval=0.01)
    scene.body("right", pmp.Robot.paper_arm(), q0=np.radians([0, 0, 0, 30, 0, 0, 0]))
    scene.gate("reach", 1.0)
    scene.position("right", "hand_tip", "reach", goal_offset=[0.1, 0.0, 0.0], name="hand")
    report, record = scene.run()
    assert "t_s" in record
    _, _, trajectory = scene.run(trajectory_rate=100)
    assert trajectory["right"]["positions"].shape == (101, 7)


@pytest.mark.parametrize("rate", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_rates_are_input_errors(root, rate):
    with pytest.raises(pmp.InputError, match="trajectory_rate: trajectory rate"):
        pmp.run_scenario(root / "scenarios" / "panda_reach.toml", trajectory_rate=rate)


def test_other_extensions_are_input_errors(root, tmp_path):
    with pytest.raises(pmp.InputError, match=r"must end in \.csv or \.json"):
        pmp.run_scenario(root / "scenarios" / "panda_reach.toml", trajectory_out=tmp_path / "t.yaml")
    assert not (tmp_path / "t.yaml").exists()
