"""What a field defined in Python costs per evaluation, against the built-in fields.

The same gesture (the paper arm's position reach with the range-of-motion barrier) three ways:
built-in fields only; plus a Python field that returns a zero force (the trajectory, hence the
number of evaluations, is unchanged, so the difference is the Python call itself); plus a
Python spring that computes a force. Medians of alternated runs.

    python crates/pmp-py/examples/field_cost.py [--runs 15]
"""

import argparse
import statistics
import time

import numpy as np

import pmp

ZERO = np.zeros(3)


def scene(extra=None):
    s = pmp.Scene(record_interval=1.0)  # two records: the cost is the gesture's
    s.body("arm", "builtin:paper-arm", q0=np.radians([0, 0, 0, 30, 0, 0, 0]))
    s.gate("reach", 1.0)
    s.position("arm", "hand_tip", "reach", goal_offset=[0.3, -0.4, -0.3], name="hand")
    s.range_of_motion("arm", "reach")
    if extra is not None:
        s.field("arm", "reach", extra, frame="forearm", gating="shared", name="python")
    return s


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    args = parser.parse_args()
    calls = [0]

    def zero(t, q, position, rotation):
        calls[0] += 1
        return ZERO

    def spring(t, q, position, rotation):
        calls[0] += 1
        return 1e-3 * (np.array([0.0, -0.3, 0.3]) - position)

    variants = {"built-in only": None, "+ Python zero force": zero, "+ Python spring": spring}
    times = {name: [] for name in variants}
    evaluations, per_call = {}, {}
    for _ in range(args.runs):
        for name, extra in variants.items():
            calls[0] = 0
            s = scene(extra)
            start = time.perf_counter()
            report, _ = s.run()
            times[name].append(time.perf_counter() - start)
            evaluations[name] = report["stats"]["evaluations"] + report["stats"]["record_evaluations"]
            per_call[name] = calls[0]
    base = statistics.median(times["built-in only"])
    print(f"{'scene':<22} {'median ms':>10} {'evaluations':>12} {'µs/evaluation':>14} {'Python µs/call':>15}")
    for name in variants:
        t = statistics.median(times[name])
        extra = "" if variants[name] is None else f"{(t - base) / per_call[name] * 1e6:15.2f}"
        print(f"{name:<22} {t * 1e3:10.2f} {evaluations[name]:12d} {t / evaluations[name] * 1e6:14.2f} {extra}")


if __name__ == "__main__":
    main()
