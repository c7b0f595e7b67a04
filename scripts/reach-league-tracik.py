#!/usr/bin/env python3
"""The reach league of issue 29: `pmp reach` against TRAC-IK on twelve example-robot-data arms.

    pip install example-robot-data pytracik numpy
    python3 scripts/reach-league-tracik.py target/release/pmp [TARGETS] [ARM ...]

For each arm (base -> tip as the issue lists them): TARGETS (default 1000) pose targets at joint
values uniform within the limits (seed 1), their poses by pmp's FK (KDL drops Panda's root link,
which has an inertia, and pytracik then reads its limits as 0: the limits are taken from the
URDF and given to TRAC-IK). TRAC-IK: Speed, 5 ms timeout, eps = 1e-5, from mid-range, each call
timed around the solve; pmp: `pmp reach --mode pose --threads 1`, its own per-target times.
Success for both: < 1e-4 m, < 1e-3 rad, inside the limits, by FK of the returned posture.
"""
import json, os, subprocess, sys, time
import numpy as np
import pytracik
# example-robot-data's wheel installs its robots under the cmeel prefix.
ERD = os.path.join(sys.prefix, "lib", f"python{sys.version_info.major}.{sys.version_info.minor}",
                   "site-packages", "cmeel.prefix", "share", "example-robot-data", "robots")
ARMS = [l.split("|") for l in """panda|panda_description/urdf/panda.urdf|panda_link0|panda_hand
xarm7|xarm_description/urdf/xarm7.urdf|link_base|link_eef
ur5|ur_description/urdf/ur5_joint_limited_robot.urdf|base_link|tool0
ur10|ur_description/urdf/ur10_joint_limited_robot.urdf|base_link|tool0
baxter|baxter_description/urdf/baxter.urdf|right_arm_mount|right_gripper
tiago|tiago_description/robots/tiago.urdf|torso_lift_link|arm_tool_link
talos|talos_data/robots/talos_reduced.urdf|torso_2_link|gripper_left_base_link
icub|icub_description/robots/icub_reduced.urdf|chest|r_hand
g1|g1_description/urdf/g1_29dof_rev_1_0.urdf|torso_link|left_rubber_hand
romeo|romeo_description/urdf/romeo.urdf|torso|l_gripper
human|human_description/robots/human.urdf|middle_thorax|right_hand
so101|so_arm_description/urdf/so101.urdf|base_link|gripper_frame_link""".split("\n")]
PMP = sys.argv[1]
import tempfile
TMP = tempfile.mkdtemp(prefix="reach-league-")
N = int(sys.argv[2]) if len(sys.argv) > 2 else 1000
only = sys.argv[3:] 
def quat_from_R(R):
    w = np.sqrt(max(0.0, 1 + R[0,0] + R[1,1] + R[2,2])) / 2
    x = np.sqrt(max(0.0, 1 + R[0,0] - R[1,1] - R[2,2])) / 2
    y = np.sqrt(max(0.0, 1 - R[0,0] + R[1,1] - R[2,2])) / 2
    z = np.sqrt(max(0.0, 1 - R[0,0] - R[1,1] + R[2,2])) / 2
    x = np.copysign(x, R[2,1] - R[1,2]); y = np.copysign(y, R[0,2] - R[2,0]); z = np.copysign(z, R[1,0] - R[0,1])
    return x, y, z, w
def rot_err(A, B):
    c = (np.trace(A.T @ B) - 1) / 2
    return np.arccos(np.clip(c, -1, 1))
for name, urdf, base, tip in ARMS:
    if only and name not in only: continue
    text = open(os.path.join(ERD, urdf)).read()
    ik = pytracik.TRAC_IK(base, tip, text, 0.005, 1e-5, pytracik.SolveType.Speed)
    # The chain's joints and limits as pmp reads them (pytracik leaves Panda's at 0: KDL drops
    # its root link, which has an inertia), given to TRAC-IK too.
    import xml.etree.ElementTree as ET
    joints = json.loads(subprocess.run([PMP, "fk", os.path.join(ERD, urdf), "--base", base, "--tip", tip, "--q", "mid", "--json"], capture_output=True, text=True).stdout)["joints"]
    root = ET.fromstring(text)
    lim = {j.get("name"): j.find("limit") for j in root.findall("joint")}
    lo = np.array([float(lim[j].get("lower")) for j in joints]); hi = np.array([float(lim[j].get("upper")) for j in joints])
    n = pytracik.get_num_joints(ik)
    assert n == len(joints), (n, joints)
    pytracik.set_joint_limits(ik, lo, hi)
    rng = np.random.default_rng(1)
    mid = (lo + hi) / 2
    targets, poses = [], []
    qs = [(lo + (hi - lo) * rng.random(n)).tolist() for _ in range(N)]
    qfile = os.path.join(TMP, "q.json")
    json.dump(qs, open(qfile, "w"))
    # The poses by pmp's FK (KDL drops a root link that has an inertia, as Panda's has).
    fk = json.loads(subprocess.run([PMP, "fk", os.path.join(ERD, urdf), "--base", base, "--tip", tip, "--q-file", qfile, "--json"], capture_output=True, text=True).stdout)
    for r in fk["results"]:
        T = np.eye(4); T[:3, 3] = r["position"]; T[:3, :3] = np.array(r["rotation"])
        poses.append(T)
        targets.append({"position": T[:3, 3].tolist(), "rotation": T[:3, :3].tolist()})
    # TRAC-IK's own FK of the first posture must agree, else its chain is not this one.
    F = np.array(pytracik.fk(ik, np.array(qs[0]))).reshape(4, 4)
    if np.abs(F - poses[0]).max() > 1e-6:
        print(f"{name}: TRAC-IK's chain differs from pmp's by {np.abs(F - poses[0]).max():.2e}", flush=True)
    times, ok = [], 0
    for T in poses:
        x, y, z, w = quat_from_R(T[:3, :3])
        t0 = time.perf_counter()
        r = np.array(pytracik.ik(ik, mid, T[0,3], T[1,3], T[2,3], x, y, z, w))
        times.append((time.perf_counter() - t0) * 1e6)
        # [status (1: solved), q…]
        q = r[1:]
        if r[0] > 0 and q.size == n and np.all(np.isfinite(q)):
            F = np.array(pytracik.fk(ik, q)).reshape(4, 4)
            if np.linalg.norm(F[:3,3] - T[:3,3]) < 1e-4 and rot_err(F[:3,:3], T[:3,:3]) < 1e-3 and np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9):
                ok += 1
    tf = os.path.join(TMP, f"{name}.json")
    json.dump(targets, open(tf, "w"))
    out = subprocess.run([PMP, "reach", os.path.join(ERD, urdf), "--base", base, "--tip", tip, "--targets", tf, "--mode", "pose", "--threads", "1", "--json"], capture_output=True, text=True)
    d = json.loads(out.stdout)
    pm = d["median_micros"]; pp = d["p95_micros"]; ps = sum(r["reached"] for r in d["results"])
    tm, tp = np.median(times), np.percentile(times, 95)
    print(f"{name:7s} TRAC-IK {ok}/{N} median {tm:7.1f} p95 {tp:7.1f} | pmp {ps}/{N} median {pm:6.1f} p95 {pp:7.1f} | speed-up median {tm/pm:4.1f}x  pmp p95/median {pp/pm:4.1f}", flush=True)
