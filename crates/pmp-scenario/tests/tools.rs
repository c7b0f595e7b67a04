//! `[[tools]]`: a stick on the Panda's flange (scenarios/panda_stick.toml): its tip is a frame
//! that tasks name, its shape one the obstacle field keeps clear; bad tools name their key.

use std::path::{Path, PathBuf};

use pmp_scenario::{run_file, run_str};

fn scenario() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/panda_stick.toml")
}

fn text() -> String {
    std::fs::read_to_string(scenario()).unwrap()
}

/// The stick's lines in scenarios/panda_stick.toml: where a tool URDF goes instead.
const STICK: &str = "translation = [0, 0, 0.2]     # the tip, 20 cm out
shape = \"capsule\"             # back from the tip along the tool's −z: the shaft
radius = 0.01
length = 0.18
";

fn dir() -> PathBuf {
    scenario().parent().unwrap().to_owned()
}

#[test]
fn the_stick_tip_reaches_and_its_shaft_keeps_clear_of_the_ball() {
    let run = run_file(&scenario()).unwrap();
    let tip = &run.outcome.report.tasks[0];
    assert_eq!(tip.field, "stick_tip");
    // The tip, not the flange, is at the goal: 0.1 mm is the acceptance, the run gives ~1e-12.
    assert!(tip.error <= 1e-4, "{tip:?}");
    let body = &run.clearance[0];
    assert_eq!(body.penetrations, 0, "{:?}", body.min);
    assert!(run.verdict.reached);
    // Without the obstacles task, the shaft (not the tip) goes through the ball.
    let text = text();
    let (start, end) = (
        text.find("[[tasks]]\nbody = \"panda\"\nkind = \"obstacles\"").unwrap(),
        text.find("influence = 0.05\n").unwrap(),
    );
    let bare = format!("measure_clearance = true\n{}{}", &text[..start], &text[end + "influence = 0.05\n".len()..]);
    let run = run_str(&bare, &dir()).unwrap();
    let min = run.clearance[0].min.clone().unwrap();
    assert!(min.distance < -0.01 && min.link == "tool:stick" && min.other == "ball", "{min:?}");
}

#[test]
fn bad_tools_name_their_key() {
    let cases = [
        (r#"link = "panda_link8""#, r#"link = "panda_hand""#, "tools[0].link", "no link `panda_hand`"),
        (
            r#"body = "panda"
link"#,
            r#"body = "robot"
link"#,
            "tools[0].body",
            "unknown body `robot`",
        ),
        ("radius = 0.01\n", "", "tools[0]", "needs `radius`"),
        (
            "shape = \"capsule\"             # back from the tip along the tool's −z: the shaft\n",
            "",
            "tools[0]",
            "need a `shape`",
        ),
        ("length = 0.18\n", "length = -0.18\n", "tools[0].length", ""),
        (r#"frame = "tool:stick""#, r#"frame = "tool:brush""#, "tasks[0].frame", "tool:brush"),
    ];
    for (from, to, key, words) in cases {
        let text = text().replacen(from, to, 1);
        assert_ne!(text, self::text(), "{from}");
        let e = run_str(&text, &dir()).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(words), "{from} → {to}: {e}");
    }
}

/// The stick as a URDF of its own (robots/tools/stick.urdf: rigid, 200 g, its root the held end)
/// mounted on the flange, its tip link the tool's frame: the same tip as the spec's (20 cm out),
/// reached as well, its shaft (the URDF's cylinder) kept clear of the ball; and its mass joins
/// the body's, at the rod's middle (the Panda's centre of mass moves by m (p − c) / (M + m)).
#[test]
fn a_tool_from_its_own_urdf_is_mounted_with_its_shapes_and_mass() {
    let spec = STICK;
    let text = text();
    assert!(text.contains(spec));
    let mounted = text.replacen(spec, "urdf = \"../robots/tools/stick.urdf\"\ntip = \"stick_tip\"\n", 1);
    let held = run_str(&mounted, &dir()).unwrap();
    let bare = run_file(&scenario()).unwrap();
    let (tip, spec_tip) = (&held.outcome.report.tasks[0], &bare.outcome.report.tasks[0]);
    assert!(tip.error <= 1e-4 && held.verdict.reached, "{tip:?}");
    assert_eq!(held.clearance[0].penetrations, 0, "{:?}", held.clearance[0].min);
    // The same tip at the start: the first recorded value of the task.
    let first = |run: &pmp_scenario::ScenarioRun| run.outcome.record.samples[0].tasks[0].task.unwrap().value;
    assert!((first(&held) - first(&bare)).norm() < 1e-12, "{} vs {}", first(&held), first(&bare));
    assert!(spec_tip.error <= 1e-4, "{spec_tip:?}");
    // The mass: 0.2 kg more than the Panda's own, its centre at the rod's middle, 10 cm out of
    // the flange: c' = (M c + m p) / (M + m) at the start posture (to rounding).
    let (with, without) = (&held.simulation.scene().bodies()[0], &bare.simulation.scene().bodies()[0]);
    let (m_with, m_without) = (with.model.total_mass(), without.model.total_mass());
    assert!((m_with - m_without - 0.2).abs() < 1e-12, "{m_with} vs {m_without}");
    let centre = |body: &pmp_synergy::Body| {
        let mut data = pmp_chain::Data::new(&body.model);
        data.update(&body.model, &body.q0).unwrap();
        let com = pmp_chain::CenterOfMass::new(&body.model).update(&body.model, &data).unwrap();
        (com, data)
    };
    let ((c_with, data), (c_without, _)) = (centre(with), centre(without));
    let flange = data.frame_pose(with.model.frame_id("panda_link8").unwrap());
    let middle = flange * nalgebra::Point3::new(0.0, 0.0, 0.1);
    let expected = (c_without.coords * m_without + middle.coords * 0.2) / m_with;
    assert!((c_with.coords - expected).norm() < 1e-12, "{c_with} vs {expected}");
}

#[test]
fn bad_tool_urdfs_name_their_key() {
    let spec = STICK;
    let moving = std::env::temp_dir().join("pmp-tool-moving.urdf");
    std::fs::write(
        &moving,
        std::fs::read_to_string(dir().join("../robots/tools/stick.urdf")).unwrap().replace(
            "type=\"fixed\">",
            "type=\"prismatic\"><axis xyz=\"0 0 1\"/><limit lower=\"0\" upper=\"0.1\" effort=\"1\" velocity=\"1\"/>",
        ),
    )
    .unwrap();
    let cases = [
        (
            "urdf = \"../robots/tools/stick.urdf\"\ntip = \"stick_end\"\n".to_owned(),
            "tools[0].tip",
            "no link `stick_end`",
        ),
        ("urdf = \"../robots/tools/wand.urdf\"\n".to_owned(), "tools[0].urdf", ""),
        (format!("urdf = \"{}\"\n", moving.display()), "tools[0].urdf", "moving joints: stick_tip_joint"),
        (format!("urdf = \"../robots/tools/stick.urdf\"\n{spec}"), "tools[0]", "not both"),
        ("tip = \"stick_tip\"\n".to_owned(), "tools[0].tip", "give one"),
    ];
    for (to, key, words) in cases {
        let text = text().replacen(spec, &to, 1);
        let e = run_str(&text, &dir()).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(words), "{to}: {e}");
    }
}
