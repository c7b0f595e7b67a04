"""Talos standing in MuJoCo: pmp's whole-body reach (scenarios/reach_while_standing.toml),
exported at 1 kHz, followed by the same robot (robots/talos/talos.urdf with its 60 links'
inertials) standing free on a floor: a free-floating base, its feet's collision boxes in contact
with the ground, every joint under a stiff position servo (kp, kv below) toward pmp's posture
(the joints outside pmp's chain, the head, left arm and grippers, held at 0). Nothing holds the
body up but the floor: if the gesture's centre of mass left the feet, it would fall.

    python crates/pmp-py/examples/mujoco_standing.py [--without-balance]

prints what happened: the base's drop and tilt, each foot's slip and lift, the hand's distance
from where pmp put it (both feet flat where they started), and the whole body's centre of mass
(MuJoCo's) against the feet's polygon. Needs `pip install mujoco numpy` and the pmp bindings."""

import argparse
import re
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

import pmp
from pmp.support import clearance, convex_hull

ROOT = Path(__file__).resolve().parents[3]
TALOS = ROOT / "robots" / "talos" / "talos.urdf"
SCENARIO = ROOT / "scenarios" / "reach_while_standing.toml"
RATE = 1000  # Hz: MuJoCo's step and the exported trajectory's
KP, KV = 20000.0, 400.0  # N·m/rad, N·m·s/rad: each joint's position servo
ARMATURE = 0.1  # kg·m²: each joint's reflected rotor inertia (Talos's SRDF gives 100:1 gears)
# The contacts' time constant and damping ratio (MuJoCo's solref). MuJoCo's default, 0.02 s, is a
# soft floor for 93 kg on the eight corners of two boxes: the toes sink by millimetres and the
# body rolls forward over them, and a posture whose centre of mass is 1.9 cm inside the toes
# tips over standing still. 5 ms (≥ 2 steps, MuJoCo's stability bound) is a hard floor: the
# same posture stands (1.7 mm settling).
CONTACT = [0.005, 1.0]
SETTLE, HOLD = 0.5, 1.0  # s: standing still before the gesture, holding its end after
FEET = ("leg_left_6_link", "leg_right_6_link")


def scenario_text(balance: bool) -> str:
    text = SCENARIO.read_text().replace("../robots/", f"{ROOT}/robots/")
    if not balance:
        start = text.index('[[tasks]]\nbody = "talos"\nkind = "balance"')
        end = text.index("[[tasks]]", start + 5)
        text = text[:start] + text[end:]
    return text


def build_model():
    """The URDF in MuJoCo with a free-floating base, a floor, and a position servo on each
    joint. Only robot–floor contacts (the robot's geoms: the feet's boxes, the grippers')."""
    spec = mujoco.MjSpec.from_file(str(TALOS))
    spec.option.timestep = 1.0 / RATE
    # The servos' damping implicit in the step (stable at 1 ms on the light finger links).
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.worldbody.first_body().add_freejoint(name="floating_base")
    for g in spec.geoms:
        g.contype, g.conaffinity = 1, 0
        g.solref = CONTACT
    floor = mujoco.mjtGeom.mjGEOM_PLANE
    spec.worldbody.add_geom(name="floor", type=floor, size=[5, 5, 0.1], contype=0, conaffinity=1, solref=CONTACT)
    for j in spec.joints:
        if j.type == mujoco.mjtJoint.mjJNT_HINGE:
            # Talos's motors behind 100:1 gears: a rotor's reflected inertia, ARMATURE.
            j.armature = ARMATURE
            a = spec.add_actuator(name=j.name, target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
            a.gainprm[0] = KP
            a.biastype = mujoco.mjtBias.mjBIAS_AFFINE
            a.biasprm[:3] = [0.0, -KP, -KV]
    return spec.compile()


def foot_boxes(model, data):
    """Each foot box's bottom corners in the world (4 × 3 each)."""
    out = []
    for link in FEET:
        geom = [i for i in range(model.ngeom) if model.geom_bodyid[i] == model.body(link).id][0]
        half, centre, rot = model.geom_size[geom], data.geom_xpos[geom], data.geom_xmat[geom].reshape(3, 3)
        out.append(np.array([centre + rot @ (half * [sx, sy, -1]) for sx in (-1, 1) for sy in (-1, 1)]))
    return out


@dataclass
class Stood:
    """What standing through the gesture in MuJoCo gave (m, rad)."""

    base_drop: float  # the base's largest fall below its height at the start (the crouch too)
    base_tilt: float  # its largest tilt from upright (the lean too)
    foot_slip: float  # the largest horizontal move of a foot box's corner
    foot_lift: float  # the largest rise of a foot box's corner off the floor
    hand_error: float  # |hand − pmp's hand| (the left foot where it stood), at the end of the hold
    com_clearance: float  # the least, over the gesture, of MuJoCo's centre of mass inside the feet
    pmp_reached: bool
    effort: dict  # joint → its servo's peak |torque| over the gesture and the hold (N·m)
    effort_ratio: float  # the largest of those over the joint's URDF effort limit
    effort_joint: str  # whose

    def fell(self) -> bool:
        """A foot left the floor or slid on it by more than a centimetre: a step or a fall (the
        body may lean and crouch: that is the gesture; the feet may rock by millimetres)."""
        return self.foot_lift > 0.01 or self.foot_slip > 0.01


def stand(balance: bool = True) -> Stood:
    report, _, trajectory = pmp.run_scenario_str(scenario_text(balance), trajectory_rate=RATE)
    body = trajectory["talos"]
    names, q = body["joint_names"], np.asarray(body["positions"])
    model = build_model()
    data, ref = mujoco.MjData(model), mujoco.MjData(model)
    adr = [model.joint(n).qposadr[0] for n in names]
    act = [model.actuator(n).id for n in names]

    def posture(qd, base):
        qpos = np.zeros(model.nq)
        qpos[:7] = base
        qpos[adr] = qd
        return qpos

    # Stand the robot on the floor: its lowest foot corner 1 mm above it.
    data.qpos[:] = posture(q[0], [0, 0, 0, 1, 0, 0, 0])
    mujoco.mj_kinematics(model, data)
    data.qpos[2] -= min(c[:, 2].min() for c in foot_boxes(model, data)) - 1e-3
    data.ctrl[:] = 0.0
    data.ctrl[act] = q[0]
    for _ in range(int(SETTLE * RATE)):
        mujoco.mj_step(model, data)
    mujoco.mj_kinematics(model, data)
    base0 = data.qpos[:7].copy()
    feet0 = foot_boxes(model, data)
    support = convex_hull(np.vstack(feet0))  # the feet where they stood: one polygon for the run
    left = model.body(FEET[0]).id
    left0 = (data.xpos[left].copy(), data.xmat[left].reshape(3, 3).copy())
    hand = model.body("arm_right_7_link").id
    drop = tilt = slip = lift = 0.0
    com = np.inf
    peak = np.zeros(len(names))
    for k in range(len(q) + int(HOLD * RATE)):
        data.ctrl[act] = q[min(k, len(q) - 1)]
        mujoco.mj_step(model, data)
        peak = np.maximum(peak, np.abs(data.actuator_force[act]))
        drop = max(drop, base0[2] - data.qpos[2])
        up = data.xmat[model.body("base_link").id].reshape(3, 3)[:, 2]
        tilt = max(tilt, float(np.arccos(np.clip(up[2], -1, 1))))
        feet = foot_boxes(model, data)
        for f, f0 in zip(feet, feet0):
            slip = max(slip, float(np.linalg.norm((f - f0)[:, :2], axis=1).max()))
            lift = max(lift, float((f[:, 2] - f0[:, 2]).max()))
        com = min(com, clearance(support, data.subtree_com[0]))
    # Where pmp put the hand: the final posture with the left foot where it stood at the start.
    ref.qpos[:] = posture(q[-1], [0, 0, 0, 1, 0, 0, 0])
    mujoco.mj_kinematics(model, ref)
    foot_r, foot_p = ref.xmat[left].reshape(3, 3), ref.xpos[left]
    world = left0[1] @ foot_r.T  # base rotation that puts the left foot back
    hand_ref = left0[0] + world @ (ref.xpos[hand] - foot_p)
    limits = effort_limits()
    ratio = [p / limits[n] for p, n in zip(peak, names)]
    worst = int(np.argmax(ratio))
    effort = {n: float(p) for n, p in zip(names, peak)}
    hand_error = float(np.linalg.norm(data.xpos[hand] - hand_ref))
    return Stood(drop, tilt, slip, lift, hand_error, com, report["reached"], effort, ratio[worst], names[worst])


def effort_limits() -> dict:
    """Each joint's `<limit effort>` (N·m) from the URDF."""
    import xml.etree.ElementTree as ET

    joints = ET.parse(TALOS).getroot().iter("joint")
    return {j.get("name"): float(j.find("limit").get("effort")) for j in joints if j.find("limit") is not None}


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--without-balance", action="store_true", help="the same reach without its balance task")
    stood = stand(balance=not parser.parse_args().without_balance)
    print(stood, "FELL" if stood.fell() else "stood")
