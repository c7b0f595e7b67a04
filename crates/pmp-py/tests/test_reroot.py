"""Chains rooted anywhere against Pinocchio on example-robot-data humanoids (pip `pin`,
`example-robot-data`; skipped without them): a chain from a sole to a hand runs the leg's joints
in reverse. Pinocchio computes both frames in the URDF's own root; the pose of the hand seen from
the sole is oMf[sole]⁻¹ oMf[hand], and its Jacobian (sole axes, linear rows at the hand) is
R_sᵀ [J_h,v − J_s,v + [p_h − p_s]× J_s,ω ; J_h,ω − J_s,ω] with both Jacobians LOCAL_WORLD_ALIGNED.
The whole body's centre of mass seen from the sole is oMf[sole]⁻¹ applied to Pinocchio's
`centerOfMass` on the free-flyer model at the identity. Same kinematics, other summation order:
1e-9 fails only on a real disagreement (an axis sign, a frame, a link left out)."""

import numpy as np
import pytest

import pmp
from test_dynamics import robots_dir, to_pinocchio

pin = pytest.importorskip("pinocchio")

CHAINS = [
    ("talos_data/robots/talos_full_v2.urdf", "left_sole_link", "gripper_left_base_link"),
    ("talos_data/robots/talos_full_v2.urdf", "right_sole_link", "left_sole_link"),
    ("g1_description/urdf/g1_29dof_rev_1_0.urdf", "left_ankle_roll_link", "right_wrist_yaw_link"),
    ("romeo_description/urdf/romeo.urdf", "l_sole", "RWristRollLink"),
]

TOLERANCE = 1e-9


def skew(v):
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


@pytest.mark.parametrize("urdf,base,tip", CHAINS, ids=[f"{c[1]}->{c[2]}" for c in CHAINS])
def test_a_rerooted_chain_matches_pinocchio(urdf, base, tip):
    path = robots_dir() / urdf
    if not path.exists():
        pytest.skip(f"{urdf} is not in this example-robot-data")
    robot = pmp.Robot.from_urdf(path)
    if base not in robot.links or tip not in robot.links:
        pytest.skip(f"{base} or {tip} is not a link of {urdf}")
    chain = robot.chain(tip, base=base)
    names = chain.joint_names
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    # The centre of mass needs every link, the root's too: the free-flyer model at the identity.
    flyer = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    flyer_data = flyer.createData()
    fb, ft = model.getFrameId(base), model.getFrameId(tip)
    rng = np.random.default_rng(11)
    lower, upper = np.array(chain.lower), np.array(chain.upper)
    lower, upper = np.where(np.isfinite(lower), lower, -np.pi), np.where(np.isfinite(upper), upper, np.pi)
    for _ in range(5):
        q = lower + (upper - lower) * rng.random(chain.dof)
        qp, _, _ = to_pinocchio(model, names, q, np.zeros_like(q), np.zeros_like(q))
        pin.forwardKinematics(model, data, qp)
        pin.updateFramePlacements(model, data)
        relative = data.oMf[fb].inverse() * data.oMf[ft]
        position, rotation = chain.fk(q)
        assert np.abs(position - relative.translation).max() < TOLERANCE
        assert np.abs(rotation - relative.rotation).max() < TOLERANCE
        pin.computeJointJacobians(model, data, qp)
        frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        js, jt = pin.getFrameJacobian(model, data, fb, frame), pin.getFrameJacobian(model, data, ft, frame)
        rs, d = data.oMf[fb].rotation, data.oMf[ft].translation - data.oMf[fb].translation
        linear = rs.T @ (jt[:3] - js[:3] + skew(d) @ js[3:])
        angular = rs.T @ (jt[3:] - js[3:])
        columns = [model.joints[model.getJointId(n)].idx_v for n in names]
        expected = np.vstack([linear, angular])[:, columns]
        got = chain.jacobian(q)
        assert np.abs(got - expected).max() < TOLERANCE, np.abs(got - expected).max()
        # The whole body's centre of mass, seen from the new root: the reversed joints carry
        # the links above them.
        qf, _, _ = to_pinocchio(flyer, names, q, np.zeros_like(q), np.zeros_like(q))
        com = data.oMf[fb].actInv(pin.centerOfMass(flyer, flyer_data, qf))
        assert np.abs(chain.center_of_mass(q) - com).max() < TOLERANCE
