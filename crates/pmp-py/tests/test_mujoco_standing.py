"""Whole-body reaching while standing in a physics simulator: scenarios/reach_while_standing.toml
exported at 1 kHz and followed by Talos standing free on a floor in MuJoCo (nothing holds it up
but the floor's contacts with its feet; every joint under a position servo). The harness is
crates/pmp-py/examples/mujoco_standing.py (its docstring says how); here it is asserted on:

- with the balance task, Talos stands through the gesture: its feet neither lift nor slide off
  (≤ 5 mm: MuJoCo's contacts settle by millimetres under 93 kg) and the hand ends within 2 cm of
  where pmp put it (the servos sag under gravity by a few mrad per joint, over a 1 m lever);
- without it, the same reach carries the centre of mass past the toes and Talos falls;
- the same reach in 2 s keeps the centre of mass over the feet but not the zero-moment point:
  pmp's report says so (`zmp_outside`), and in MuJoCo Talos rolls over its toes.
"""

import importlib.util

import pytest

mujoco = pytest.importorskip("mujoco")

import pmp  # noqa: E402
from conftest import ROOT  # noqa: E402

spec = importlib.util.spec_from_file_location("mujoco_standing", ROOT / "crates/pmp-py/examples/mujoco_standing.py")
harness = importlib.util.module_from_spec(spec)
spec.loader.exec_module(harness)

SETTLING = 0.005  # m
HAND = 0.02  # m


def test_talos_stands_through_the_reach_with_its_balance_task():
    stood = harness.stand(balance=True)
    print(stood)
    assert stood.pmp_reached
    assert not stood.fell()
    assert stood.foot_lift <= SETTLING and stood.foot_slip <= SETTLING, stood
    assert stood.hand_error <= HAND, stood
    assert stood.com_clearance > 0.0, "MuJoCo's centre of mass stays over the feet"


def test_without_its_balance_task_talos_falls():
    fell = harness.stand(balance=False)
    print(fell)
    assert fell.fell() and fell.com_clearance < 0.0, fell


def test_too_fast_the_report_warns_and_talos_falls():
    fast = harness.scenario_text(True).replace('name = "reach"\nduration = 6.0', 'name = "reach"\nduration = 2.0')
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
