#!/usr/bin/env python3
"""A mutated-input campaign against the `pmp` CLI (issue 25, item 9).

Makes N inputs (default 2 500) by seeded mutations of the scenarios (scenarios/*.toml), the
robots (robots/*.urdf) and a targets file of `pmp reach`, runs each through the release CLI with
a wall-clock timeout (default 10 s) and an address-space limit (default 1 GiB, `prlimit --as`),
and counts how each ended:

  refused  non-zero exit with a message on stderr (a typed error)
  ran      exit 0
  timeout  still running at the timeout (killed)
  oom      the allocator gave up ("memory allocation of … failed", "out of memory")
  panic    exit 101 or "panicked" on stderr
  other    killed by a signal or a non-zero exit without a message

Mutations (1 to 3 per input, seeded, so a campaign is reproducible): a number replaced by an
extreme (0, -0, ±1e308, ±1e-308, nan, inf, huge integers, "NaN" strings), two keys (or XML
attribute names) swapped, a line deleted, a line duplicated.

    cargo build --release -p pmp-cli
    python3 scripts/mutate-inputs.py                # 2 500 inputs, seed 25, 2 jobs
    python3 scripts/mutate-inputs.py --count 200 --seed 7 --jobs 1 --keep /tmp/bad

An URDF mutant runs through `pmp inspect --collision`, a 10-target `pmp reach --random`, and the
scenario that uses the robot (if one does); its outcome is the worst of the three. Exit status:
0 when no input panicked, timed out or ran out of memory, else 1.
"""

import argparse
import collections
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

EXTREMES = [
    "0", "-0", "0.0", "-0.0", "1e308", "-1e308", "1e-308", "-1e-308", "1.7976931348623157e308",
    "nan", "inf", "-inf", "9223372036854775807", "-9223372036854775808", "18446744073709551616",
    "99999999999999999999999", "1e30", "-1e30", "1e9", "-1e9",
]
# Strings that XML/JSON carry where a number belongs ("NaN strings").
NAN_STRINGS = ['"NaN"', '"nan"', '"inf"', '"-inf"', '"1e999"']

# Numbers outside identifiers (not the 8 of `panda_link8`, not inside "…" strings' names).
NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")
TOML_KEY = re.compile(r"^(\s*)([A-Za-z_][\w]*)(\s*=)", re.M)
XML_ATTR = re.compile(r"(\s)([A-Za-z_][\w]*)(=\")")
JSON_KEY = re.compile(r"(\")([A-Za-z_][\w]*)(\"\s*:)")

# The robots' tips (for `pmp reach --random`) and the scenarios that load them.
TIPS = {
    "panda": "panda_link8",
    "ur5": "tool0",
    "iiwa14": "iiwa_link_ee",
    "paper_arm": "hand_tip",
    "humanoid": "right_hand_tip",
}
HOSTS = {
    "panda": "panda_reach.toml",
    "paper_arm": "under_the_table.toml",
    "humanoid": "humanoid_crossing.toml",
}

# A targets file of `pmp reach` for the Panda: reachable-looking poses, the flange down.
TARGETS = [
    {"position": [0.4, 0.0, 0.5], "rotation": [[1, 0, 0], [0, -1, 0], [0, 0, -1]]},
    {"position": [0.3, 0.3, 0.4], "rotation": [[1, 0, 0], [0, -1, 0], [0, 0, -1]]},
    {"position": [0.5, -0.2, 0.3], "rotation": [[0, 1, 0], [1, 0, 0], [0, 0, -1]]},
    {"position": [0.2, -0.4, 0.6], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]},
    {"position": [0.45, 0.1, 0.25], "rotation": [[1, 0, 0], [0, -1, 0], [0, 0, -1]]},
]


def mutate_numbers(text, rng, string_ok):
    spans = [m.span() for m in NUMBER.finditer(text)]
    if not spans:
        return text
    a, b = rng.choice(spans)
    pool = EXTREMES + (NAN_STRINGS if string_ok else [])
    return text[:a] + rng.choice(pool) + text[b:]


def swap_keys(text, rng, pattern):
    found = list(pattern.finditer(text))
    names = sorted({m.group(2) for m in found})
    if len(names) < 2:
        return text
    x, y = rng.sample(names, 2)
    # Swap one occurrence of x with one of y, keeping the rest.
    mx = rng.choice([m for m in found if m.group(2) == x])
    my = rng.choice([m for m in found if m.group(2) == y])
    first, second = sorted([(mx, y), (my, x)], key=lambda p: p[0].start(2))
    out = text
    for m, new in [second, first]:
        out = out[: m.start(2)] + new + out[m.end(2) :]
    return out


def edit_lines(text, rng, delete):
    lines = text.split("\n")
    if len(lines) < 2:
        return text
    i = rng.randrange(len(lines))
    if delete:
        del lines[i]
    else:
        lines.insert(i, lines[i])
    return "\n".join(lines)


def mutate(text, rng, key_pattern, string_ok):
    for _ in range(rng.choice([1, 1, 1, 2, 2, 3])):
        r = rng.random()
        if r < 0.65:
            text = mutate_numbers(text, rng, string_ok)
        elif r < 0.8:
            text = swap_keys(text, rng, key_pattern)
        elif r < 0.93:
            text = edit_lines(text, rng, delete=True)
        else:
            text = edit_lines(text, rng, delete=False)
    return text


def classify(rc, stderr, timed_out):
    if timed_out:
        return "timeout"
    if "memory allocation of" in stderr or "out of memory" in stderr or "capacity overflow" in stderr:
        return "oom"
    if rc == 101 or "panicked" in stderr:
        return "panic"
    if rc == 0:
        return "ran"
    if rc > 0 and stderr.strip():
        return "refused"
    return "other"


WORST = ["ran", "refused", "other", "timeout", "oom", "panic"]


def run(cmd, cwd, timeout, mem):
    """Runs `cmd` nice'd under an address-space limit; (outcome, rc, stderr tail, seconds)."""
    full = ["prlimit", f"--as={mem}", "--", "nice", "-n", "10"] + cmd
    env = dict(os.environ, RUST_BACKTRACE="0")
    p = subprocess.Popen(full, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env,
                         start_new_session=True)
    try:
        _, err = p.communicate(timeout=timeout)
        timed_out = False
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        _, err = p.communicate()
        timed_out = True
    err = err.decode("utf-8", "replace")
    return classify(p.returncode, err, timed_out), p.returncode, err[-600:]


def make_inputs(count, seed, work):
    """The campaign's inputs: (id, kind, path, commands) with the mutated files written under `work`."""
    rng = random.Random(seed)
    scen_dir, robot_dir = work / "scenarios", work / "robots"
    scen_dir.mkdir(parents=True)
    robot_dir.mkdir()
    for f in (ROOT / "robots").iterdir():
        os.symlink(f, robot_dir / f.name)
    for f in (ROOT / "scenarios").iterdir():
        if f.suffix != ".toml":
            os.symlink(f, scen_dir / f.name)
    scenarios = sorted((ROOT / "scenarios").glob("*.toml"))
    robots = sorted((ROOT / "robots").glob("*.urdf"))
    targets_text = json.dumps(TARGETS, indent=1)
    out_root = work / "out"
    out_root.mkdir()
    inputs = []
    for i in range(count):
        r = rng.random()
        out = str(out_root / f"{i}")
        if r < 0.6:
            src = rng.choice(scenarios)
            path = scen_dir / f"m{i:04}_{src.name}"
            path.write_text(mutate(src.read_text(), rng, TOML_KEY, string_ok=True))
            cmds = [["run", str(path), "--out", out, "--quiet"]]
            inputs.append((i, "scenario", src.name, path, cmds))
        elif r < 0.85:
            src = rng.choice(robots)
            path = robot_dir / f"m{i:04}_{src.name}"
            path.write_text(mutate(src.read_text(), rng, XML_ATTR, string_ok=False))
            tip = TIPS[src.stem]
            cmds = [
                ["inspect", str(path), "--collision"],
                ["reach", str(path), "--tip", tip, "--random", "10", "--threads", "1", "--json"],
            ]
            host = HOSTS.get(src.stem)
            if host:
                text = (ROOT / "scenarios" / host).read_text().replace(f"../robots/{src.name}", f"../robots/{path.name}")
                hpath = scen_dir / f"h{i:04}_{host}"
                hpath.write_text(text)
                cmds.append(["run", str(hpath), "--out", out, "--quiet"])
            inputs.append((i, "urdf", src.name, path, cmds))
        else:
            path = work / f"m{i:04}_targets.json"
            path.write_text(mutate(targets_text, rng, JSON_KEY, string_ok=True))
            cmds = [["reach", str(ROOT / "robots" / "panda.urdf"), "--tip", "panda_link8", "--targets", str(path),
                     "--threads", "1", "--json"]]
            inputs.append((i, "targets", "panda targets", path, cmds))
    return inputs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--pmp", default=str(ROOT / "target" / "release" / "pmp"))
    ap.add_argument("--count", type=int, default=2500)
    ap.add_argument("--seed", type=int, default=25)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--timeout", type=float, default=10.0, help="seconds per command")
    ap.add_argument("--mem", type=int, default=1 << 30, help="address-space limit (bytes)")
    ap.add_argument("--keep", type=Path, help="copy every input that did not end as ran/refused here")
    ap.add_argument("--log", type=Path, help="one JSON line per input")
    args = ap.parse_args()
    if not Path(args.pmp).exists():
        sys.exit(f"no {args.pmp}: cargo build --release -p pmp-cli")
    work = Path(tempfile.mkdtemp(prefix="pmp-mutate-"))
    inputs = make_inputs(args.count, args.seed, work)

    def one(item):
        i, kind, src, path, cmds = item
        results = [run([args.pmp] + c, work, args.timeout, args.mem) for c in cmds]
        worst = max(results, key=lambda r: WORST.index(r[0]))
        shutil.rmtree(work / "out" / str(i), ignore_errors=True)
        return {"id": i, "kind": kind, "source": src, "file": str(path), "outcome": worst[0], "rc": worst[1],
                "stderr": worst[2], "outcomes": [r[0] for r in results]}

    counts = collections.Counter()
    by_kind = collections.defaultdict(collections.Counter)
    bad = []
    log = open(args.log, "w") if args.log else None
    with ThreadPoolExecutor(args.jobs) as pool:
        for n, r in enumerate(pool.map(one, inputs), 1):
            counts[r["outcome"]] += 1
            by_kind[r["kind"]][r["outcome"]] += 1
            if log:
                log.write(json.dumps(r) + "\n")
                log.flush()
            if r["outcome"] not in ("ran", "refused"):
                bad.append(r)
                print(f"[{n}] {r['outcome']}: {r['source']} -> {r['file']}\n    {r['stderr'].strip()[-300:]}",
                      file=sys.stderr)
                if args.keep:
                    args.keep.mkdir(parents=True, exist_ok=True)
                    shutil.copy(r["file"], args.keep / Path(r["file"]).name)
            if n % 250 == 0:
                print(f"{n}/{len(inputs)}: {dict(counts)}", file=sys.stderr)
    order = ["refused", "ran", "timeout", "oom", "panic", "other"]
    print(json.dumps({"inputs": len(inputs), "seed": args.seed, "counts": {k: counts[k] for k in order},
                      "by_kind": {k: {o: v[o] for o in order} for k, v in sorted(by_kind.items())}}, indent=1))
    shutil.rmtree(work, ignore_errors=True)
    return 1 if any(counts[k] for k in ("timeout", "oom", "panic")) else 0


if __name__ == "__main__":
    sys.exit(main())
