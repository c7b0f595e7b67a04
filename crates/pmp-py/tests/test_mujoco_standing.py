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
- every joint's servo stays within its URDF effort limit (measured: 0.64 of it at the most, the
  right hip pitch), as pmp's report said it would: there, the ground's push is shared between the
  feet (the balance task's feet are the body's stance). Fixed at its left sole alone, pmp would
  have put the whole body on that ankle: 4× its roll joint's limit, where MuJoCo measures 0.16.
  Per joint, pmp's peak torques are within 17 % of MuJoCo's on every leg joint that carries a
  fifth of its limit (measured; the test guards 20 %). No closer agreement is owed: how two feet
  share one push is statically indeterminate, and the two choose differently, MuJoCo by its
  contacts' and servos' compliance, pmp by the least effort;
- the scenario asks for 2 s; the zero-moment point is a rate limit of the balance task's body,
  so the gesture runs in 3.70 s. Run as built in 2 s (`timing = "as_built"`) the centre of mass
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
    assert stood.effort_ratio < 1.0, f"{stood.effort_joint}: {stood.effort_ratio} of its effort limit"


def test_the_shared_push_predicts_what_the_servos_need():
    report, _ = pmp.run_scenario_str(harness.scenario_text(True))
    (body,) = report["bodies"]
    (effort,) = [u for u in body["rate_limits"] if u["kind"] == "effort"]
    assert max(effort["peak_over_limit"]) <= 1.0 and report["timing"]["limits_kept"]
    stood = harness.stand(balance=True)
    limits = harness.effort_limits()
    for name, predicted in zip(body["joint_names"], effort["peak"]):
        measured = stood.effort[name]
        print(f"{name:20s} pmp {predicted:7.2f} N·m   MuJoCo {measured:7.2f} N·m   limit {limits[name]:5.0f}")
        assert measured <= limits[name], name
        if name.startswith("leg_") and measured >= 0.2 * limits[name]:
            assert abs(predicted - measured) <= 0.2 * measured, (name, predicted, measured)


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
