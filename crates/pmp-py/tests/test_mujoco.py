"""A physics simulator in the tests: pmp's Panda gestures, exported at 1 kHz, followed by the
same arm in MuJoCo (robots/panda.urdf with its inertials) under computed-torque control at
1 kHz, torques saturated at the URDF's effort. The harness is crates/pmp-py/examples/
mujoco_follow.py (its docstring says how); here it is asserted on:

- the hand tracks the desired hand within 2 mm (MuJoCo's forward kinematics of both);
- MuJoCo finds no contact between the arm and the ball;
- every limit is kept at every 1 ms point: |q̇| ≤ the URDF's velocity, |q̈| ≤ Franka's
  published acceleration, and the inverse-dynamics torque (mj_inverse) ≤ the URDF's effort.
"""

import importlib.util

import pytest

mujoco = pytest.importorskip("mujoco")

from conftest import ROOT  # noqa: E402

spec = importlib.util.spec_from_file_location("mujoco_follow", ROOT / "crates/pmp-py/examples/mujoco_follow.py")
harness = importlib.util.module_from_spec(spec)
spec.loader.exec_module(harness)

@pytest.fixture(scope="module")
def cases():
    return {c.name: c for c in harness.cases()}


def check(followed):
    peaks = followed.peaks()
    print(followed.name, peaks)
    assert peaks["contact_ticks"] == 0, "MuJoCo found the arm touching the ball"
    assert peaks["hand_error_mm"] <= 2.0
    assert peaks["speed/limit"] <= 1.0
    assert peaks["acceleration/limit"] <= 1.0
    assert peaks["torque/effort"] <= 1.0
    assert peaks["saturated_ticks"] == 0


def test_urdf_loads_with_its_inertials():
    model = harness.build_model(ball=True)
    names, velocity, effort = harness.urdf_limits()
    assert model.nv == 7 and [model.joint(i).name for i in range(7)] == names
    # panda_link1..7 from robots/panda.urdf, not MuJoCo's inertia-from-geometry.
    assert abs(model.body("panda_link1").mass[0] - 4.970684) < 1e-12
    assert abs(sum(model.body_mass[1:8]) - 16.062132) < 1e-9
    assert list(velocity[:4]) == [2.175] * 4 and list(effort[4:]) == [12.0] * 3


def test_free_reach(cases):
    check(harness.follow(cases["free reach"]))


def test_past_a_ball(cases):
    check(harness.follow(cases["past a ball"]))


def test_crossing_ball(cases):
    check(harness.follow(cases["crossing ball"]))


def test_pmp_and_mujoco_agree_on_the_hand(cases):
    # Same kinematics: MuJoCo's forward kinematics of the exported postures puts its "hand"
    # site where pmp's record puts the flange (1 ms record = the 1 kHz points), to rounding.
    import numpy as np

    import pmp

    _, record, trajectory = pmp.run_scenario_str(cases["free reach"].toml, trajectory_rate=1000)
    _, flange = harness.hand_path(record)
    model = harness.build_model(ball=False)
    data = mujoco.MjData(model)
    hand = model.site("hand").id
    q = trajectory["panda"]["positions"]
    assert len(q) == len(flange)
    worst = 0.0
    for k in range(0, len(q), 50):
        data.qpos[:] = q[k]
        mujoco.mj_kinematics(model, data)
        worst = max(worst, float(np.abs(data.site_xpos[hand] - flange[k]).max()))
    assert worst < 1e-12
