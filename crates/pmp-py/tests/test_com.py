"""The centre of mass and its Jacobian against Pinocchio's `centerOfMass` and
`jacobianCenterOfMass` on example-robot-data humanoids and quadrupeds (both from pip: `pin`,
`example-robot-data`; skipped without them).

pmp cuts a chain from the robot's root to a tip and locks every other joint at 0; its model
still carries every link (lumped into the moving bodies, or fixed to the base). Pinocchio's
model is the whole robot on a free-flyer root joint at the identity, the other joints at 0: a
fixed-base Pinocchio model leaves the links fixed to its root out of `centerOfMass` (they ride
on the universe), and a standing robot's centre of mass must count its pelvis. Both sum the
same masses at the same poses in another order: the difference is round-off (~1e-15 m), so
1e-9 m fails only on a real disagreement (a missing link, a wrong frame)."""

import numpy as np
import pytest

import pmp
from test_dynamics import robots_dir, to_pinocchio

pin = pytest.importorskip("pinocchio")

ROBOTS = [
    ("talos_data/robots/talos_full_v2.urdf", "arm_left_7_link"),
    ("g1_description/urdf/g1_29dof_rev_1_0.urdf", "left_wrist_yaw_link"),
    ("solo_description/robots/solo12.urdf", "FL_FOOT"),
    ("anymal_c_simple_description/urdf/anymal.urdf", "LF_FOOT"),
]

TOLERANCE = 1e-9


def random_postures(chain, count, seed):
    rng = np.random.default_rng(seed)
    lower, upper = np.array(chain.lower), np.array(chain.upper)
    lower, upper = np.where(np.isfinite(lower), lower, -np.pi), np.where(np.isfinite(upper), upper, np.pi)
    return [lower + (upper - lower) * rng.random(chain.dof) for _ in range(count)]


@pytest.mark.parametrize("urdf,tip", ROBOTS, ids=[r[1] for r in ROBOTS])
def test_center_of_mass_matches_pinocchio(urdf, tip):
    path = robots_dir() / urdf
    if not path.exists():
        pytest.skip(f"{urdf} is not in this example-robot-data")
    robot = pmp.Robot.from_urdf(path)
    if tip not in robot.links:
        pytest.skip(f"{tip} is not a link of {urdf}")
    chain = robot.chain(tip)
    names = chain.joint_names
    model = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    # Every link counts: the chain's model weighs what the whole robot weighs.
    total = pin.computeTotalMass(model)
    assert abs(chain.total_mass - total) < 1e-9 * total, (chain.total_mass, total)
    data = model.createData()
    for q in random_postures(chain, 5, seed=3):
        qp, _, _ = to_pinocchio(model, names, q, np.zeros_like(q), np.zeros_like(q))
        expected = pin.centerOfMass(model, data, qp)
        got = chain.center_of_mass(q)
        assert np.abs(got - expected).max() < TOLERANCE, (got, expected)
        jp = pin.jacobianCenterOfMass(model, data, qp)
        columns = [model.joints[model.getJointId(n)].idx_v for n in names]
        jac = chain.com_jacobian(q)
        assert jac.shape == (3, chain.dof)
        assert np.abs(jac - jp[:, columns]).max() < TOLERANCE, np.abs(jac - jp[:, columns]).max()
    # A batch gives one row per configuration.
    batch = np.array(random_postures(chain, 3, seed=4))
    assert chain.center_of_mass(batch).shape == (3, 3)


def test_a_chain_without_mass_has_no_centre_of_mass():
    chain = pmp.Robot.paper_arm().chain("hand_tip")
    with pytest.raises(ValueError, match="no mass"):
        chain.center_of_mass(chain.mid)
