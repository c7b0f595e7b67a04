"""A reachability map of the Franka Panda with Ray: pose targets on a grid of positions ×
orientations, one covert PMP reach each, in chunks spread over Ray workers.

    pip install ray                       # ray.init() runs locally; on a cluster, the same code
    python crates/pmp-py/examples/reachability_ray.py                 # 50³ positions × 8 = 10^6 targets
    python crates/pmp-py/examples/reachability_ray.py --limit 20000   # a random sample, for timing
    python crates/pmp-py/examples/reachability_ray.py --grid 8 --limit 1000 --workers 2   # CI's map

The chain travels to the workers by pickling (its URDF text and its base and tip), once, through
ray.put. Each task reaches a chunk on one thread (Ray gives one task per core). The result is
map.npz: for each grid position, the fraction of orientations reached (`fraction`); for each
target reached for (`index` into the grid × orientations), whether it was reached and its final
posture (`reached`, `q`); and the throughput in reaches per second per core.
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


def targets(grid_size: int, orientation_count: int, limit=None):
    """The map's targets: (grid (P, 3), positions (P·O, 3), rotations (P·O, 3, 3), index), where
    target k is grid position k // O in orientation k % O, and `index` lists the targets worth a
    gesture (within the arm's length; a seeded random sample of `limit` of them if given)."""
    axis = np.linspace(-0.9, 0.9, grid_size)
    heights = np.linspace(-0.4, 1.3, grid_size)
    grid = np.stack(np.meshgrid(axis, axis, heights, indexing="ij"), axis=-1).reshape(-1, 3)
    rotations = orientations(orientation_count)
    positions = np.repeat(grid, len(rotations), axis=0)
    rotation_of = np.tile(rotations, (len(grid), 1, 1))
    # Beyond the arm's length from the shoulder (link 2, 0.333 m up) nothing is reachable: the
    # map marks those without a gesture (0.855 m shoulder to flange, stretched).
    shoulder = np.array([0.0, 0.0, 0.333])
    index = np.flatnonzero(np.linalg.norm(positions - shoulder, axis=1) <= 0.86)
    if limit is not None and limit < len(index):
        index = np.sort(np.random.default_rng(1).choice(index, limit, replace=False))
    return grid, positions, rotation_of, index


def fraction_reached(reached_at_index: np.ndarray, index: np.ndarray, grid_count: int, orientation_count: int):
    """The map: for each grid position, the fraction of its orientations reached."""
    reached = np.zeros(grid_count * orientation_count, dtype=bool)
    reached[index] = reached_at_index
    return reached.reshape(grid_count, orientation_count).mean(axis=1)


@ray.remote
def reach_chunk(chain, positions, rotations, attempts):
    out = pmp.reach(chain, positions, rotations, attempts=attempts, threads=1)
    return out["reached"], out["micros"], out["q"]


def reach_all(chain, positions, rotations, chunk: int, attempts: int):
    """Reaches every target on the Ray cluster, `chunk` targets per task: (reached, micros, q)
    in the targets' order, as one `pmp.reach` call would give them."""
    chain_ref = ray.put(chain)
    futures = [reach_chunk.remote(chain_ref, positions[i: i + chunk], rotations[i: i + chunk], attempts)
               for i in range(0, len(positions), chunk)]
    results = ray.get(futures)
    if not results:
        return np.zeros(0, dtype=bool), np.zeros(0), np.zeros((0, chain.dof))
    return tuple(np.concatenate(part) for part in zip(*results))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=50, help="positions per axis (grid**3 positions)")
    parser.add_argument("--orientations", type=int, default=8, help="orientations per position")
    parser.add_argument("--limit", type=int, default=None, help="reach only N targets drawn at random (seeded)")
    parser.add_argument("--chunk", type=int, default=2000, help="targets per Ray task")
    parser.add_argument("--attempts", type=int, default=4,
                        help="gestures per target: 4 reach ~96 %% of reachable Panda poses, and an "
                             "unreachable target (most of the grid) costs all of them")
    parser.add_argument("--workers", type=int, default=None,
                        help="local Ray workers (CPUs) when no cluster is running (default: every core)")
    parser.add_argument("--out", default="map.npz")
    args = parser.parse_args(argv)

    chain = pmp.Robot.from_urdf(os.path.join(ROOT, "robots", "panda.urdf")).chain("panda_link8")
    grid, positions, rotation_of, index = targets(args.grid, args.orientations, args.limit)
    print(f"{len(positions)} targets ({len(grid)} positions × {args.orientations} orientations); "
          f"reaching {len(index)} within the arm's length")

    # No dashboard: it is a web server the map does not need (and a slower start).
    ray.init(num_cpus=args.workers, include_dashboard=False)
    cores = int(ray.cluster_resources().get("CPU", 1))
    start = time.perf_counter()
    reached, micros, q = reach_all(chain, positions[index], rotation_of[index], args.chunk, args.attempts)
    wall = time.perf_counter() - start
    ray.shutdown()

    fraction = fraction_reached(reached, index, len(grid), args.orientations)
    np.savez_compressed(args.out, positions=grid, fraction=fraction, index=index, reached=reached, q=q,
                        reached_targets=index[reached])
    rate = len(index) / wall
    print(f"{reached.sum()} of {len(index)} reached ({100 * reached.mean() if len(index) else 0:.1f} %); "
          f"median {np.median(micros) if len(micros) else 0:.0f} µs per reach")
    print(f"wall {wall:.1f} s on {cores} cores: {rate:.0f} reaches/s, {rate / cores:.0f} per core; map in {args.out}")


if __name__ == "__main__":
    main()
