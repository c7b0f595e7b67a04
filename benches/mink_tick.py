#!/usr/bin/env python3
"""Per-tick cost of mink (differential IK as a QP, github.com/kevinzakka/mink) on pmp's Panda reach.

The reach: robots/panda.urdf in MuJoCo, the "ready" posture q0 = [0, -45, 0, -135, 0, 90, 45]°
(flange panda_link8 near (0.307, 0, 0.590) m in the base frame), goal = flange + (0.15, 0.45,
-0.35) m (0.59 m away), 1.5 s at 1 kHz. mink runs one QP a tick (dt = 1 ms): a FrameTask on the
flange (position cost 1, orientation cost 0), a PostureTask toward q0 (cost 1e-2), and as limits
ConfigurationLimit, VelocityLimit (the URDF's velocities) and, with the ball, a
CollisionAvoidanceLimit between every arm geom and a ball of radius 0.08 m at the straight path's
midpoint (minimum distance 0.01 m, detection 0.1 m). Each tick is
``solve_ik`` + ``integrate_inplace``, timed with perf_counter_ns: what a control loop pays.

Two targets for the flange task:
  step     the task's target is the goal from t = 0 (mink's usual use: it goes as fast as the
           velocity limits let it, so its accelerations are not limited at all);
  minjerk  the target moves from start to goal along the straight line on a minimum-jerk
           profile of 1.5 s (a smooth reference, as a planner would give it).
Two scenes: free (no ball, no collision limit) and ball.

Reported per case: per-tick median / p90 / p99 / max (µs), peak |q̇| / URDF velocity limit and
peak |q̈| / Franka's acceleration limit (central differences of the 1 ms postures, the arm at
rest in q0 before t = 0), the final flange error, and, with the ball, the least flange-to-ball
and arm-to-ball distances (MuJoCo's mj_geomDistance).

    python benches/mink_tick.py [--solver daqp] [--json OUT.json] [--runs 1]

Needs ``pip install mink mujoco numpy qpsolvers daqp``.
"""

import argparse
from importlib import metadata
import json
import platform
import statistics
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import mink
import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PANDA = ROOT / "robots" / "panda.urdf"
Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
GOAL_OFFSET = np.array([0.15, 0.45, -0.35])  # m, base frame
BALL_RADIUS = 0.08
DT = 1e-3  # s: 1 kHz
DURATION = 1.5  # s
# Franka's published joint acceleration limits (rad/s²), FCI "Limits for Panda".
FRANKA_ACCELERATION = np.array([15, 7.5, 10, 12.5, 15, 20, 20], dtype=float)
MIN_DISTANCE, DETECTION = 0.01, 0.1  # m: CollisionAvoidanceLimit's margins
POSTURE_COST, DAMPING = 1e-2, 1e-3


def urdf_arm() -> tuple[list[str], np.ndarray, np.ndarray]:
    """Moving joint names and velocity limits, and the flange's offset in panda_link7."""
    root = ET.parse(PANDA).getroot()
    names, velocity, flange = [], [], None
    for joint in root.findall("joint"):
        if joint.get("type") in ("revolute", "prismatic", "continuous"):
            names.append(joint.get("name"))
            velocity.append(float(joint.find("limit").get("velocity")))
        elif joint.find("child").get("link") == "panda_link8":
            # MuJoCo fuses the massless panda_link8 into panda_link7; a site stands for it.
            assert joint.find("parent").get("link") == "panda_link7"
            flange = [float(v) for v in joint.find("origin").get("xyz").split()]
    return names, np.array(velocity), np.array(flange)


def build_model(ball_centre: np.ndarray | None) -> mujoco.MjModel:
    """The URDF through MjSpec, a "flange" site, and a static ball geom in the worldbody."""
    _, _, flange = urdf_arm()
    spec = mujoco.MjSpec.from_file(str(PANDA))
    spec.option.timestep = DT
    spec.body("panda_link7").add_site(name="flange", pos=flange)
    if ball_centre is not None:
        spec.worldbody.add_geom(
            name="ball",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[BALL_RADIUS, 0, 0],
            pos=ball_centre,
        )
    return spec.compile()


def arm_geoms(model: mujoco.MjModel) -> list[int]:
    """Geoms on moving bodies (panda_link0's are welded to the world, as the ball is)."""
    return [g for g in range(model.ngeom) if model.body_weldid[model.geom_bodyid[g]] != 0]


def start_and_goal() -> tuple[np.ndarray, np.ndarray]:
    model = build_model(None)
    data = mujoco.MjData(model)
    data.qpos[:] = Q0
    mujoco.mj_kinematics(model, data)
    start = data.site("flange").xpos.copy()
    return start, start + GOAL_OFFSET


def min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s**3 * (10 - 15 * s + 6 * s**2)


def run(scene: str, target: str, solver: str) -> dict:
    """One 1.5 s reach; per-tick times and the motion's peaks."""
    names, vmax, _ = urdf_arm()
    start, goal = start_and_goal()
    centre = 0.5 * (start + goal) if scene == "ball" else None
    model = build_model(centre)
    configuration = mink.Configuration(model)
    configuration.update(Q0.copy())

    flange = mink.FrameTask("flange", "site", position_cost=1.0, orientation_cost=0.0)
    posture = mink.PostureTask(model, cost=POSTURE_COST)
    posture.set_target(Q0.copy())
    rotation = configuration.get_transform_frame_to_world("flange", "site").rotation()

    def place(p: np.ndarray) -> None:
        flange.set_target(mink.SE3.from_rotation_and_translation(rotation, p))

    place(goal if target == "step" else start)
    tasks = [flange, posture]
    limits = [
        mink.ConfigurationLimit(model),
        mink.VelocityLimit(model, dict(zip(names, vmax))),
    ]
    if centre is not None:
        collision = mink.CollisionAvoidanceLimit(
            model,
            geom_pairs=[(arm_geoms(model), ["ball"])],
            minimum_distance_from_collisions=MIN_DISTANCE,
            collision_detection_distance=DETECTION,
        )
        limits.append(collision)

    # One untimed solve (not integrated) so that imports and first-call set-up stay out.
    mink.solve_ik(configuration, tasks, DT, solver, DAMPING, limits=limits)

    ticks = int(round(DURATION / DT))
    times = np.empty(ticks)
    q = np.empty((ticks + 1, model.nq))
    q[0] = configuration.q
    for k in range(ticks):
        if target == "minjerk":
            place(start + min_jerk((k + 1) * DT / DURATION) * (goal - start))
        t0 = time.perf_counter_ns()
        v = mink.solve_ik(configuration, tasks, DT, solver, DAMPING, limits=limits)
        configuration.integrate_inplace(v, DT)
        times[k] = time.perf_counter_ns() - t0
        q[k + 1] = configuration.q

    # Central differences, the arm at rest in q0 before t = 0.
    qe = np.vstack([q[:1], q])
    qd = (qe[2:] - qe[:-2]) / (2 * DT)
    qdd = (qe[2:] - 2 * qe[1:-1] + qe[:-2]) / DT**2
    speed = np.abs(qd).max(axis=0) / vmax
    accel = np.abs(qdd).max(axis=0) / FRANKA_ACCELERATION

    result = {
        "scene": scene,
        "target": target,
        "solver": solver,
        "ticks": ticks,
        "tick_us": {
            "median": float(np.median(times) / 1e3),
            "p90": float(np.percentile(times, 90) / 1e3),
            "p99": float(np.percentile(times, 99) / 1e3),
            "max": float(times.max() / 1e3),
        },
        "peak_speed_ratio": float(speed.max()),
        "peak_speed_joint": int(speed.argmax()) + 1,
        "peak_accel_ratio": float(accel.max()),
        "peak_accel_joint": int(accel.argmax()) + 1,
        "peak_accel_t_s": float(np.abs(qdd / FRANKA_ACCELERATION).max(axis=1).argmax() * DT),
        "accel_over_limit_ticks": int((np.abs(qdd) > FRANKA_ACCELERATION).any(axis=1).sum()),
        "final_error_m": float(np.linalg.norm(final_flange(model, q[-1]) - goal)),
        "start": start.tolist(),
        "goal": goal.tolist(),
    }
    if centre is not None:
        result["ball_centre"] = centre.tolist()
        result["collision_pairs"] = len(collision.geom_id_pairs)
        result.update(clearances(model, q, centre))
    return result


def final_flange(model: mujoco.MjModel, q: np.ndarray) -> np.ndarray:
    data = mujoco.MjData(model)
    data.qpos[:] = q
    mujoco.mj_kinematics(model, data)
    return data.site("flange").xpos.copy()


def clearances(model: mujoco.MjModel, q: np.ndarray, centre: np.ndarray) -> dict:
    """Least flange-to-ball-surface and arm-geom-to-ball distances over the reach (m)."""
    data = mujoco.MjData(model)
    ball = model.geom("ball").id
    geoms = arm_geoms(model)
    fromto = np.zeros(6)
    flange_min, arm_min = np.inf, np.inf
    for qk in q:
        data.qpos[:] = qk
        mujoco.mj_kinematics(model, data)
        flange_min = min(flange_min, np.linalg.norm(data.site("flange").xpos - centre) - BALL_RADIUS)
        for g in geoms:
            arm_min = min(arm_min, mujoco.mj_geomDistance(model, data, g, ball, 1.0, fromto))
    return {"min_flange_ball_m": float(flange_min), "min_arm_ball_m": float(arm_min)}


def table(rows: list[dict]) -> str:
    out = [
        "| scene | target | median µs | p90 µs | p99 µs | max µs "
        "| peak q̇/limit | peak q̈/limit | final error mm | arm–ball min mm |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        t = r["tick_us"]
        ball = f"{1e3 * r['min_arm_ball_m']:.1f}" if "min_arm_ball_m" in r else "–"
        out.append(
            f"| {r['scene']} | {r['target']} | {t['median']:.0f} | {t['p90']:.0f} | "
            f"{t['p99']:.0f} | {t['max']:.0f} | {r['peak_speed_ratio']:.2f} (j{r['peak_speed_joint']}) | "
            f"{r['peak_accel_ratio']:.1f} (j{r['peak_accel_joint']}) | "
            f"{1e3 * r['final_error_m']:.2f} | {ball} |"
        )
    return "\n".join(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--solver", default="daqp", help="qpsolvers backend (daqp, quadprog, osqp)")
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("--runs", type=int, default=1, help="repeat every case; report the median of medians")
    parser.add_argument("--scenes", default="free,ball")
    parser.add_argument("--targets", default="step,minjerk")
    args = parser.parse_args()

    cases = [(s, t) for s in args.scenes.split(",") for t in args.targets.split(",")]
    # Rounds interleave the cases, so that a slow spell of the machine hits all of them.
    runs = [run(s, t, args.solver) | {"round": k} for k in range(args.runs) for s, t in cases]
    rows = []
    for scene, target in cases:
        reps = [r for r in runs if (r["scene"], r["target"]) == (scene, target)]
        # The run with the median per-tick median gives the motion's numbers (they are the
        # same every round: the solve is deterministic).
        row = dict(sorted(reps, key=lambda r: r["tick_us"]["median"])[len(reps) // 2])
        row["runs_tick_us"] = [r["tick_us"] for r in reps]
        # Per-tick statistics over the rounds: median of medians (of p90s, p99s), max of maxima.
        row["tick_us"] = {
            key: (max if key == "max" else statistics.median)(r["tick_us"][key] for r in reps)
            for key in ("median", "p90", "p99", "max")
        }
        rows.append(row)
    print(table(rows))
    if args.json:
        meta = {
            "mink": metadata.version("mink"),
            "daqp": metadata.version(args.solver) if args.solver == "daqp" else None,
            "mujoco": mujoco.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
            "machine": platform.machine(),
        }
        args.json.write_text(json.dumps({"meta": meta, "cases": rows, "runs": runs}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
