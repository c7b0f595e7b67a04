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
