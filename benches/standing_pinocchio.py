"""Pinocchio beside `cargo bench --bench standing`: on the same Talos (robots/talos/talos.urdf,
free-flyer model), one `centerOfMass` (forward kinematics included) plus one frame Jacobian
(`computeFrameJacobian` of the right gripper, its own forward kinematics included), at the bench's
leaning posture. Median of 21 runs of 20 000 calls each, from Python (pip `pin`; the binding's call
overhead, ~0.1 µs a call, is included)."""

import statistics
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

urdf = Path(__file__).resolve().parent.parent / "robots" / "talos" / "talos.urdf"
model = pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
data = model.createData()
q = pin.neutral(model)
for name, v in {"leg_left_3_joint": -0.911, "leg_right_3_joint": -0.911, "leg_left_4_joint": 0.859,
                "leg_right_4_joint": 0.859, "leg_left_5_joint": -0.448, "leg_right_5_joint": -0.448}.items():
    q[model.joints[model.getJointId(name)].idx_q] = v
hand = model.getFrameId("gripper_right_base_link")


def step():
    pin.centerOfMass(model, data, q)
    pin.computeFrameJacobian(model, data, q, hand, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)


n = 20_000
runs = [timeit.timeit(step, number=n) / n * 1e6 for _ in range(21)]
print(f"pinocchio centerOfMass + computeFrameJacobian (Talos, {model.nv} DoF): median {statistics.median(runs):.2f} µs")
