"""Two Pandas pass a stick (scenarios/panda_pass_stick.toml) in MuJoCo: each arm follows its
exported 1 kHz trajectory under computed-torque control (the harness of test_mujoco.py, torques
saturated at the URDF's effort), and the stick goes with the hand that holds it in the
simulation: the giver's flange until the hand-over, the taker's after it. Asserted:

- each simulated hand tracks its desired hand within 2 mm;
- every limit is kept at every 1 ms point: the URDF's velocity, Franka's acceleration, the
  inverse-dynamics torque within the URDF's effort, no torque saturated;
- MuJoCo's own distance (``mj_geomDistance``) between the stick, carried by the simulated
  flange, and the ball stays positive, and so does that of both arms' links;
- at the hand-over the two simulated flanges hold the stick at one pose: its tip as each hand
  carries it within 2 × the tracking bound (4 mm) of the other's.
"""

import importlib.util

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

import pmp  # noqa: E402
from conftest import ROOT  # noqa: E402

spec = importlib.util.spec_from_file_location("mujoco_follow", ROOT / "crates/pmp-py/examples/mujoco_follow.py")
harness = importlib.util.module_from_spec(spec)
spec.loader.exec_module(harness)

SCENARIO = ROOT / "scenarios" / "panda_pass_stick.toml"
# The file's numbers: each base's translation, the ball, the stick's capsule.
BASES = {"giver": np.array([0.0, -0.45, 0.0]), "taker": np.array([0.0, 0.45, 0.0])}
BALL, BALL_RADIUS = np.array([0.385, 0.0, 0.265]), 0.03
STICK_RADIUS, STICK_HALF = 0.01, 0.08
# Along each holder's flange z (m): the stick's tip and its shaft's centre. The giver holds the
# stick's base, its tip 20 cm out; the taker holds the tip at its flange, the shaft running back
# along its flange's +z (its tool frame is the flange turned 180° about x).
TIP = {"giver": 0.2, "taker": 0.0}
CENTRE = {"giver": 0.11, "taker": 0.09}


def build(base: np.ndarray) -> mujoco.MjModel:
    """The harness's Panda (its geoms colliding with the ball only), the ball in its base's frame,
    and the stick as a mocap capsule, placed at every tick from the holding flange."""
    spec = mujoco.MjSpec.from_file(str(harness.PANDA))
    spec.option.timestep = 1.0 / harness.RATE
    for g in spec.geoms:
        g.contype, g.conaffinity = 1, 0
    spec.body("panda_link7").add_site(name="hand", pos=[0, 0, 0.107])
    ball = spec.worldbody.add_body(name="ball", pos=BALL - base)
    ball.add_geom(name="ball", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[BALL_RADIUS, 0, 0], contype=0, conaffinity=1)
    # contype 2: it meets no geom in MuJoCo's contacts (their conaffinity is 0 or 1), only in the
    # distance queries below; a geom with neither would be discarded as visual.
    stick = spec.worldbody.add_body(name="stick", mocap=True)
    stick.add_geom(
        name="stick", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[STICK_RADIUS, STICK_HALF, 0], contype=2, conaffinity=0
    )
    return spec.compile()


def follow(name: str, body: dict, handover: float):
    """Follows one arm's trajectory; per tick, its simulated and desired flange (world), its
    links' smallest distance to the ball, the stick's to the ball while it holds the stick, and
    the limit ratios."""
    t, qd, vd, ad = body["t"], body["positions"], body["velocities"], body["accelerations"]
    names, velocity, effort = harness.urdf_limits()
    model = build(BASES[name])
    assert [model.joint(i).name for i in range(model.njnt)] == body["joint_names"] == names
    data, ref = mujoco.MjData(model), mujoco.MjData(model)
    hand, ball, stick = model.site("hand").id, model.geom("ball").id, model.geom("stick").id
    # The moving links' geoms (MuJoCo fuses the base and the ball into the world body).
    arm = [g for g in range(model.ngeom) if model.geom_bodyid[g] not in (0, model.body("stick").id)]
    holds = (lambda s: s < handover) if name == "giver" else (lambda s: s >= handover)
    data.qpos[:], data.qvel[:] = qd[0], vd[0]
    n, nv = len(t), model.nv
    flange, desired = np.zeros((n, 3, 4)), np.zeros((n, 3))
    arm_gap, stick_gap = np.full(n, np.inf), np.full(n, np.inf)
    torque, saturated = np.zeros((n, nv)), 0
    inertia, fromto = np.zeros((nv, nv)), np.zeros(6)
    for k in range(n):
        mujoco.mj_forward(model, data)
        x, axes = data.site_xpos[hand] + BASES[name], data.site_xmat[hand].reshape(3, 3)
        flange[k, :, :3], flange[k, :, 3] = axes, x
        if holds(t[k]):
            data.mocap_pos[0] = data.site_xpos[hand] + CENTRE[name] * axes[:, 2]
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, axes.flatten())
            data.mocap_quat[0] = quat
            mujoco.mj_kinematics(model, data)
            stick_gap[k] = mujoco.mj_geomDistance(model, data, stick, ball, 1.0, fromto)
        arm_gap[k] = min(mujoco.mj_geomDistance(model, data, g, ball, 1.0, fromto) for g in arm)
        ref.qpos[:], ref.qvel[:], ref.qacc[:] = qd[k], vd[k], ad[k]
        mujoco.mj_inverse(model, ref)
        torque[k] = ref.qfrc_inverse
        desired[k] = ref.site_xpos[hand] + BASES[name]
        if k + 1 == n:
            break
        harness.full_inertia(model, data, inertia)
        tau = inertia @ (ad[k] + harness.KD * (vd[k] - data.qvel) + harness.KP * (qd[k] - data.qpos)) + data.qfrc_bias
        clipped = np.clip(tau, -effort, effort)
        saturated += int(np.any(clipped != tau))
        data.qfrc_applied[:] = clipped
        mujoco.mj_step(model, data)
    return {
        "t": t,
        "flange": flange,
        "hand_error": np.linalg.norm(flange[:, :, 3] - desired, axis=1),
        "arm_gap": arm_gap,
        "stick_gap": stick_gap,
        "speed/limit": np.abs(vd).max(axis=0) / velocity,
        "acceleration/limit": np.abs(ad).max(axis=0) / harness.FRANKA_ACCELERATION,
        "torque/effort": np.abs(torque).max(axis=0) / effort,
        "saturated": saturated,
    }


def test_two_pandas_pass_the_stick_in_mujoco():
    report, _, trajectory = pmp.run_scenario(SCENARIO, trajectory_rate=harness.RATE)
    assert report["reached"], report["tasks"]
    [handover] = report["handovers"]
    t = handover["t_s"]
    arms = {name: follow(name, trajectory[name], t) for name in BASES}
    for name, a in arms.items():
        print(name, {k: (np.min(v) if k.endswith("gap") else np.max(v)) for k, v in a.items() if k not in ("t", "flange")})
        assert a["hand_error"].max() <= 2e-3, name
        assert a["speed/limit"].max() <= 1.0 and a["acceleration/limit"].max() <= 1.0, name
        assert a["torque/effort"].max() <= 1.0 and a["saturated"] == 0, name
        assert a["arm_gap"].min() > 0.0, name
        assert a["stick_gap"].min() > 0.0, name
    # The taker carries the stick within the barrier's reach of the ball (5 cm influence): MuJoCo
    # sees the clearance the obstacle field kept.
    assert arms["taker"]["stick_gap"].min() < 0.05
    # At the hand-over, the stick's tip as each simulated hand holds it: one point, within the
    # two arms' tracking errors (2 mm each).
    k = {name: int(np.argmin(np.abs(a["t"] - t))) for name, a in arms.items()}
    tips = {}
    for name, a in arms.items():
        f = a["flange"][k[name]]
        tips[name] = f[:, 3] + TIP[name] * f[:, 2]
    print("tip apart at the hand-over (m):", np.linalg.norm(tips["giver"] - tips["taker"]))
    assert np.linalg.norm(tips["giver"] - tips["taker"]) <= 4e-3, tips
    # …and its axis: the giver's flange z along the stick, the taker's turned back against it.
    zg, zt = arms["giver"]["flange"][k["giver"]][:, 2], arms["taker"]["flange"][k["taker"]][:, 2]
    assert np.dot(zg, -zt) > np.cos(0.02), (zg, zt)
