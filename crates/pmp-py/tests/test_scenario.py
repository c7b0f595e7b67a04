"""Scenarios from Python: the record and report of `pmp run`, TOML text, the scene builder
(which must build the very gesture its file would), and the error paths."""

import csv
import json
import math
import subprocess

import numpy as np
import pytest

import pmp


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    return {h: np.array([float(r[i]) if r[i] else math.nan for r in body]) for i, h in enumerate(head)}


def assert_same_record(a, b):
    assert list(a) == list(b)
    for name in a:
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


def test_record_matches_pmp_run(pmp_cli, root, tmp_path):
    scenario = root / "scenarios" / "fig7.toml"
    subprocess.run([pmp_cli, "run", str(scenario), "--out", str(tmp_path / "cli"), "--quiet"], check=True)
    report, record = pmp.run_scenario(scenario, out=tmp_path / "py")
    # record.csv prints shortest round-trip floats: the columns are equal bit for bit.
    assert_same_record(record, read_csv(tmp_path / "cli" / "record.csv"))
    assert (tmp_path / "py" / "record.csv").read_text() == (tmp_path / "cli" / "record.csv").read_text()
    cli_report = json.loads((tmp_path / "cli" / "report.json").read_text())
    assert report == cli_report
    # fig7.toml: 1 s at 1 ms records.
    assert report["reached"] and len(record["t_s"]) == 1001


def test_scenario_text_resolves_paths_in_base_dir(root):
    text = (root / "scenarios" / "fig6_learned.toml").read_text()
    report, _ = pmp.run_scenario_str(text, base_dir=root / "scenarios")
    assert report["scenario"] == "<string>" and report["tasks"]


def fig6_scene():
    scene = pmp.Scene("Fig. 6: position reach of the paper arm, 1.04 m in 1 s", record_interval=0.002)
    scene.body("right", pmp.Robot.paper_arm(), q0=np.radians([0, 0, 0, 30, 0, 0, 0]))
    scene.gate("reach", 1.0)
    scene.position("right", "hand_tip", "reach", goal_offset=[0.311859694699, -0.571742773615, -0.810835206217],
                   k1=1.0, k2=50.0, name="hand")
    return scene


def test_scene_builds_the_gesture_of_its_file(root):
    # The builder writes the format: fig6.toml's gesture, key for key, gives its record.
    _, from_file = pmp.run_scenario(root / "scenarios" / "fig6.toml")
    scene = fig6_scene()
    report, from_scene = scene.run()
    assert report["reached"]
    for name in from_file:
        # q0 passes through degrees (rad → deg → rad): one ulp at most at the start, which the
        # flow carries along; 1e-12 rad/m is a thousand ulps and a millionth of the tolerance.
        np.testing.assert_allclose(from_scene[name], from_file[name], rtol=0, atol=1e-12, err_msg=name)
    # Its TOML runs the same gesture.
    _, again = pmp.run_scenario_str(scene.to_toml())
    assert_same_record(again, from_scene)


def test_scene_with_obstacle_and_events(root):
    scene = pmp.Scene(duration=1.2)
    scene.body("arm", root / "robots" / "paper_arm.urdf", tip="hand_tip")
    scene.gate("reach", 1.0)
    scene.position("arm", "hand_tip", "reach", goal_offset=[0.0, -0.15, -0.1], name="hand")
    scene.range_of_motion("arm", "reach")
    scene.obstacle("ball", "sphere", radius=0.05, translation=[0.0, -0.1, 0.8])
    scene.obstacles("arm", "reach", influence=0.05)
    scene.event(0.4, "hand", goal_offset=[0.05, -0.15, -0.1])
    report, record = scene.run(base_dir=root)
    assert report["reached"], report
    # The goal moved 5 cm in x: the hand ends at the new one. The ball sits off the path (what
    # is checked is that obstacles, their fields and events pass through the builder; the
    # obstacle fields themselves are tested in Rust): a clearance column, positive throughout.
    assert report["tasks"][0]["error"] < 1e-3 and record["arm.clearance_m"].min() > 0


def test_scene_tool_builds_the_gesture_of_its_file(root):
    # scenarios/panda_stick.toml through the builder: the stick's tip is a frame tasks name.
    _, from_file = pmp.run_scenario(root / "scenarios" / "panda_stick.toml")
    scene = pmp.Scene("Panda reaches with the tip of a 20 cm stick past a ball")
    scene.body("panda", root / "robots" / "panda.urdf", base="panda_link0", tip="panda_link8",
               q0=np.radians([0, -45, 0, -135, 0, 90, 45]))
    tip = scene.tool("stick", "panda", "panda_link8", translation=[0, 0, 0.2], shape="capsule", radius=0.01,
                     length=0.18)
    assert tip == "tool:stick"
    scene.obstacle("ball", "sphere", radius=0.03, translation=[0.375, 0.105, 0.412])
    scene.gate("reach", 1.5)
    scene.position("panda", tip, "reach", goal_offset=[0.15, 0.25, -0.2], name="stick_tip")
    scene.obstacles("panda", "reach", influence=0.05)
    scene.range_of_motion("panda", "reach")
    report, from_scene = scene.run()
    assert report["reached"] and report["tasks"][0]["error"] < 1e-4, report["tasks"]
    # q0 passes through degrees: one ulp at the start, carried along (as for fig6 above).
    for name in ["panda.stick_tip.value_x_m", "panda.q4_rad"]:
        np.testing.assert_allclose(from_scene[name], from_file[name], rtol=0, atol=1e-9, err_msg=name)


def test_scene_tool_from_its_own_urdf(root):
    # The same stick as a URDF of its own (robots/tools/stick.urdf), its tip link the frame.
    scene = pmp.Scene("Panda with a stick of its own URDF")
    scene.body("panda", root / "robots" / "panda.urdf", base="panda_link0", tip="panda_link8",
               q0=np.radians([0, -45, 0, -135, 0, 90, 45]))
    tip = scene.tool("stick", "panda", "panda_link8", urdf=root / "robots" / "tools" / "stick.urdf", tip="stick_tip")
    scene.gate("reach", 1.5)
    scene.position("panda", tip, "reach", goal_offset=[0.15, 0.25, -0.2], name="stick_tip")
    scene.range_of_motion("panda", "reach")
    report, record = scene.run()
    assert report["reached"] and report["tasks"][0]["error"] < 1e-4, report["tasks"]


def test_scenario_errors(root, tmp_path):
    with pytest.raises(FileNotFoundError, match="nothing.toml"):
        pmp.run_scenario(tmp_path / "nothing.toml")
    with pytest.raises(pmp.InputError, match="expected"):
        pmp.run_scenario_str("[[bodies]\nname = 1")
    scene = pmp.Scene()
    scene.body("arm", "builtin:paper-arm")
    scene.gate("reach", 1.0)
    scene.position("arm", "elbow_tip", "reach", goal=[0, 0, 0.5])
    with pytest.raises(pmp.InputError, match=r"tasks\[0\]\.frame"):
        scene.run()
    scene = pmp.Scene()
    scene.body("arm", "builtin:paper-arm")
    scene.gate("reach", -1.0)
    with pytest.raises(ValueError, match=r"gates\[0\]\.duration"):
        scene.run()
    with pytest.raises(pmp.InputError, match="from_urdf"):
        pmp.Scene().body("arm", pmp.Robot.from_urdf_str((root / "robots" / "panda.urdf").read_text()))


def test_scene_model_keyword_names_its_replacement(root):
    # `model=` split into `network=` (position, pose) and `geometry=` (collision tasks).
    scene = pmp.Scene()
    with pytest.raises(TypeError, match="use `network=`"):
        scene.position("arm", "hand_tip", "reach", goal_offset=[0.1, 0, 0], model="hand.safetensors")
    with pytest.raises(TypeError, match="use `network=`"):
        scene.pose("arm", "hand_tip", "reach", axis=[0, 0, 1], angle_deg=10, model="rotation.safetensors")
    for method in (scene.obstacles, scene.self_collision):
        with pytest.raises(TypeError, match="use `geometry=`"):
            method("arm", "reach", model="capsules")
    with pytest.raises(TypeError, match="use `geometry=`"):
        scene.body_collision("left", "right", "reach", model="capsules")
    # The same key through the generic `task` reaches the format, which names the new key too.
    scene.body("arm", "builtin:paper-arm")
    scene.gate("reach", 1.0)
    scene.task("obstacles", "arm", "reach", model="capsules")
    with pytest.raises(pmp.InputError, match=r"tasks\[0\].*`model` is renamed.*geometry = \"capsules\""):
        scene.run(base_dir=root)


def test_controller_ticks_keep_the_rate_limits_and_land_on_the_goal(root):
    # The Panda reach of scenarios/panda_reach.toml as a control loop, the robot following its
    # commands: the commanded rates (differences of the commanded postures, 1 ms apart) keep
    # the URDF's velocities and Franka's accelerations, and the flange ends on its goal.
    scenario = root / "scenarios" / "panda_reach.toml"
    c = pmp.Controller(scenario, dt=0.001)
    report, _ = pmp.run_scenario(scenario)
    q = np.radians([0, -45, 0, -135, 0, 90, 45])
    commands = [q]
    while c.time < c.duration + 0.01:
        q, qd, qdd = c.tick(q)
        commands.append(q)
    commands = np.array(commands)
    v = np.abs(np.diff(commands, axis=0)) / 1e-3
    a = np.abs(np.diff(commands, n=2, axis=0)) / 1e-6
    assert (v.max(axis=0) <= np.array([2.175] * 4 + [2.61] * 3) * (1 + 1e-9)).all(), v.max(axis=0)
    assert (a.max(axis=0) <= np.array([15, 7.5, 10, 12.5, 15, 20, 20]) * (1 + 1e-6)).all(), a.max(axis=0)
    np.testing.assert_allclose(commands[-1], report["bodies"][0]["q_rad"], atol=1e-3)
    with pytest.raises(pmp.InputError):
        c.tick(np.zeros(6))


def test_scene_tool_hand_over_is_the_file_s(root):
    # scenarios/panda_pass_stick.toml's two tools through the builder: `from_` is the file's
    # `from` (a Python keyword), and the scene writes the same hand-over.
    scene = pmp.Scene("pass")
    keys = dict(shape="capsule", radius=0.01, length=0.16)
    scene.tool("stick", "giver", "panda_link8", translation=[0, 0, 0.2], until=1.2, **keys)
    scene.tool("stick", "taker", "panda_link8", axis=[1, 0, 0], angle_deg=180, from_=1.2, **keys)
    text = scene.to_toml()
    assert "from = 1.2" in text and "until = 1.2" in text and "from_" not in text, text
    report, _ = pmp.run_scenario(root / "scenarios" / "panda_pass_stick.toml")
    [handover] = report["handovers"]
    assert (handover["tool"], handover["from"], handover["to"]) == ("stick", "giver", "taker")
    assert handover["gap_m"] < 2e-4 and handover["turn_deg"] < 0.1, handover
    # The meeting's tasks are judged at the hand-over, the carrying at the end.
    at = {(t["body"], t["field"]): t["at_s"] for t in report["tasks"]}
    assert at[("taker", "tip")] == pytest.approx(handover["t_s"]) and at[("taker", "carry")] == report["final_time_s"]
