"""Robot and Chain: forward kinematics and Jacobians against `pmp fk` and against finite
differences, batches, pickling and the error paths."""

import json
import multiprocessing
import pickle
import subprocess

import numpy as np
import pytest

import pmp


def random_postures(chain, count, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(chain.lower, chain.upper, size=(count, chain.dof))


def cli_fk(pmp_cli, robot, tip, q, tmp_path):
    path = tmp_path / "q.json"
    path.write_text(json.dumps(q.tolist()))
    out = subprocess.run([pmp_cli, "fk", robot, "--tip", tip, "--q-file", str(path), "--json"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)["results"]


@pytest.mark.parametrize("name", ["paper_arm", "panda"])
def test_fk_and_jacobian_match_pmp_fk(name, request, pmp_cli, root, tmp_path):
    chain = request.getfixturevalue(name)
    robot = "builtin:paper-arm" if name == "paper_arm" else str(root / "robots" / "panda.urdf")
    q = random_postures(chain, 5, seed=3)
    reference = cli_fk(pmp_cli, robot, chain.tip, q, tmp_path)
    positions, rotations = chain.fk(q)
    jacobians = chain.jacobian(q)
    assert positions.shape == (5, 3) and rotations.shape == (5, 3, 3) and jacobians.shape == (5, 6, chain.dof)
    for i, r in enumerate(reference):
        # The same Rust code behind both doors, and JSON prints shortest round-trip floats:
        # the values are equal bit for bit.
        np.testing.assert_array_equal(positions[i], r["position"])
        np.testing.assert_array_equal(rotations[i], r["rotation"])
        np.testing.assert_array_equal(jacobians[i], r["jacobian"])
        # One posture gives the batch's row.
        p, rot = chain.fk(q[i])
        np.testing.assert_array_equal(p, positions[i])
        np.testing.assert_array_equal(rot, rotations[i])
        np.testing.assert_array_equal(chain.jacobian(q[i]), jacobians[i])


@pytest.mark.parametrize("name", ["paper_arm", "panda"])
def test_jacobian_matches_finite_differences(name, request):
    chain = request.getfixturevalue(name)
    h = 1e-6
    for q in random_postures(chain, 10, seed=4):
        j = chain.jacobian(q)
        p, r = chain.fk(q)
        for k in range(chain.dof):
            dq = np.zeros(chain.dof)
            dq[k] = h
            (pp, rp), (pm, rm) = chain.fk(q + dq), chain.fk(q - dq)
            linear = (pp - pm) / (2 * h)
            # ω from Ṙ Rᵀ (skew-symmetric to first order).
            w = (rp - rm) / (2 * h) @ r.T
            angular = np.array([w[2, 1], w[0, 2], w[1, 0]])
            # Central differences: truncation h²·|x'''| ≲ 1e-12 (links ≲ 1 m), rounding
            # ε·|x|/h ≈ 2e-16/1e-6 = 2e-10; 1e-8 covers both with margin.
            np.testing.assert_allclose(j[:3, k], linear, atol=1e-8)
            np.testing.assert_allclose(j[3:, k], angular, atol=1e-8)


def test_chain_description(panda, paper_arm):
    assert panda.dof == 7 and len(panda.joint_names) == 7 and panda.joint_names[0] == "panda_joint1"
    assert np.all(np.array(panda.lower) < np.array(panda.upper))
    assert panda.tip == "panda_link8" and panda.base is None
    assert panda.robot.root == "panda_link0"
    assert paper_arm.dof == 7
    np.testing.assert_allclose(paper_arm.mid, (np.array(paper_arm.lower) + paper_arm.upper) / 2)


def test_robot_and_chain_pickle(panda, paper_arm):
    for chain in (panda, paper_arm):
        copy = pickle.loads(pickle.dumps(chain))
        assert (copy.dof, copy.tip, copy.joint_names) == (chain.dof, chain.tip, chain.joint_names)
        q = random_postures(chain, 3, seed=5)
        np.testing.assert_array_equal(copy.fk(q)[0], chain.fk(q)[0])
    robot = pickle.loads(pickle.dumps(panda.robot))
    assert robot.name == "panda" and robot.path == panda.robot.path


def _reach_in_worker(args):
    chain, positions, rotations = args
    return pmp.reach(chain, positions, rotations, threads=1)["q"]


def test_chains_travel_to_worker_processes(panda):
    positions, rotations = panda.random_targets(8, seed=2)
    here = pmp.reach(panda, positions, rotations, threads=1)["q"]
    halves = [(panda, positions[:4], rotations[:4]), (panda, positions[4:], rotations[4:])]
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        there = np.concatenate(pool.map(_reach_in_worker, halves))
    # A chain rebuilt from its URDF text is the same model: the same postures bit for bit.
    np.testing.assert_array_equal(there, here)


def test_chain_errors(panda, root, tmp_path):
    with pytest.raises(pmp.InputError, match="panda_joint1, panda_joint2"):
        panda.fk(np.zeros(6))
    with pytest.raises(ValueError, match=r"q\[2\] is NaN"):
        panda.fk([0, 0, float("nan"), 0, 0, 0, 0])
    with pytest.raises(pmp.InputError, match=r"q\[1, 0\] is inf"):
        panda.jacobian([[0.0] * 7, [float("inf")] + [0.0] * 6])
    with pytest.raises(pmp.InputError, match="expected shape"):
        panda.fk(np.zeros((2, 2, 7)))
    with pytest.raises(pmp.InputError, match="no_such_link"):
        panda.robot.chain("no_such_link")
    with pytest.raises(pmp.InputError, match="own base"):
        pmp.Robot.paper_arm().chain("hand_tip", base="forearm")
    with pytest.raises(FileNotFoundError, match="missing.urdf"):
        pmp.Robot.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    with pytest.raises(pmp.InputError, match="malformed XML"):
        pmp.Robot.from_urdf(bad)
    with pytest.raises(pmp.InputError, match="xacro"):
        pmp.Robot.from_urdf(tmp_path / "arm.urdf.xacro")
