"""pmp.reach against `pmp reach`: the same 1000 Panda pose targets, the same results, and the
wall time of each (alternated runs, medians: the machine is noisy).

    python crates/pmp-py/examples/reach_vs_cli.py [--cli target/release/pmp] [--runs 7] [--threads 1]
"""

import argparse
import json
import os
import statistics
import subprocess
import time

import numpy as np

import pmp

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cli", default=os.path.join(ROOT, "target", "release", "pmp"))
    parser.add_argument("--robot", default=os.path.join(ROOT, "robots", "panda.urdf"))
    parser.add_argument("--tip", default="panda_link8")
    parser.add_argument("--count", type=int, default=1000)
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()

    chain = pmp.Robot.from_urdf(args.robot).chain(args.tip)
    positions, rotations = chain.random_targets(args.count, seed=1)
    command = [args.cli, "reach", args.robot, "--tip", args.tip, "--random", str(args.count), "--seed", "1"]
    command += ["--threads", str(args.threads), "--json"]

    python_s, cli_s = [], []
    for _ in range(args.runs):
        start = time.perf_counter()
        result = pmp.reach(chain, positions, rotations, threads=args.threads)
        python_s.append(time.perf_counter() - start)
        cli = json.loads(subprocess.run(command, check=True, capture_output=True, text=True).stdout)
        cli_s.append(cli["wall_micros"] * 1e-6)

    cli_q = np.array([r["q"] for r in cli["results"]])
    same_q = np.array_equal(cli_q, result["q"])
    same_reached = [r["reached"] for r in cli["results"]] == result["reached"].tolist()
    py_med, cli_med = statistics.median(python_s), statistics.median(cli_s)
    print(f"{args.count} targets, {args.threads} thread(s), {args.runs} alternated runs")
    print(f"same postures (bit for bit): {same_q}; same reached flags: {same_reached}")
    print(f"reached: {result['reached'].mean() * 100:.1f} %")
    print(f"pmp.reach (whole call): median {py_med * 1e3:.1f} ms")
    print(f"pmp reach (its batch wall time): median {cli_med * 1e3:.1f} ms")
    print(f"ratio: {py_med / cli_med:.3f}")


if __name__ == "__main__":
    main()
