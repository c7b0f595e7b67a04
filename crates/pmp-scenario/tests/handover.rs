//! A tool handed from one body to another (scenarios/panda_pass_stick.toml): both copies of the
//! stick's tip frame meet, the stick's shape changes bodies at that instant, and the taker's
//! obstacle field then keeps the shaft clear; bad hand-overs name their key.

use std::path::{Path, PathBuf};

use nalgebra::{Point3, Rotation3, Vector3};
use pmp_chain::{Data, Pose};
use pmp_scenario::{ScenarioRun, run_file, run_str};

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/panda_pass_stick.toml")
}

fn text() -> String {
    std::fs::read_to_string(scenario()).unwrap()
}

fn dir() -> PathBuf {
    scenario().parent().unwrap().to_owned()
}

/// The ball of the scenario: centre and radius (m).
const BALL: ([f64; 3], f64) = ([0.385, 0.0, 0.265], 0.03);

/// Per sample after time `after`, the clearance between the ball and the taker's stick, in
/// closed form from the flange's pose and the file's numbers, not from the collision crate:
/// the tool's frame is the flange turned 180° about x; the shaft is the capsule of radius 1 cm
/// whose axis runs 1 to 17 cm back from the tip along the tool's −z.
fn shaft_clearances(run: &ScenarioRun, after: f64) -> Vec<(f64, f64)> {
    let model = &run.simulation.scene().bodies()[1].model;
    let flange = model.frame_id("panda_link8").unwrap();
    let mut data = Data::new(model);
    let ball = Point3::from(BALL.0);
    let turn =
        Pose::from_parts(Default::default(), Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    let mut out = Vec::new();
    for s in run.outcome.record.samples.iter().filter(|s| s.t > after) {
        data.update(model, &s.bodies[1].q).unwrap();
        let tool = data.frame_pose(flange) * turn;
        let (tip, back) = (tool * Point3::origin(), tool.rotation * -Vector3::z());
        let (a, b) = (tip + 0.01 * back, tip + 0.17 * back);
        let along = ((ball - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
        out.push((s.t, (ball - (a + along * (b - a))).norm() - 0.01 - BALL.1));
    }
    out
}

#[test]
fn two_pandas_pass_the_stick_and_the_taker_keeps_its_shaft_clear() {
    let run = run_file(&scenario()).unwrap();
    assert!(run.verdict.reached, "{:?}", run.outcome.report.tasks);
    let [handover] = run.handovers.as_slice() else { panic!("one hand-over: {:?}", run.handovers) };
    assert_eq!((handover.tool.as_str(), handover.from.as_str(), handover.to.as_str()), ("stick", "giver", "taker"));
    // At the hand-over (as run: the Panda's speed limits re-time the gesture) both copies of the
    // tip frame are where their tasks took them: each within the tool acceptance's 0.1 mm and
    // 1 mrad of the shared goal, so at most twice that apart (the run gives ~1e-8 m).
    assert!(handover.gap <= 2e-4 && handover.turn <= 2e-3, "{handover:?}");
    assert!((handover.t - run.simulation.time_as_run(1.2)).abs() < 1e-12);
    // The tasks of the meeting are judged when their gate closes, at the hand-over, not at the
    // end, when the stick has been carried away.
    for t in &run.outcome.report.tasks {
        let meet = t.field == "tip" || t.field == "tip_pose";
        assert_eq!(meet, (t.at - handover.t).abs() < 1e-9, "{t:?}");
        assert!(t.error <= if t.field.contains("pose") { 1e-3 } else { 1e-4 }, "{t:?}");
    }
    // After it, the taker's shaft keeps clear of the ball, which comes within the barrier's
    // reach (influence 5 cm): the taker's obstacle field pushed on the stick.
    let after = shaft_clearances(&run, handover.t);
    let closest = after.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert!(closest.1 > 0.0 && closest.1 < 0.05, "closest (t, m): {closest:?}");
    // The same with the taker's copy of the stick without a shape: its obstacle field cannot
    // know of the shaft, which goes through the ball.
    let text = text();
    let taker = text.find("body = \"taker\"\nlink").unwrap();
    // (Nor can its wrist's grip on the giver's shaft be allowed.)
    let bare = text[..taker].to_owned()
        + &text[taker..].replacen("shape = \"capsule\"\nradius = 0.01\nlength = 0.16\n", "", 1).replacen(
            r#", ["panda_link7", "tool:stick"]"#,
            "",
            1,
        );
    assert_ne!(bare, text);
    let run = run_str(&bare, &dir()).unwrap();
    let after = shaft_clearances(&run, run.simulation.time_as_run(1.2));
    let closest = after.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert!(closest.1 < -0.005, "closest (t, m): {closest:?}");
}

#[test]
fn a_hand_over_far_apart_is_a_warning() {
    // The taker meets the stick 5 cm off: the tool would jump between hands.
    let text = text();
    let taker = text.find("name = \"tip\"\nbody = \"taker\"").unwrap();
    let off =
        text[..taker].to_owned() + &text[taker..].replacen("goal = [0.5, 0.0, 0.45]", "goal = [0.5, 0.05, 0.45]", 1);
    let run = run_str(&off, &dir()).unwrap();
    let gap = run.handovers[0].gap;
    assert!((gap - 0.05).abs() < 1e-3, "{gap}");
    let w = run.annotations.warnings.iter().find(|w| w.kind == "handover_gap").expect("a warning");
    assert_eq!(w.key, "tools[0].until");
    assert!(w.message.contains("50.0") && w.message.contains("stick"), "{}", w.message);
}

#[test]
fn a_hand_over_between_bodies_kept_apart_without_allowed_grips_is_a_warning() {
    // Without the body–body task's `allow`, its barrier would hold the wrists off the stick (run
    // by hand: the copies meet 2.8 mm apart after 43 s). Said when the scenario is built.
    let text = text();
    let line = "allow = [[\"tool:stick\", \"panda_link7\"], [\"panda_link7\", \"tool:stick\"]]\n";
    assert!(text.contains(line));
    let scenario = pmp_scenario::Scenario::from_toml_str(&text.replacen(line, "", 1)).unwrap();
    let built = scenario.build(&dir()).unwrap();
    let w = built.annotations.warnings.iter().find(|w| w.kind == "grip_kept_apart").expect("a warning");
    assert!(
        w.key.starts_with("tasks[") && w.message.contains("tool:stick") && w.message.contains("LINK OF taker"),
        "{w:?}"
    );
    // The file itself, which allows the grips, builds without it.
    let built = pmp_scenario::Scenario::from_toml_str(&text).unwrap().build(&dir()).unwrap();
    assert!(built.annotations.warnings.is_empty(), "{:?}", built.annotations.warnings);
}

#[test]
fn bad_hand_overs_name_their_key() {
    let cases = [
        ("from = 1.2 ", "from = 1.0 ", "tools[1].from", "two hands at once"),
        ("until = 1.2 ", "until = 0.0 ", "tools[0].until", "not after `from`"),
        ("from = 1.2 ", "from = -0.5 ", "tools[1].from", "before the gesture starts"),
        ("from = 1.2 ", "", "tools[1]", "give it `from` or `until`"),
        ("until = 1.2 ", "until = inf ", "tools[0].until", ""),
        (r#"["tool:stick", "panda_link7"]"#, r#"["tool:brush", "panda_link7"]"#, ".allow", "tool:brush"),
    ];
    for (from, to, key, words) in cases {
        let text = text().replacen(from, to, 1);
        assert_ne!(text, self::text(), "{from}");
        let e = run_str(&text, &dir()).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(words), "{from} → {to}: {e}");
    }
    // A tool given as a URDF has mass: it cannot change hands.
    let urdf = text().replacen(
        "shape = \"capsule\"             # back from the tip along the tool's −z: the shaft\nradius = 0.01\nlength = 0.16\n",
        "urdf = \"../robots/tools/stick.urdf\"\n",
        1,
    );
    assert_ne!(urdf, text());
    let e = run_str(&urdf, &dir()).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("tools[0].until") && e.contains("mass"), "{e}");
}
