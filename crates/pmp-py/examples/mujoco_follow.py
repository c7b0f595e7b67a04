"""A pmp gesture followed by a simulated Franka Panda in MuJoCo.

pmp forms the gesture (a scenario run from Python) and exports its joint trajectory at 1 kHz
(``trajectory_rate=1000``: t, q, q̇, q̈ per joint). MuJoCo loads the same arm from
``robots/panda.urdf`` (its primitive collision shapes and its inertials, franka_description's
values) and follows that trajectory at 1 kHz (timestep 1 ms) under computed-torque control,

    τ = M(q) (q̈_d + K_d ė + K_p e) + c(q, q̇),   e = q_d − q,

with M from ``mj_fullM`` and the bias c (gravity, Coriolis) from ``qfrc_bias``, every torque
saturated at the URDF's ``effort``. A ball obstacle is a MuJoCo geom too (a mocap body, moved
along the scenario's waypoints), so that MuJoCo's own contacts say whether the arm touched it.

Three cases: a free reach of the flange, 0.59 m in 1.5 s from the "ready" posture; the same past
a ball of radius 8 cm at mid-path (an ``obstacles`` task on the reach's gate); a ball crossing
the free path at 0.6 m/s. For each it measures the hand's tracking error, arm–ball contacts, and
the peak joint speed / URDF velocity limit, acceleration / Franka's published limit and
inverse-dynamics torque (``mj_inverse`` on the desired trajectory) / URDF effort.

Run: ``python mujoco_follow.py OUT.png`` (``pip install mujoco``; the picture needs matplotlib,
and is skipped with a message without it). ``crates/pmp-py/tests/test_mujoco.py`` asserts on the
same functions.
"""

import argparse
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import mujoco
import numpy as np

import pmp

ROOT = Path(__file__).resolve().parents[3]
PANDA = ROOT / "robots" / "panda.urdf"
READY_DEG = [0, -45, 0, -135, 0, 90, 45]
# Franka's published joint acceleration limits (rad/s²), "Limits for Panda" (FCI documentation).
FRANKA_ACCELERATION = np.array([15, 7.5, 10, 12.5, 15, 20, 20], dtype=float)
DURATION = 1.5
GOAL_OFFSET = [0.15, 0.45, -0.35]  # m, base frame: 0.59 m forward, left and down (issue 24's reach)
BALL_RADIUS = 0.08
CROSSING_SPEED = 0.6  # m/s
RATE = 1000.0  # Hz: the export's rate and MuJoCo's
# Computed-torque gains: a critically damped error at ω = 40 rad/s (Kp = ω², Kd = 2ω), well
# under the 1 kHz loop's stability limit (ω·dt = 0.04).
OMEGA = 40.0
KP, KD = OMEGA**2, 2 * OMEGA


def urdf_limits(path: Path = PANDA) -> Tuple[List[str], np.ndarray, np.ndarray]:
    """Joint names, velocity limits (rad/s) and efforts (N m) of the URDF's moving joints."""
    names, velocity, effort = [], [], []
    for joint in ET.parse(path).getroot().findall("joint"):
        if joint.get("type") in ("revolute", "prismatic", "continuous"):
            limit = joint.find("limit")
            names.append(joint.get("name"))
            velocity.append(float(limit.get("velocity")))
            effort.append(float(limit.get("effort")))
    return names, np.array(velocity), np.array(effort)


def scenario_toml(obstacle: str = "") -> str:
    """The reach as a scenario (1 ms record), with an obstacle block and its task if given."""
    text = f"""
description = "Panda reach for the MuJoCo harness"
record_interval = 0.001

[[bodies]]
name = "panda"
robot = "{PANDA.as_posix()}"
base = "panda_link0"
tip = "panda_link8"
q0_deg = {READY_DEG}
[bodies.limits]             # the URDF's velocity and effort apply; Franka's accelerations and jerks
acceleration = {FRANKA_ACCELERATION.tolist()}
jerk = [7500, 3750, 5000, 6250, 7500, 10000, 10000]

[[gates]]
name = "reach"
duration = {DURATION}

[[tasks]]
name = "flange"
body = "panda"
kind = "position"
frame = "panda_link8"
goal_offset = {GOAL_OFFSET}
gate = "reach"

[[tasks]]
body = "panda"
kind = "range_of_motion"
gate = "reach"
"""
    if obstacle:
        text += obstacle + """
[[tasks]]
name = "ball"
body = "panda"
kind = "obstacles"
gate = "reach"
influence = 0.1
k = 1.0
"""
    return text


@dataclass
class Case:
    """A gesture to follow: its scenario and the ball's centre over time (None: no ball)."""

    name: str
    toml: str
    ball: Optional[np.ndarray] = None  # waypoints [[t, x, y, z], ...], held outside them

    def ball_at(self, t: float) -> Optional[np.ndarray]:
        if self.ball is None:
            return None
        w = self.ball
        return np.array([np.interp(t, w[:, 0], w[:, k]) for k in (1, 2, 3)])


def hand_path(record: Dict[str, np.ndarray]) -> Tuple[np.ndarray, np.ndarray]:
    """Times and flange positions of a record."""
    p = np.stack([record[f"panda.flange.value_{c}_m"] for c in "xyz"], axis=1)
    return record["t_s"], p


def cases() -> List[Case]:
    """The free reach, the same past a ball at mid-path, and a ball crossing the path."""
    free = Case("free reach", scenario_toml())
    _, record = pmp.run_scenario_str(free.toml)
    t, p = hand_path(record)
    # Mid-path: the ball's centre on the straight line from the start to the goal, halfway (as
    # issue 24 measured it); the crossing ball below passes where the free hand has covered half
    # its path length.
    s = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    k = int(np.searchsorted(s, s[-1] / 2))
    centre = p[0] + 0.5 * np.array(GOAL_OFFSET)
    ball = f"""
[[obstacles]]
name = "ball"
shape = "sphere"
radius = {BALL_RADIUS}
translation = {centre.tolist()}
"""
    static = Case("past a ball", scenario_toml(ball), np.array([[0.0, *centre]]))
    # Crossing: horizontally across the path's direction there, through the free hand's
    # position at mid-path 50 ms after the hand passed it, at 0.6 m/s.
    direction = p[k + 1] - p[k - 1]
    across = np.cross(direction, [0.0, 0.0, 1.0])
    across /= np.linalg.norm(across)
    t_cross = t[k] + 0.05
    start = p[k] - across * CROSSING_SPEED * t_cross
    end = p[k] + across * CROSSING_SPEED * (DURATION - t_cross)
    w = np.array([[0.0, *start], [DURATION, *end]])
    moving = f"""
[[obstacles]]
name = "ball"
shape = "sphere"
radius = {BALL_RADIUS}
waypoints = {w.tolist()}
"""
    return [free, static, Case("crossing ball", scenario_toml(moving), w)]


def build_model(ball: bool) -> mujoco.MjModel:
    """robots/panda.urdf in MuJoCo at 1 ms, a "hand" site at the flange (panda_link8, which
    MuJoCo fuses into panda_link7), and a mocap ball if asked. Arm geoms collide with the ball
    only (contype 1, conaffinity 0; the ball 0, 1): the primitive shapes of non-adjacent links
    overlap near the joints, and those contacts would push on the arm."""
    spec = mujoco.MjSpec.from_file(str(PANDA))
    spec.option.timestep = 1.0 / RATE
    for g in spec.geoms:
        g.contype, g.conaffinity = 1, 0
    spec.body("panda_link7").add_site(name="hand", pos=[0, 0, 0.107])
    if ball:
        body = spec.worldbody.add_body(name="ball", mocap=True)
        sphere = mujoco.mjtGeom.mjGEOM_SPHERE
        body.add_geom(name="ball", type=sphere, size=[BALL_RADIUS, 0, 0], contype=0, conaffinity=1)
    return spec.compile()


def full_inertia(model: mujoco.MjModel, data: mujoco.MjData, out: np.ndarray) -> None:
    """M(q) as a dense matrix: ``mj_fullM(m, d, dst)`` in newer MuJoCo (4.x), ``(m, dst, d.qM)`` before."""
    if hasattr(data, "qM"):
        mujoco.mj_fullM(model, out, data.qM)
    else:
        mujoco.mj_fullM(model, data, out)


@dataclass
class Followed:
    """What following a gesture in MuJoCo gave."""

    name: str
    t: np.ndarray
    hand_error: np.ndarray  # m, |hand − desired hand| per tick
    joint_error: np.ndarray  # rad, max over joints of |q − q_d| per tick
    speed_ratio: np.ndarray  # (ticks, joints): |q̇_d| / URDF velocity limit
    acceleration_ratio: np.ndarray  # |q̈_d| / Franka's limit
    torque_ratio: np.ndarray  # |τ_id| / effort, τ_id = mj_inverse on (q_d, q̇_d, q̈_d)
    applied_ratio: np.ndarray  # |τ| / effort of the torques applied (after saturation)
    saturated: int  # ticks with a torque clipped at its effort
    contacts: int  # ticks with an arm–ball contact in MuJoCo
    report: Dict = field(default_factory=dict)

    def peaks(self) -> Dict[str, float]:
        return {
            "hand_error_mm": 1e3 * float(self.hand_error.max()),
            "joint_error_rad": float(self.joint_error.max()),
            "speed/limit": float(self.speed_ratio.max()),
            "acceleration/limit": float(self.acceleration_ratio.max()),
            "torque/effort": float(self.torque_ratio.max()),
            "saturated_ticks": self.saturated,
            "contact_ticks": self.contacts,
        }


def follow(case: Case) -> Followed:
    """Runs the case's gesture in pmp, exports it at 1 kHz and follows it in MuJoCo."""
    report, _, trajectory = pmp.run_scenario_str(case.toml, trajectory_rate=RATE)
    body = trajectory["panda"]
    t, qd, vd, ad = body["t"], body["positions"], body["velocities"], body["accelerations"]
    # 1 ms apart, the last point exactly at the end (the gesture, timed to the limits, need not
    # last whole milliseconds).
    step = np.diff(t)
    assert np.allclose(step[:-1], 1.0 / RATE) and 0 < step[-1] <= 1.0 / RATE + 1e-12
    names, velocity, effort = urdf_limits()
    model = build_model(case.ball is not None)
    assert [model.joint(i).name for i in range(model.njnt)] == body["joint_names"] == names
    data, ref = mujoco.MjData(model), mujoco.MjData(model)
    hand = model.site("hand").id
    ball_geom = model.geom("ball").id if case.ball is not None else -1
    data.qpos[:], data.qvel[:] = qd[0], vd[0]
    n, nv = len(t), model.nv
    hand_error, joint_error = np.zeros(n), np.zeros(n)
    torque_id, applied = np.zeros((n, nv)), np.zeros((n, nv))
    saturated = contacts = 0
    inertia = np.zeros((nv, nv))
    for k in range(n):
        if case.ball is not None:
            data.mocap_pos[0] = case.ball_at(t[k])
        mujoco.mj_forward(model, data)
        # Desired hand, and the torque the desired motion needs (inverse dynamics).
        ref.qpos[:], ref.qvel[:], ref.qacc[:] = qd[k], vd[k], ad[k]
        mujoco.mj_inverse(model, ref)
        torque_id[k] = ref.qfrc_inverse
        hand_error[k] = np.linalg.norm(data.site_xpos[hand] - ref.site_xpos[hand])
        joint_error[k] = np.abs(data.qpos - qd[k]).max()
        if any(ball_geom in (c.geom1, c.geom2) for c in data.contact[: data.ncon]):
            contacts += 1
        if k + 1 == n:
            break
        full_inertia(model, data, inertia)
        tau = inertia @ (ad[k] + KD * (vd[k] - data.qvel) + KP * (qd[k] - data.qpos)) + data.qfrc_bias
        clipped = np.clip(tau, -effort, effort)
        saturated += int(np.any(clipped != tau))
        applied[k] = clipped
        data.qfrc_applied[:] = clipped
        mujoco.mj_step(model, data)
    return Followed(
        name=case.name,
        t=t,
        hand_error=hand_error,
        joint_error=joint_error,
        speed_ratio=np.abs(vd) / velocity,
        acceleration_ratio=np.abs(ad) / FRANKA_ACCELERATION,
        torque_ratio=np.abs(torque_id) / effort,
        applied_ratio=np.abs(applied) / effort,
        saturated=saturated,
        contacts=contacts,
        report=report,
    )


def plot(results: List[Followed], path: Path) -> None:
    """Joint speed / limit and tracking error against time, one row per case."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no picture (pip install matplotlib)")
        return
    fig, axes = plt.subplots(len(results), 2, figsize=(11, 3.2 * len(results)), squeeze=False)
    for row, r in zip(axes, results):
        for j in range(r.speed_ratio.shape[1]):
            row[0].plot(r.t, r.speed_ratio[:, j], label=f"joint {j + 1}")
        row[0].axhline(1.0, color="k", ls="--", lw=0.8)
        row[0].set_ylabel("|q̇| / velocity limit")
        row[0].set_title(f"{r.name}: joint speed (peak {r.speed_ratio.max():.2f}× the limit)")
        if r.speed_ratio.max() > 5:
            row[0].set_yscale("log")
            row[0].set_ylim(1e-3, None)
        row[1].plot(r.t, 1e3 * r.hand_error, color="C3")
        row[1].axhline(2.0, color="k", ls="--", lw=0.8)
        row[1].set_ylabel("hand tracking error (mm)")
        row[1].set_title(f"{r.name}: MuJoCo tracking (peak {1e3 * r.hand_error.max():.3f} mm)")
        if r.hand_error.max() > 20e-3:
            row[1].set_yscale("log")
    axes[0][0].legend(fontsize=7, ncol=2)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("png", type=Path, help="where to save the picture")
    args = parser.parse_args()
    results = [follow(c) for c in cases()]
    for r in results:
        peaks = ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}" for k, v in r.peaks().items())
        print(f"{r.name}: reached {r.report['reached']}; {peaks}")
    plot(results, args.png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
