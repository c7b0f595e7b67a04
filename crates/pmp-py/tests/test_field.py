"""A field defined in Python: the paper's position field (Eqs. 7, 18) written in Python gives
the built-in field's gesture; exceptions and bad returns stop the gesture with a GestureError."""

import math

import numpy as np
import pytest

import pmp

Q0 = np.radians([0, 0, 0, 30, 0, 0, 0])
OFFSET = np.array([0.3, -0.4, -0.3])
K1, K2, T = 1.0, 50.0, 1.0


def minimum_jerk_sigma(t):
    """σ = −ln(1 − ξ(t)) of the terminal gate Γ(0, T): ξ the minimum-jerk polynomial."""
    tau = min(max(t / T, 0.0), 1.0)
    xi = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    return math.inf if xi >= 1.0 else -math.log1p(-xi)


def scene(field=None, tolerance=None):
    s = pmp.Scene(record_interval=0.01, tolerance=tolerance)
    s.body("arm", "builtin:paper-arm", q0=Q0)
    s.gate("reach", T)
    if field is None:
        s.position("arm", "hand_tip", "reach", goal_offset=OFFSET, k1=K1, k2=K2, name="hand")
    else:
        s.field("arm", "reach", field, frame="hand_tip", gating="shared", stiffness=K2, name="hand")
    return s


def test_python_position_field_gives_the_built_in_gesture(paper_arm):
    p0, _ = paper_arm.fk(Q0)
    goal = p0 + OFFSET
    calls = []

    def position_field(t, q, position, rotation):
        calls.append(t)
        # Block A: p_T(σ) = P + e^(−K1 σ)(p0 − P); Eq. 7: F = K2 (p_T − x).
        target = goal + math.exp(-K1 * minimum_jerk_sigma(t)) * (p0 - goal)
        return K2 * (target - position)

    # The same ODE integrated by the adaptive Rosenbrock method twice: with the built-in field
    # (its exact stiffness) and with the Python one (the Gauss–Newton K2 JᵀJ only), so the steps
    # differ and each record is within the integrator's global error of the exact flow. The two
    # must then converge to each other as the tolerance tightens.
    differences = {}
    for tolerance in (1e-5, 1e-9):
        _, builtin = scene(tolerance=tolerance).run()
        report, python = scene(position_field, tolerance=tolerance).run()
        q_columns = [name for name in builtin if name.startswith("arm.q")]
        assert len(q_columns) == 7
        differences[tolerance] = max(np.abs(python[n] - builtin[n]).max() for n in q_columns)
    assert len(calls) > 1000
    # Measured: 2.8e-5 rad at 1e-5, 1.8e-7 rad at 1e-9. A wrong force, sign, point or gate
    # would leave a difference of the size of the motion (~1 rad) at every tolerance.
    assert differences[1e-9] < 1e-6 and differences[1e-9] < differences[1e-5] / 10, differences
    p_end, _ = paper_arm.fk(report["bodies"][0]["q_rad"])
    assert np.linalg.norm(p_end - goal) < 1e-6


def test_wrench_and_point():
    seen = []

    def push(t, q, position, rotation):
        seen.append((position.copy(), rotation.copy()))
        return np.array([0.0, 0.0, 0.0, 0.0, 0.0, 1.0])  # a moment about z only

    s = pmp.Scene()
    s.body("arm", "builtin:paper-arm", q0=Q0)
    s.gate("reach", 1.0)
    s.field("arm", "reach", push, frame="hand_tip", gating="shared", point=[0.0, 0.0, 0.1])
    report, record = s.run()
    chain = pmp.Robot.paper_arm().chain("hand_tip")
    position0, rotation0 = seen[0]
    np.testing.assert_allclose(position0, chain.fk(Q0)[0] + rotation0 @ [0, 0, 0.1], atol=1e-12)
    # A pure moment M turns the hand about z: Jᵀ maps it onto joint i as τᵢ = aᵢ·M (Eq. 8), aᵢ the
    # joint's axis (the Jacobian's angular rows), so at the start only the joints whose axes have
    # a z component move. The others start only once the moving ones have turned their axes:
    # their motion at the first record sample is second order in the gate's progress σ (σ = 1e-5
    # at t = 0.01 of a 1 s minimum-jerk gate), ~1e-5 of the first-order joints'; 1e-3 is the bound.
    a_z = chain.jacobian(Q0)[5]
    columns = [name for name in record if name.startswith("arm.q")]
    assert len(columns) == 7
    k = int(np.argmax(record["t_s"] > 0))
    dq = np.array([record[c][k] - record[c][0] for c in columns])
    moving, still = np.abs(a_z) > 0.1, np.abs(a_z) < 1e-12
    assert moving.any() and still.any() and (moving | still).all(), a_z
    assert np.abs(dq[still]).max() <= 1e-3 * np.abs(dq[moving]).max(), (dq, a_z)
    # And those move the way the moment turns them (the compliance is positive).
    assert (np.sign(dq[moving]) == np.sign(a_z[moving])).all(), (dq, a_z)
    assert np.abs(np.array(report["bodies"][0]["q_rad"]) - Q0).max() > 1e-3


def test_field_errors():
    class Boom(Exception):
        pass

    def raises(t, q, position, rotation):
        if t > 0.3:
            raise Boom("the user's bug")
        return np.zeros(3)

    with pytest.raises(pmp.GestureError, match="the user's bug") as caught:
        scene(raises).run()
    assert isinstance(caught.value.__cause__, Boom)
    with pytest.raises(RuntimeError, match=r"expected a force \(3,\) or a wrench \(6,\)"):
        scene(lambda t, q, p, r: np.zeros(4)).run()
    with pytest.raises(pmp.GestureError, match="must be finite"):
        scene(lambda t, q, p, r: [math.nan, 0.0, 0.0]).run()
    s = scene(lambda t, q, p, r: np.zeros(3))
    s.field("arm", "reach", lambda t, q, p, r: np.zeros(3), frame="no_frame", gating="shared")
    with pytest.raises(pmp.InputError, match=r"fields\[1\]"):
        s.run()
    with pytest.raises(pmp.InputError, match="callable"):
        pmp.Scene().field("arm", "reach", 3, frame="hand_tip", gating="shared")
