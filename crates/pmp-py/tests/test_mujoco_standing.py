"""Whole-body reaching while standing in a physics simulator: scenarios/reach_while_standing.toml
exported at 1 kHz and followed by Talos standing free on a floor in MuJoCo (nothing holds it up
but the floor's contacts with its feet; every joint under a position servo). The harness is
crates/pmp-py/examples/mujoco_standing.py (its docstring says how); here it is asserted on:

- with the balance task, Talos stands through the gesture: its feet rock and slide by a few
  millimetres (measured: 2.7 mm lift at the heels, 5.4 mm slip at the toes, as the body leans
  over them) but stay where they stood, within 1 cm (more would be a step or a fall); MuJoCo's
  centre of mass stays over them; and the hand ends within 2 cm of where pmp put it (the servos
  sag under gravity by a few mrad per joint, over a 1 m lever; measured 5 mm);
- without it, the same reach carries the centre of mass past the toes and Talos falls;
- the scenario asks for 2 s; the zero-moment point is a rate limit of the balance task's body,
  so the gesture runs in 3.68 s. Run as built in 2 s (`timing = "as_built"`) the centre of mass
  stays over the feet but the zero-moment point does not: pmp's report says so (`zmp_outside`),
  and in MuJoCo Talos rolls over its toes and falls.
"""

import importlib.util

import pytest

mujoco = pytest.importorskip("mujoco")

import pmp  # noqa: E402
from conftest import ROOT  # noqa: E402

spec = importlib.util.spec_from_file_location("mujoco_standing", ROOT / "crates/pmp-py/examples/mujoco_standing.py")
harness = importlib.util.module_from_spec(spec)
spec.loader.exec_module(harness)

HAND = 0.02  # m


def test_talos_stands_through_the_reach_with_its_balance_task():
    stood = harness.stand(balance=True)
    print(stood)
    assert stood.pmp_reached
    assert not stood.fell(), stood
    assert stood.hand_error <= HAND, stood
    assert stood.com_clearance > 0.0, "MuJoCo's centre of mass stays over the feet"


def test_without_its_balance_task_talos_falls():
    fell = harness.stand(balance=False)
    print(fell)
    assert fell.fell() and fell.com_clearance < 0.0, fell


def test_as_built_too_fast_the_report_warns_and_talos_falls():
    fast = 'timing = "as_built"\n' + harness.scenario_text(True)
    report, _ = pmp.run_scenario_str(fast)
    assert [w["kind"] for w in report["warnings"]] == ["zmp_outside"], report["warnings"]
    (balance,) = report["balance"]
    assert balance["com_clearance_m"] >= 0.01 and balance["zmp_clearance_m"] < 0.0 and balance["slower_by"] > 1.0
    original = harness.scenario_text
    harness.scenario_text = lambda balance: fast
    try:
        fell = harness.stand(balance=True)
    finally:
        harness.scenario_text = original
    print(fell)
    assert fell.fell(), fell
