"""Inverse dynamics against Pinocchio's `rnea` on example-robot-data robots (both from pip:
`pin`, `example-robot-data`; skipped without them), and the rate limits read from URDF.

pmp cuts a chain base → tip and locks every other joint at 0, lumping the links those joints
carry into the moving bodies; Pinocchio gets the same robot from `buildReducedModel` with the
same joints locked at 0. Both then compute τ = M(q) q̈ + C(q, q̇) q̇ + g(q) on identical physics
in different summation orders: the difference is round-off (~1e-14 relative), so 1e-9 relative
(the acceptance bound of issue 24) fails only on a real disagreement."""

import importlib.metadata
from pathlib import Path

import numpy as np
import pytest

import pmp

pin = pytest.importorskip("pinocchio")


def robots_dir() -> Path:
    """example-robot-data's robots/ folder (the pip wheel ships the data, not always a module)."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    path = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))
    if not path.is_dir():
        pytest.skip(f"no example-robot-data robots at {path}")
    return path


# (URDF under example-robot-data's robots/, tip link): the base is the URDF's root, so the
# chain's base frame is Pinocchio's world frame and gravity is the same vector in both.
ROBOTS = [
    # Fingers locked at 0 (the mimic follows its locked master at 0 in both).
    ("panda_description/urdf/panda.urdf", "panda_hand"),
    ("ur_description/urdf/ur5_robot.urdf", "tool0"),
    # The torso joints move; head, right arm and gripper ride on the torso or the arm, the legs
    # hang off the base (they carry nothing).
    ("talos_data/robots/talos_reduced.urdf", "arm_left_7_link"),
    # One leg of a quadruped: the other legs hang off the base.
    ("solo_description/robots/solo12.urdf", "FL_FOOT"),
    # Continuous joints (Pinocchio's cos/sin joints).
    ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),
]

RELATIVE = 1e-9


def reduced_pinocchio(urdf: Path, moving: list):
    """Pinocchio's model of `urdf` with every joint not in `moving` locked at 0."""
    full = pin.buildModelFromUrdf(str(urdf))
    locked = [j for j in range(1, full.njoints) if full.names[j] not in moving]
    return pin.buildReducedModel(full, locked, pin.neutral(full))


def to_pinocchio(model, names, q, v, a):
    """pmp's (q, v, a) in Pinocchio's joint order and representation (cos, sin for a
    continuous joint)."""
    qp, vp, ap = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)
    for k, name in enumerate(names):
        joint = model.joints[model.getJointId(name)]
        if joint.nq == 2:
            qp[joint.idx_q : joint.idx_q + 2] = np.cos(q[k]), np.sin(q[k])
        else:
            qp[joint.idx_q] = q[k]
        vp[joint.idx_v], ap[joint.idx_v] = v[k], a[k]
    return qp, vp, ap


@pytest.mark.parametrize("urdf,tip", ROBOTS, ids=[r[1] for r in ROBOTS])
def test_rnea_matches_pinocchio(urdf, tip):
    path = robots_dir() / urdf
    if not path.exists():
        pytest.skip(f"{urdf} is not in this example-robot-data")
    chain = pmp.Robot.from_urdf(path).chain(tip)
    assert chain.has_inertia
    names = chain.joint_names
    model = reduced_pinocchio(path, names)
    data = model.createData()
    assert model.nv == chain.dof, (model.nv, chain.dof)
    rng = np.random.default_rng(24)
    lower = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    upper = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
    worst = 0.0
    for _ in range(50):
        q = rng.uniform(lower, upper)
        v = rng.uniform(-2.0, 2.0, chain.dof)
        a = rng.uniform(-5.0, 5.0, chain.dof)
        tau = chain.rnea(q, v, a)
        qp, vp, ap = to_pinocchio(model, names, q, v, a)
        expect_p = pin.rnea(model, data, qp, vp, ap)
        expect = np.array([expect_p[model.joints[model.getJointId(n)].idx_v] for n in names])
        worst = max(worst, np.max(np.abs(tau - expect)) / np.max(np.abs(expect)))
    print(f"{urdf} → {tip}: {chain.dof} DoF, max relative difference {worst:.2e}")
    assert worst <= RELATIVE


def test_a_chain_based_below_the_root_takes_gravity_in_its_base_frame():
    """panda_link3 → panda_hand, joints 1-3 locked at 0: the re-rooted chain's torques are
    Pinocchio's once gravity is given in panda_link3's axes, g_base = Rᵀ g with R the base's
    world rotation. (No joint torque depends on the links above its joint, so this checks the
    re-rooting and the gravity frame, not the rule that the links above the base carry nothing:
    `moving_mass` in the Rust tests does.)"""
    path = robots_dir() / "panda_description/urdf/panda.urdf"
    chain = pmp.Robot.from_urdf(path).chain("panda_hand", base="panda_link3")
    names = chain.joint_names
    assert names == [f"panda_joint{k}" for k in range(4, 8)]
    model = reduced_pinocchio(path, names)
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    rotation = data.oMf[model.getFrameId("panda_link3")].rotation
    gravity = rotation.T @ np.array([0.0, 0.0, -9.81])
    rng = np.random.default_rng(5)
    worst = 0.0
    for _ in range(50):
        q = rng.uniform(chain.lower, chain.upper)
        v, a = rng.uniform(-2, 2, chain.dof), rng.uniform(-5, 5, chain.dof)
        tau = chain.rnea(q, v, a, gravity=tuple(gravity))
        qp, vp, ap = to_pinocchio(model, names, q, v, a)
        expect_p = pin.rnea(model, data, qp, vp, ap)
        expect = np.array([expect_p[model.joints[model.getJointId(n)].idx_v] for n in names])
        worst = max(worst, np.max(np.abs(tau - expect)) / np.max(np.abs(expect)))
    print(f"panda_link3 → panda_hand: max relative difference {worst:.2e}")
    assert worst <= RELATIVE


def test_batches_and_gravity_torques():
    path = robots_dir() / "ur_description/urdf/ur5_robot.urdf"
    chain = pmp.Robot.from_urdf(path).chain("tool0")
    rng = np.random.default_rng(3)
    q, v, a = (rng.uniform(-1, 1, (4, chain.dof)) for _ in range(3))
    batch = chain.rnea(q, v, a)
    assert batch.shape == (4, chain.dof)
    for i in range(4):
        assert np.array_equal(batch[i], chain.rnea(q[i], v[i], a[i]))
    zero = np.zeros(chain.dof)
    assert np.array_equal(chain.gravity_torques(q[0]), chain.rnea(q[0], zero, zero))
    # Gravity reversed reverses the gravity torques.
    assert np.allclose(chain.gravity_torques(q[0], gravity=(0, 0, 9.81)), -chain.gravity_torques(q[0]), rtol=1e-13)


def test_bad_input_is_an_input_error(panda):
    n = panda.dof
    with pytest.raises(pmp.InputError, match="v"):
        panda.rnea(np.zeros(n), np.zeros(n + 1), np.zeros(n))
    with pytest.raises(pmp.InputError, match="finite"):
        panda.rnea(np.zeros(n), np.zeros(n), np.full(n, np.nan))
    with pytest.raises(pmp.InputError, match="same shape"):
        panda.rnea(np.zeros((2, n)), np.zeros(n), np.zeros(n))
    with pytest.raises(pmp.InputError, match="gravity"):
        panda.gravity_torques(np.zeros(n), gravity=(0, float("nan"), 0))


def test_rate_limits_from_urdf(root):
    chain = pmp.Robot.from_urdf(root / "robots" / "iiwa14.urdf").chain("iiwa_link_ee")
    assert chain.effort_limits == [320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0]
    assert np.allclose(chain.velocity_limits, np.radians([85, 85, 100, 75, 130, 135, 135]), rtol=1e-15)
    text = """<robot name="r"><link name="a"/><link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="-1" upper="1" effort="0" velocity="0"/></joint></robot>"""
    zero = pmp.Robot.from_urdf_str(text).chain("b")
    # 0 means "not given", as urdfdom reads it.
    assert zero.velocity_limits == [float("inf")] and zero.effort_limits == [float("inf")]
    assert not zero.has_inertia
    assert np.array_equal(zero.rnea([0.3], [1.0], [2.0]), [0.0])
    assert not pmp.Robot.paper_arm().chain("hand_tip").has_inertia
