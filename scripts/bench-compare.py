#!/usr/bin/env python3
"""Criterion benches of two trees, built side by side and run interleaved.

    scripts/bench-compare.py OLD_TREE NEW_TREE [--rounds 3] [--bench NAME ...]
        [--old-target DIR] [--new-target DIR] [-- CRITERION ARGS]

Builds each tree's bench executables (`cargo bench --no-run`), then runs, for every round and
every bench, the old executable and the new one one after the other, so that a slow spell of
the machine hits both. For each benchmark it prints the median time of each tree in each
round, the ratio new/old per round and the median of the ratios; the last line is the median
ratio per bench suite. Machines like ours drift by tens of per cent over minutes: judge the
ratios, not the times.

Give each tree its own target folder (--old-target, --new-target): cargo names a workspace's
artifacts by their paths relative to the workspace, so two checkouts of one workspace that share
a target folder overwrite, and may even reuse, each other's builds.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys

UNITS = {"ps": 1e-12, "ns": 1e-9, "µs": 1e-6, "us": 1e-6, "ms": 1e-3, "s": 1.0}
TIME = re.compile(r"time:\s+\[\S+ \S+ (\S+) (\S+) \S+ \S+\]")


def executables(tree, benches, target):
    env = dict(os.environ, **({"CARGO_TARGET_DIR": target} if target else {}))
    out = subprocess.run(
        ["cargo", "bench", "--no-run", "--message-format=json"] + sum((["--bench", b] for b in benches), []),
        cwd=tree, check=True, capture_output=True, text=True, env=env,
    ).stdout
    exes = {}
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg.get("executable") and "bench" in msg["target"]["kind"]:
            exes[msg["target"]["name"]] = msg["executable"]
    return exes


def run(exe, extra):
    text = subprocess.run([exe, "--bench", "--noplot"] + extra, capture_output=True, text=True, check=True).stdout
    times, name = {}, None
    for line in text.splitlines():
        m = TIME.search(line)
        if m:
            head = line[: m.start()].strip()
            times[head or name] = float(m.group(1)) * UNITS[m.group(2)]
        elif line.strip() and not line.startswith((" ", "Benchmarking", "Found", "Warning", "Gnuplot")):
            name = line.strip()
    return times


def main():
    p = argparse.ArgumentParser()
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--bench", action="append", default=[])
    p.add_argument("--old-target")
    p.add_argument("--new-target")
    args, extra = p.parse_known_args()
    extra = [a for a in extra if a != "--"]
    old = executables(args.old, args.bench, args.old_target)
    new = executables(args.new, args.bench, args.new_target)
    suites = args.bench or sorted(old)
    ratios = {}
    for r in range(args.rounds):
        for suite in suites:
            a, b = run(old[suite], extra), run(new[suite], extra)
            for name in a:
                if name in b:
                    ratios.setdefault((suite, name), []).append((a[name], b[name]))
            print(f"round {r + 1}: {suite} done ({len(a)} benchmarks)", file=sys.stderr, flush=True)
    print(f"{'benchmark':60} {'old median':>11} {'new median':>11}  ratios new/old per round  median")
    per_suite = {}
    for (suite, name), pairs in ratios.items():
        rs = [b / a for a, b in pairs]
        med = statistics.median(rs)
        per_suite.setdefault(suite, []).append(med)
        old_t = statistics.median(a for a, _ in pairs)
        new_t = statistics.median(b for _, b in pairs)
        print(f"{name:60} {fmt(old_t):>11} {fmt(new_t):>11}  {' '.join(f'{x:.3f}' for x in rs):24}  {med:.3f}")
    print()
    for suite, meds in per_suite.items():
        print(f"suite {suite}: median of the ratios {statistics.median(meds):.3f} over {len(meds)} benchmarks")


def fmt(t):
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6), ("ns", 1e-9)):
        if t >= scale:
            return f"{t / scale:.3f} {unit}"
    return f"{t / 1e-12:.1f} ps"


if __name__ == "__main__":
    main()
