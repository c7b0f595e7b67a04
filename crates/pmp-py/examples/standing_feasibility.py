"""Which of the standing-reach acceptance targets any balanced posture reaches at all.

For each of `tests/test_standing.py`'s 50 random targets (same robot, same seed), this asks an
independent solver, SciPy's SLSQP on Pinocchio's kinematics, for the posture nearest the target
under the same constraints as pmp's scene: the centre of mass's ground projection inside the
feet's polygon by the 1 cm margin, the right foot's pose relative to the left sole unchanged
(equality), every joint inside the URDF's range. It starts from the standing posture and from 5
random perturbations of it (σ = 0.3 rad) and keeps the best feasible answer: an upper bound on
the distance no balanced posture can close. Beside it, pmp's run of the test's scene.

    pip install pin example-robot-data scipy
    python crates/pmp-py/examples/standing_feasibility.py g1      # or talos
"""

import json
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.optimize import minimize

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import test_standing as ts  # noqa: E402  (the test's robots, targets and scene)

STARTS, SPREAD = 5, 0.3


def solver(robot):
    """The nearest balanced posture to a goal: (distance, posture) or (None, None)."""
    m, d = robot.model, robot.data
    fl, fr, fh = (m.getFrameId(f) for f in (robot.left, robot.right, robot.hand))
    pin.framesForwardKinematics(m, d, robot.pin_q(robot.q0))
    sole = d.oMf[fl].inverse()
    right0 = sole * d.oMf[fr]
    corners = [tuple(sole.act(d.oMf[m.getFrameId(f)].act(p))[:2]) for f in robot.feet for p in robot.foot_points]
    polygon = ts.hull(corners)
    edges = []
    for a, b in zip(polygon, polygon[1:] + polygon[:1]):
        a, b = np.array(a), np.array(b)
        e = (b - a) / np.linalg.norm(b - a)
        edges.append((np.array([-e[1], e[0]]), a))
    bounds = list(zip(robot.lower, robot.upper))

    def kinematics(q):
        qp = robot.pin_q(q)
        com = pin.centerOfMass(m, d, qp)
        pin.framesForwardKinematics(m, d, qp)
        s = d.oMf[fl].inverse()
        return s.act(com), (s * d.oMf[fh]).translation, s * d.oMf[fr]

    def clearances(q):
        return np.array([n @ (kinematics(q)[0][:2] - a) - ts.MARGIN for n, a in edges])

    def stance(q):
        right = kinematics(q)[2]
        return np.concatenate([right.translation - right0.translation, pin.log3(right0.rotation.T @ right.rotation)])

    constraints = [{"type": "ineq", "fun": clearances}, {"type": "eq", "fun": stance}]
    rng = np.random.default_rng(1)

    def nearest(goal):
        goal = np.asarray(goal)
        starts = [robot.q0] + [np.clip(robot.q0 + rng.normal(0, SPREAD, len(robot.q0)), robot.lower, robot.upper)
                               for _ in range(STARTS)]
        best = (None, None)
        for q0 in starts:
            r = minimize(lambda q: 0.5 * np.sum((kinematics(q)[1] - goal) ** 2), q0, method="SLSQP", bounds=bounds,
                         constraints=constraints, options={"maxiter": 300, "ftol": 1e-12})
            feasible = clearances(r.x).min() >= -1e-4 and np.linalg.norm(stance(r.x)[:3]) < 1e-4
            error = float(np.linalg.norm(kinematics(r.x)[1] - goal))
            if feasible and (best[0] is None or error < best[0]):
                best = (error, r.x)
            if best[0] is not None and best[0] < 1e-4:
                break
        return best

    return nearest


def main(name):
    robot, seed = (ts.g1(), 29) if name == "g1" else (ts.talos(Path(__file__).resolve().parents[3]), 28)
    goals = ts.targets(robot, np.random.default_rng(seed), ts.TARGETS)
    nearest = solver(robot)
    rows = []
    for goal in goals:
        report, q = robot.run(goal)
        best, _ = nearest(goal)
        rows.append({"goal": [round(g, 3) for g in goal], "pmp_error_m": report["tasks"][0]["error"],
                     "pmp_reached": bool(report["reached"] and report["timing"]["limits_kept"]),
                     "pmp_duration_s": report["timing"]["duration_s"], "balanced_best_m": best})
        print(json.dumps(rows[-1]), flush=True)
    feasible = [r for r in rows if r["balanced_best_m"] is not None and r["balanced_best_m"] < 1e-3]
    print(f"{name}: {len(feasible)}/{len(rows)} targets reachable by a balanced posture (SLSQP, "
          f"{STARTS + 1} starts); pmp reaches {sum(r['pmp_reached'] for r in rows)}/{len(rows)}, "
          f"{sum(r['pmp_reached'] for r in feasible)}/{len(feasible)} of the reachable ones")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "g1")
