"""Ctrl-C during the long calls that release the GIL: SIGINT sent from another thread raises
KeyboardInterrupt from the call at its next signal check, counted (in targets for a batch, in
checks for a simulation) rather than timed."""

import os
import re
import signal
import sys
import threading
import time

import pytest

import pmp
from pmp import _pmp

# How far an interrupted call went is read from the note on its exception (PEP 678).
pytestmark = pytest.mark.skipif(sys.version_info < (3, 11), reason="exception notes need Python ≥ 3.11")

# A long gesture: the paper arm's Fig. 6 reach stretched to 100 s under forward Euler at 0.1 ms,
# 10^6 steps (seconds of work). Interrupted, it stops within one 20 ms check interval.
LONG_SCENARIO = """
description = "a long gesture to interrupt"
record_interval = 0.01

[integrator]
kind = "euler"
dt = 1e-4

[[bodies]]
name = "arm"
robot = "builtin:paper-arm"
q0_deg = [0, 0, 0, 30, 0, 0, 0]
{limits}

[[gates]]
name = "reach"
duration = 100.0

[[tasks]]
name = "hand"
body = "arm"
kind = "position"
frame = "hand_tip"
goal = [0.3, -0.4, -0.3]
gate = "reach"
"""


@pytest.fixture
def default_sigint():
    """Python's own SIGINT handler (raise KeyboardInterrupt), whatever the runner installed."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def send_sigint_when(ready, read_count, seen):
    """A thread that waits for `ready()` (polling: the main thread is inside the call), sends
    SIGINT to the process, then records `read_count()` and the time in `seen`. os.kill from
    this thread runs the C handler before it returns, so any check after the recording sees
    the signal."""

    def run():
        deadline = time.monotonic() + 120
        while not ready():
            if time.monotonic() > deadline:
                return
            time.sleep(0.001)
        os.kill(os.getpid(), signal.SIGINT)
        seen["t"] = time.perf_counter()
        seen["count"] = read_count()

    sender = threading.Thread(target=run, daemon=True)
    sender.start()
    return sender


def noted(error, pattern):
    """The number a pmp note on `error` gives for `pattern`."""
    notes = getattr(error, "__notes__", [])
    found = [m for m in (re.search(pattern, n) for n in notes) if m]
    assert found, notes
    return float(found[-1].group(1))


def test_sigint_stops_a_reach_batch_within_one_chunk(panda, default_sigint):
    total, chunk = 20_000, 40
    positions, rotations = panda.random_targets(total, seed=3)
    done = [0]

    def progress(d, t):
        assert t == total
        done[0] = d

    seen = {}
    # The signal comes once three chunks are done: the batch is running, far from its end.
    sender = send_sigint_when(lambda: done[0] >= 3 * chunk, lambda: done[0], seen)
    with pytest.raises(KeyboardInterrupt) as caught:
        pmp.reach(panda, positions, rotations, threads=2, chunk=chunk, progress=progress)
    latency = time.perf_counter() - seen["t"]
    sender.join()
    stopped_at = noted(caught.value, r"stopped after (\d+) of 20000 targets")
    # progress(done) runs before each check; the chunk running when the signal came is the last
    # one: at most one chunk past the count the sender read (done[0] can only lag the batch).
    assert seen["count"] <= stopped_at <= seen["count"] + chunk, (seen, stopped_at)
    assert stopped_at % chunk == 0 and stopped_at < total
    print(f"reach: SIGINT after {seen['count']} targets, stopped after {stopped_at:.0f}, {latency * 1e3:.0f} ms later")


def long_scenario(tmp_path, limits=""):
    path = tmp_path / "long.toml"
    path.write_text(LONG_SCENARIO.format(limits=limits))
    return path


def interrupted_within_one_check(call):
    """Runs `call` (a simulation checking signals every 20 ms), sends SIGINT from a thread once
    it has checked three times, and returns the KeyboardInterrupt and the checks made: the
    call must stop at the first check after the signal."""
    before = _pmp._signal_checks()
    seen = {}
    sender = send_sigint_when(lambda: _pmp._signal_checks() >= before + 3, _pmp._signal_checks, seen)
    with pytest.raises(KeyboardInterrupt) as caught:
        call()
    latency = time.perf_counter() - seen["t"]
    after = _pmp._signal_checks()
    sender.join()
    # Checks made after the sender read the count: the one that saw the signal, at most.
    assert seen["count"] <= after <= seen["count"] + 1, (seen, after)
    return caught.value, latency


def test_sigint_stops_a_scenario_run_within_one_check(tmp_path, default_sigint):
    error, latency = interrupted_within_one_check(lambda: pmp.run_scenario(long_scenario(tmp_path)))
    # Three checks, 20 ms apart, and one more: the gesture stopped early in its 100 s.
    t = noted(error, r"interrupted at t = ([0-9.e+-]+) s")
    assert 0 < t < 100
    print(f"run_scenario: stopped at t = {t:.3f} s of 100, {latency * 1e3:.0f} ms after SIGINT")


def test_sigint_stops_a_scene_and_a_controllers_timing(tmp_path, default_sigint):
    path = long_scenario(tmp_path)
    interrupted_within_one_check(lambda: pmp.run_scenario_str(path.read_text()))
    # With rate limits, the Controller times the gesture by running it (covertly) first.
    limited = long_scenario(tmp_path, limits="[bodies.limits]\nvelocity = 0.5")
    error, _ = interrupted_within_one_check(lambda: pmp.Controller(limited))
    assert 0 < noted(error, r"interrupted at t = ([0-9.e+-]+) s") < 100


def test_sigint_inside_a_python_field_is_a_keyboard_interrupt(default_sigint):
    # The handler runs in the field's Python code: its KeyboardInterrupt is re-raised as such,
    # not wrapped in a GestureError.
    calls = [0]

    def field(t, q, position, rotation):
        calls[0] += 1
        return [0.0, 0.0, 0.0]

    scene = pmp.Scene(euler_dt=1e-4, record_interval=0.01)
    scene.body("arm", "builtin:paper-arm")
    scene.gate("reach", 100.0)
    scene.field("arm", "reach", field, frame="hand_tip", gating="shared")
    seen = {}
    sender = send_sigint_when(lambda: calls[0] >= 100, lambda: calls[0], seen)
    with pytest.raises(KeyboardInterrupt):
        scene.run()
    sender.join()
    # Python runs the handler at its next check of pending signals: at the latest in the call
    # after the one running when the sender read the count (or in the run's own check).
    assert calls[0] <= seen["count"] + 1, (calls, seen)
