"""A reachability map of the Franka Panda with Ray: pose targets on a grid of positions ×
orientations, one covert PMP reach each, in chunks spread over Ray workers.

    pip install ray                       # ray.init() runs locally; on a cluster, the same code
    python crates/pmp-py/examples/reachability_ray.py                 # 50³ positions × 8 = 10^6 targets
    python crates/pmp-py/examples/reachability_ray.py --limit 20000   # a random sample, for timing

The chain travels to the workers by pickling (its URDF text and its base and tip), once, through
ray.put. Each task reaches a chunk on one thread (Ray gives one task per core). The result is
map.npz: for each grid position, the fraction of orientations reached, and the throughput in
reaches per second per core.
"""

import argparse
import os
import time

import numpy as np
import ray

import pmp

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def orientations(count: int, seed: int = 0) -> np.ndarray:
    """`count` rotations spread over SO(3): uniform random unit quaternions (seeded)."""
    q = np.random.default_rng(seed).normal(size=(count, 4))
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=-1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=-1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=-1),
    ], axis=1)


@ray.remote
def reach_chunk(chain, positions, rotations, attempts):
    out = pmp.reach(chain, positions, rotations, attempts=attempts, threads=1)
    return out["reached"], out["micros"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=50, help="positions per axis (grid**3 positions)")
    parser.add_argument("--orientations", type=int, default=8, help="orientations per position")
    parser.add_argument("--limit", type=int, default=None, help="reach only N targets drawn at random (seeded)")
    parser.add_argument("--chunk", type=int, default=2000, help="targets per Ray task")
    parser.add_argument("--attempts", type=int, default=4,
                        help="gestures per target: 4 reach ~96 %% of reachable Panda poses, and an "
                             "unreachable target (most of the grid) costs all of them")
    parser.add_argument("--out", default="map.npz")
    args = parser.parse_args()

    chain = pmp.Robot.from_urdf(os.path.join(ROOT, "robots", "panda.urdf")).chain("panda_link8")
    axis = np.linspace(-0.9, 0.9, args.grid)
    heights = np.linspace(-0.4, 1.3, args.grid)
    grid = np.stack(np.meshgrid(axis, axis, heights, indexing="ij"), axis=-1).reshape(-1, 3)
    rotations = orientations(args.orientations)
    positions = np.repeat(grid, len(rotations), axis=0)
    rotation_of = np.tile(rotations, (len(grid), 1, 1))
    # Beyond the arm's length from the shoulder (link 2, 0.333 m up) nothing is reachable: the
    # map marks those without a gesture (0.855 m shoulder to flange, stretched).
    shoulder = np.array([0.0, 0.0, 0.333])
    near = np.linalg.norm(positions - shoulder, axis=1) <= 0.86
    index = np.flatnonzero(near)
    if args.limit is not None and args.limit < len(index):
        index = np.sort(np.random.default_rng(1).choice(index, args.limit, replace=False))
    print(f"{len(positions)} targets ({len(grid)} positions × {len(rotations)} orientations); "
          f"{near.sum()} within the arm's length; reaching {len(index)}")

    ray.init()
    cores = int(ray.cluster_resources().get("CPU", 1))
    chain_ref = ray.put(chain)
    start = time.perf_counter()
    chunks = [index[i: i + args.chunk] for i in range(0, len(index), args.chunk)]
    futures = [reach_chunk.remote(chain_ref, positions[c], rotation_of[c], args.attempts) for c in chunks]
    results = ray.get(futures)
    wall = time.perf_counter() - start

    reached = np.zeros(len(positions), dtype=bool)
    micros = np.concatenate([m for _, m in results]) if results else np.zeros(0)
    reached[index] = np.concatenate([r for r, _ in results]) if results else []
    fraction = reached.reshape(len(grid), len(rotations)).mean(axis=1)
    np.savez_compressed(args.out, positions=grid, fraction=fraction, reached_targets=index[reached[index]])
    rate = len(index) / wall
    print(f"{reached.sum()} of {len(index)} reached ({100 * reached[index].mean():.1f} %); "
          f"median {np.median(micros):.0f} µs per reach")
    print(f"wall {wall:.1f} s on {cores} cores: {rate:.0f} reaches/s, {rate / cores:.0f} per core; map in {args.out}")


if __name__ == "__main__":
    main()
