//! Absurd but finite numbers are refused by their documented ranges (scenarios/README.md,
//! "Ranges"), with the key: the box side of 1e308 m that made parry's EPA panic, the stroke
//! sequence opening at −1e308 s that ran for minutes (issue 25), and every kind of the table.

use std::path::Path;

use pmp_scenario::{Scenario, ScenarioError};

/// A scenario that builds (the paper arm with its collision shapes, one gate, a goal, an obstacle, a stroke sequence), with
/// `{NAME}` markers for the values the tests replace.
const BASE: &str = r#"
duration = {DURATION}
record_interval = {INTERVAL}

[[bodies]]
name = "arm"
robot = "robots/paper_arm.urdf"
tip = "hand_tip"
q0_deg = [0, 0, 0, {Q}, 0, 0, 0]
compliance = [1, 1, 1, 1, 1, 1, {C}]

[[gates]]
name = "reach"
t0 = {T0}
duration = 1.0

[[gates]]
name = "strokes"
t0 = {ST0}
duration = {SD}
count = {COUNT}

[[obstacles]]
name = "table"
shape = "box"
size = [0.8, {SIDE}, 0.04]
translation = [0.3, -0.4, {Z}]

[[obstacles]]
name = "ball"
shape = "sphere"
radius = {R}
translation = [1.5, 1.5, 1.5]
velocity = [0, {V}, 0]

[[tasks]]
kind = "position"
body = "arm"
gate = "reach"
frame = "hand_tip"
goal = [0.3, -0.5, {GOAL}]
k2 = {K2}

[[tasks]]
kind = "obstacles"
body = "arm"
gate = "reach"
influence = {D0}

[[events]]
t = {TE}
task = "position"
goal = [0.2, -0.5, 0.6]
"#;

const DEFAULTS: [(&str, &str); 16] = [
    ("DURATION", "1.5"),
    ("INTERVAL", "0.005"),
    ("Q", "30"),
    ("C", "1"),
    ("T0", "0"),
    ("ST0", "0"),
    ("SD", "0.4"),
    ("COUNT", "3"),
    ("SIDE", "0.6"),
    ("Z", "0.2"),
    ("R", "0.05"),
    ("V", "-0.5"),
    ("GOAL", "0.6"),
    ("K2", "50"),
    ("D0", "0.1"),
    ("TE", "0.4"),
];

/// BASE with `name` set to `value`, the others at their defaults.
fn with(name: &str, value: &str) -> String {
    let mut text = BASE.to_owned();
    for (k, v) in DEFAULTS {
        text = text.replace(&format!("{{{k}}}"), if k == name { value } else { v });
    }
    text
}

/// The key of the error that building `text` gives (`None`: it built).
fn refused_key(text: &str) -> Option<(String, String)> {
    let scenario = Scenario::from_toml_str(text).unwrap_or_else(|e| panic!("parse: {e}"));
    // Robot paths are relative to the repository's root.
    match scenario.build(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")) {
        Ok(_) => None,
        Err(ScenarioError::Invalid { key, message, .. }) => Some((key, message)),
        Err(e) => panic!("not a keyed error: {e}"),
    }
}

#[test]
fn the_base_builds() {
    assert_eq!(refused_key(&with("", "")), None);
}

#[test]
fn the_1e308_box_and_the_minus_1e308_stroke_start_are_refused_by_key() {
    let (key, message) = refused_key(&with("SIDE", "1e308")).expect("refused");
    assert_eq!(key, "obstacles[0].size[1]");
    assert!(message.contains("[0.000001, 1000] m") && message.contains("got 1e308"), "{message}");
    let (key, message) = refused_key(&with("ST0", "-1e308")).expect("refused");
    assert_eq!(key, "gates[1].t0");
    assert!(message.contains("[-100000, 100000] s"), "{message}");
}

/// One value just outside each kind's range (and one at its edge, which builds): the table of
/// scenarios/README.md, row by row.
#[test]
fn every_kind_is_refused_just_outside_its_range_and_accepted_at_its_edge() {
    let cases: [(&str, &str, &str, &str); 15] = [
        // marker, at the edge, just outside, the key refused
        ("Z", "-1000", "-1000.001", "obstacles[0].translation[2]"),
        ("GOAL", "1000", "1000.1", "tasks[0].goal[2]"),
        ("SIDE", "1e-6", "0.9e-6", "obstacles[0].size[1]"),
        ("R", "1000", "1000.5", "obstacles[1].radius"),
        ("D0", "1000", "1001", "tasks[1].influence"),
        ("T0", "-1e5", "-1.00001e5", "gates[0].t0"),
        ("TE", "1e5", "1.1e5", "events[0].t"),
        ("SD", "1e-3", "0.9e-3", "gates[1].duration"),
        ("DURATION", "1e-3", "-0.0", "duration"),
        ("INTERVAL", "1e-5", "0.9e-5", "record_interval"),
        ("K2", "1e6", "1.1e6", "tasks[0].k2"),
        ("C", "1e6", "0", "bodies[0].compliance[6]"),
        ("Q", "1e4", "-1.1e4", "bodies[0].q0_deg[3]"),
        ("V", "1000", "-1001", "obstacles[1].velocity[1]"),
        ("COUNT", "10000", "10001", "gates[1].count"),
    ];
    for (marker, edge, outside, key) in cases {
        // The edge may still be refused by another bound (the record's size, a gate's close):
        // it must not be refused for this key.
        let edge_key = refused_key(&with(marker, edge)).map(|(k, _)| k);
        assert_ne!(edge_key.as_deref(), Some(key), "{marker} = {edge} refused");
        let refused = refused_key(&with(marker, outside)).map(|(k, _)| k);
        assert_eq!(refused.as_deref(), Some(key), "{marker} = {outside}");
    }
}

/// The record fits in memory: at most 2·10⁵ samples over the run's span, which is `duration`,
/// or else the last gate deadline (a stroke sequence opening late).
#[test]
fn a_record_of_more_than_2e5_samples_is_refused() {
    // 999 s every 5 ms: 199 800 samples, under the cap; 1000.01 s is over it.
    assert_eq!(refused_key(&with("DURATION", "999")), None);
    let (key, message) = refused_key(&with("DURATION", "1000.01")).expect("refused");
    assert_eq!(key, "record_interval", "{message}");
    // Without `duration`: a stroke sequence closing at 9·10⁴ s.
    let text = with("ST0", "9e4").replace("duration = 1.5\n", "");
    assert_eq!(refused_key(&text).map(|(k, _)| k).as_deref(), Some("record_interval"));
    // A sequence of allowed start, duration and count that closes after 10⁵ s.
    let text = with("ST0", "9e4").replace("count = 3", "count = 10000").replace("duration = 0.4", "duration = 10");
    assert_eq!(refused_key(&text).map(|(k, _)| k).as_deref(), Some("gates[1]"));
}
