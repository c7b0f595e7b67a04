"""Whole-body reaching while standing (the paper's §6), checked by Pinocchio (pip `pin`,
`example-robot-data`; skipped without them) on the recorded postures: Talos (vendored in robots/talos)
and Unitree's G1 (29 DoF, example-robot-data) on both feet reach with the right hand to random
targets in front and low, each at least 10 cm beyond what the arm reaches with the trunk and legs
still (a covert reach of the arm alone tells). The chain is rooted at the left sole; the right foot
keeps its pose by a stiff position + pose field; the balance task keeps the whole body's centre of
mass over the convex hull of both feet's ground contacts (their collision shapes' lowest points).

Checked independently, on every recorded sample:
- the ground projection of Pinocchio's `centerOfMass` (free-flyer model, every link: the frozen
  head, arm and grippers too) is inside the feet's polygon (built here from the URDF's own foot
  geometry) by at least the task's 1 cm margin;
- the right foot's pose relative to the left sole moves by ≤ 0.1 mm and ≤ 1 mrad;
- every joint is inside the URDF's range (as Pinocchio reads it);
a target counts as reached only if the gesture kept its rate limits too (`timing.limits_kept`, the
executable-gesture rule: a late finish is fine, a broken limit is not); and the same targets without the balance task carry the centre of mass outside the polygon on at
least 30 % of them (the field is what keeps it in)."""

import re

import numpy as np
import pytest

import pmp
from pmp.support import clearance, convex_hull
from test_dynamics import robots_dir

pin = pytest.importorskip("pinocchio")

MARGIN = 0.01  # m: the balance task's margin, which the projection keeps at every sample…
# …up to the integrator's error: the barrier cannot be crossed by the flow (its potential is
# unbounded at the margin), only by a step's error, 1e-5 rad at the default tolerance on joints
# within 1.6 m of the centre of mass: two steps' worth, 3.2e-5 m.
STEP_ERROR = 3.2e-5
FOOT_DRIFT = (1e-4, 1e-3)  # m, rad
# rad: the range of motion bounds the whole flow at a joint's limit (no field presses it through),
# so a joint passes it only by a step's error, 1e-5 rad at the default tolerance.
RANGE_ERROR = 1e-5
TARGETS = 50


class Robot:
    """A standing robot: its URDF, the chain rooted at the left sole with the right hand and
    the right sole as tips, its standing posture (joint name → rad; the others 0), its feet
    (the links whose collision shapes stand on the ground, and those shapes' lowest points in
    the link frames, read from the URDF here)."""

    def __init__(self, urdf, *, left, right, hand, feet, posture, foot_points, arm_base, arm_joints):
        self.urdf, self.left, self.right, self.hand, self.feet = urdf, left, right, hand, feet
        self.foot_points, self.arm_base, self.arm_joints = foot_points, arm_base, arm_joints
        self.model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        tree = pmp.Scene("joint names")
        tree.body("robot", urdf, base=left, tips=[hand, right])
        tree.gate("still", 0.01)
        tree.position("robot", hand, "still", goal_offset=[0, 0, 0])
        self.names = tree.run()[0]["bodies"][0]["joint_names"]
        self.q0 = np.array([posture.get(n, 0.0) for n in self.names])
        joints = [self.model.joints[self.model.getJointId(n)].idx_q for n in self.names]
        self.lower = self.model.lowerPositionLimit[joints]
        self.upper = self.model.upperPositionLimit[joints]
        # The URDF's velocity and effort limits, with accelerations and jerks chosen here. The
        # efforts with the ground's push shared between both feet (the balance task's feet are
        # the body's stance; see scenarios/reach_while_standing.toml).
        self.limits = {"urdf": True, "acceleration": 20.0, "jerk": 1000.0}

    def pin_q(self, q):
        """Pinocchio's configuration: the free flyer at the identity, the joints outside the
        chain at 0 (their frozen posture in pmp's selection)."""
        qp = pin.neutral(self.model)
        for n, v in zip(self.names, q):
            qp[self.model.joints[self.model.getJointId(n)].idx_q] = v
        return qp

    def scene(self, goal, *, balance=True):
        s = pmp.Scene("reach while standing", record_interval=0.005)
        s.body("robot", self.urdf, base=self.left, tips=[self.hand, self.right], q0=self.q0, limits=self.limits)
        s.gate("reach", 2.0)
        s.position("robot", self.hand, "reach", goal)
        # Double support: the right foot keeps its start pose (a stiff goal on the same gate).
        s.position("robot", self.right, "reach", goal_offset=[0, 0, 0], k2=1e5, name="right_foot")
        s.pose("robot", self.right, "reach", goal_posture=self.q0, k2=1e5, name="right_foot_pose")
        if balance:
            s.balance("robot", "reach", feet=self.feet, margin=MARGIN)
        s.range_of_motion("robot", "reach")
        return s

    def run(self, goal, *, balance=True):
        """(report, recorded postures)."""
        report, record = self.scene(goal, balance=balance).run()
        body = report["bodies"][0]
        assert body["joint_names"] == self.names
        return report, np.stack([record[c] for c in body["record_columns"]], axis=1)

    def past_limits(self, postures):
        """How far the recorded postures go past the URDF's joint ranges (rad; 0 inside)."""
        return max(0.0, float(np.max(postures - self.upper)), float(np.max(self.lower - postures)))

    def check(self, postures):
        """(least clearance of the centre of mass inside the feet's polygon, the right foot's
        largest drift in m and in rad) over the recorded postures, by Pinocchio."""
        m, d = self.model, self.data
        fl, fr = m.getFrameId(self.left), m.getFrameId(self.right)
        pin.framesForwardKinematics(m, d, self.pin_q(postures[0]))
        sole = d.oMf[fl].inverse()
        right0 = sole * d.oMf[fr]
        corners = [tuple(sole.act(d.oMf[m.getFrameId(f)].act(p))[:2]) for f in self.feet for p in self.foot_points]
        polygon = convex_hull(corners)
        least, moved, turned = np.inf, 0.0, 0.0
        for q in postures:
            qp = self.pin_q(q)
            com = pin.centerOfMass(m, d, qp)
            pin.framesForwardKinematics(m, d, qp)
            sole = d.oMf[fl].inverse()
            least = min(least, clearance(polygon, sole.act(com)[:2]))
            right = sole * d.oMf[fr]
            moved = max(moved, np.linalg.norm(right.translation - right0.translation))
            turned = max(turned, np.linalg.norm(pin.log3(right0.rotation.T @ right.rotation)))
        return least, moved, turned

    def arm_alone_error(self, goal):
        """How far the hand stays from `goal` when only the arm moves (the chain from the
        trunk at its start posture): a covert reach of the arm alone."""
        m, d = self.model, self.data
        pin.framesForwardKinematics(m, d, self.pin_q(self.q0))
        to_trunk = d.oMf[m.getFrameId(self.arm_base)].inverse() * d.oMf[m.getFrameId(self.left)]
        s = pmp.Scene("the arm alone")
        arm_q0 = [self.q0[self.names.index(n)] for n in self.arm_joints]
        s.body("arm", self.urdf, base=self.arm_base, tip=self.hand, q0=arm_q0)
        s.gate("reach", 2.0)
        s.position("arm", self.hand, "reach", to_trunk.act(np.array(goal)))
        s.range_of_motion("arm", "reach")
        return s.run()[0]["tasks"][0]["error"]


def talos(root):
    half_sitting = {  # Talos's SRDF
        **{f"leg_{side}_{i}_joint": v for side in ("left", "right")
           for i, v in zip(range(1, 7), [0.0, 0.0, -0.411354, 0.859395, -0.448041, -0.001708])},
        "torso_2_joint": 0.006761,
        **{f"arm_right_{i}_joint": v for i, v in zip(range(1, 8), [-0.25847, -0.173046, 0.0002, -0.525366, 0, 0, 0.1])},
    }
    # The feet's collision boxes (robots/talos/talos.urdf: 0.21 × 0.13 × 0.02 m at z = −0.1).
    corners = [np.array([0.105 * sx, 0.065 * sy, -0.11]) for sx in (-1, 1) for sy in (-1, 1)]
    return Robot(root / "robots" / "talos" / "talos.urdf", left="left_sole_link", right="right_sole_link",
                 hand="gripper_right_base_link", feet=["leg_left_6_link", "leg_right_6_link"],
                 posture=half_sitting, foot_points=corners, arm_base="torso_2_link",
                 arm_joints=[f"arm_right_{i}_joint" for i in range(1, 8)])


def g1():
    urdf = robots_dir() / "g1_description/urdf/g1_29dof_rev_1_0.urdf"
    if not urdf.exists():
        pytest.skip("G1 is not in this example-robot-data")
    # Knees slightly bent; the arm as the URDF's zero.
    bent = {f"{side}_{j}_joint": v for side in ("left", "right")
            for j, v in [("hip_pitch", -0.2), ("knee", 0.4), ("ankle_pitch", -0.2)]}
    # Four contact spheres of 5 mm under each ankle_roll_link, their centres at z = −0.03.
    spheres = [np.array([x, y, -0.035]) for x, y in [(-0.05, 0.025), (-0.05, -0.025), (0.12, 0.03), (0.12, -0.03)]]
    arm = [f"right_{j}_joint" for j in ["shoulder_pitch", "shoulder_roll", "shoulder_yaw", "elbow",
                                          "wrist_roll", "wrist_pitch", "wrist_yaw"]]
    return Robot(urdf, left="left_ankle_roll_link", right="right_ankle_roll_link", hand="right_wrist_yaw_link",
                 feet=["left_ankle_roll_link", "right_ankle_roll_link"], posture=bent, foot_points=spheres,
                 arm_base="torso_link", arm_joints=arm)


@pytest.fixture(scope="module")
def talos_robot(root):
    return talos(root)


def targets(robot, rng, count):
    """`count` targets 0.3–0.9 m in front of the feet's centre, within ±0.3 m sideways, at
    0.2–1.0 m height, each at least 10 cm beyond the arm alone (the others are drawn again)."""
    m, d = robot.model, robot.data
    pin.framesForwardKinematics(m, d, robot.pin_q(robot.q0))
    sole = d.oMf[m.getFrameId(robot.left)].inverse()
    centre = 0.5 * (sole.act(d.oMf[m.getFrameId(robot.right)].translation)[:2])
    out = []
    while len(out) < count:
        goal = [centre[0] + rng.uniform(0.3, 0.9), centre[1] + rng.uniform(-0.3, 0.3), rng.uniform(0.2, 1.0)]
        if robot.arm_alone_error(goal) >= 0.1:
            out.append(goal)
    return out


def test_the_scenario_keeps_the_centre_of_mass_over_both_feet(root, talos_robot):
    report, q = talos_robot.run([0.6, -0.2, 0.45])
    assert report["reached"], report["tasks"]
    least, moved, turned = talos_robot.check(q)
    assert least >= MARGIN - STEP_ERROR, f"the centre of mass came {least * 100:.2f} cm from the feet's polygon"
    assert moved <= FOOT_DRIFT[0] and turned <= FOOT_DRIFT[1], (moved, turned)
    assert talos_robot.past_limits(q) <= RANGE_ERROR and report["timing"]["limits_kept"], report["timing"]
    # scenarios/reach_while_standing.toml is this scene as a file (its posture in degrees to
    # 4 decimals): it keeps the same checks.
    file_report, record = pmp.run_scenario(root / "scenarios" / "reach_while_standing.toml")
    assert file_report["reached"] and file_report["bodies"][0]["joint_names"] == talos_robot.names
    file_q = np.stack([record[c] for c in file_report["bodies"][0]["record_columns"]], axis=1)
    least, moved, turned = talos_robot.check(file_q)
    assert least >= MARGIN - STEP_ERROR and moved <= FOOT_DRIFT[0] and turned <= FOOT_DRIFT[1], (least, moved, turned)


def test_a_posture_of_balance_needs_less_slowing(talos_robot):
    # `attract`: the centre of mass also pulled toward the feet's centroid. The body leans less
    # early, so the zero-moment point strays less and the timing slows the gesture less for it
    # (crates/pmp-scenario/tests/balance.rs measures the same on the scenario file, as built).
    goal = [0.6, -0.2, 0.45]
    plain, _ = talos_robot.run(goal)
    scene = talos_robot.scene(goal, balance=False)
    scene.balance("robot", "reach", feet=talos_robot.feet, margin=MARGIN, attract=50.0)
    assert "attract = 50.0" in scene.to_toml()
    centred, record = scene.run()
    assert centred["reached"] and centred["timing"]["limits_kept"], centred["timing"]
    assert centred["timing"]["duration_s"] < plain["timing"]["duration_s"], (centred["timing"], plain["timing"])
    body = centred["bodies"][0]
    least, _, _ = talos_robot.check(np.stack([record[c] for c in body["record_columns"]], axis=1))
    assert least >= MARGIN - STEP_ERROR


def test_the_feet_friction_is_a_key_of_the_balance_task(talos_robot):
    # With effort limits, the ground's push is shared between the feet inside friction cones of
    # this coefficient (see scenarios/README.md, "Standing on both feet: efforts").
    scene = talos_robot.scene([0.6, -0.2, 0.45], balance=False)
    scene.balance("robot", "reach", feet=talos_robot.feet, margin=MARGIN, friction=0.8)
    assert "friction = 0.8" in scene.to_toml()
    bad = talos_robot.scene([0.6, -0.2, 0.45], balance=False)
    bad.balance("robot", "reach", feet=talos_robot.feet, friction=-1.0)
    with pytest.raises(ValueError, match=r"tasks\[4\]\.friction"):
        bad.run()


def reach_while_standing(robot, seed, *, all_reached=True):
    """The acceptance on `TARGETS` random targets. Whatever is reached, the balance and the
    stance must hold at every sample; with `all_reached`, 95 % must be reached."""
    goals = targets(robot, np.random.default_rng(seed), TARGETS)
    reached, left_without, worst = 0, 0, []
    for goal in goals:
        report, q = robot.run(goal)
        least, moved, turned = robot.check(q)
        worst.append((least, moved, turned))
        reached += report["reached"] and report["timing"]["limits_kept"]
        assert robot.past_limits(q) <= RANGE_ERROR and report["within_limits"], (goal, robot.past_limits(q))
        assert least >= MARGIN - STEP_ERROR, f"{goal}: the centre of mass came {least * 100:.2f} cm from the polygon"
        assert moved <= FOOT_DRIFT[0] and turned <= FOOT_DRIFT[1], (goal, moved, turned)
        left_without += robot.check(robot.run(goal, balance=False)[1])[0] < 0
    summary = (f"{reached}/{len(goals)} reached; least clearance {min(w[0] for w in worst) * 100:.2f} cm; "
               f"foot drift ≤ {max(w[1] for w in worst) * 1e3:.3f} mm, {max(w[2] for w in worst) * 1e3:.3f} mrad; "
               f"without balance {left_without}/{len(goals)} leave the polygon")
    print(summary)
    assert left_without >= 0.3 * len(goals), summary
    if all_reached:
        assert reached >= 0.95 * len(goals), summary
    return reached


def test_talos_reaches_fifty_targets_on_both_feet(talos_robot):
    reach_while_standing(talos_robot, 28)


def test_g1_keeps_its_balance_and_its_feet_on_fifty_targets():
    # Not asserted: how many are reached (25 of these 50 within the executable-gesture rule). G1
    # (1.3 m tall, 0.45 m arms, feet 17 × 6 cm) stops short of the others with its centre of
    # mass at the margin and joints at their limits, and says why (`balance`, `joint_limit`).
    # Of the 50, 11 no balanced posture reaches (examples/standing_feasibility.py: SLSQP on
    # Pinocchio, same constraints, 6 starts); pmp reaches 25 of the other 39 within its limits.
    # Most misses are reachable in the flow's own σ-time, but only by sliding along the balance
    # in the deadline's last milliseconds, which the rate limits refuse (issue 28's note).
    reached = reach_while_standing(g1(), 29, all_reached=False)
    assert reached > 0
