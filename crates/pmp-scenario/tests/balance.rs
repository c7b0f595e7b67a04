//! `kind = "balance"`: the support polygon from the feet's collision geometry, and its bad
//! input as typed errors naming the key.

use std::path::{Path, PathBuf};

use pmp_scenario::run_str;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Talos (robots/talos) standing on both feet, the right hand held still, with a balance
/// task whose keys are `balance`.
fn talos(balance: &str) -> String {
    format!(
        r#"
[[bodies]]
name = "talos"
robot = "robots/talos/talos.urdf"
base = "left_sole_link"
tips = ["gripper_right_base_link", "right_sole_link"]
q0_deg = [-0.0979, -25.671, 49.239, -23.569, 0, 0,   0, 0.3874,   -14.809, -9.915, 0.01146, -30.101, 0, 0, 5.7296,   0, 0, -23.569, 49.239, -25.671, -0.0979]
[bodies.limits]
urdf = false
[[gates]]
name = "reach"
duration = 0.2
[[tasks]]
body = "talos"
kind = "position"
frame = "gripper_right_base_link"
goal_offset = [0, 0, 0]
gate = "reach"
[[tasks]]
body = "talos"
kind = "balance"
gate = "reach"
{balance}
"#
    )
}

fn error(balance: &str) -> String {
    run_str(&talos(balance), &repo()).map(|_| ()).unwrap_err().to_string()
}

#[test]
fn a_standing_body_with_its_feet_for_support_runs() {
    // Standing upright, the centre of mass is over the middle of the feet's polygon, far
    // inside: the gesture holds (the polygon itself is pmp-collide's tests/ground.rs).
    let run = run_str(&talos(r#"feet = ["leg_left_6_link", "leg_right_6_link"]"#), &repo()).unwrap();
    assert!(run.outcome.report.reached, "{:#?}", run.outcome.report.tasks);
}

#[test]
fn a_goal_the_balance_forbids_is_not_reached_and_says_why() {
    // 1.5 m ahead of the feet at knee height: no posture keeps the centre of mass over them.
    let text = talos(r#"feet = ["leg_left_6_link", "leg_right_6_link"]"#)
        .replace("goal_offset = [0, 0, 0]", "goal = [1.5, -0.2, 0.4]")
        .replace("duration = 0.2", "duration = 2.0");
    let run = run_str(&text, &repo()).unwrap();
    let verdict = &run.verdict;
    assert!(!verdict.reached);
    let why = &verdict.tasks[0];
    assert!(why.iter().any(|w| w.kind == "balance" && w.message.contains("centre of mass")), "{why:?}");
}

#[test]
fn bad_balance_tasks_name_their_key() {
    let cases = [
        (r#"feet = ["left_sole_link"]"#, "tasks[1].feet", "no collision shapes"),
        (r#"feet = ["left_shoe"]"#, "tasks[1].feet", "not a link"),
        (r#"feet = []"#, "tasks[1].feet", "no feet"),
        ("", "tasks[1]", "exactly one of `support`"),
        (r#"support = [[0, 0], [0.1, 0], [0.2, 0]]"#, "tasks[1].support", "degenerate"),
        (
            r#"support = [[0, 0], [0.1, 0], [0, 0.1]]
margin = 0.1"#,
            "tasks[1].support",
            "no room",
        ),
        (
            r#"feet = ["leg_left_6_link"]
margin = -0.01"#,
            "tasks[1].margin",
            "",
        ),
        (
            r#"feet = ["leg_left_6_link", "leg_right_6_link"]
attract = -5"#,
            "tasks[1].attract",
            "",
        ),
        (
            r#"feet = ["leg_left_6_link", "leg_right_6_link"]
friction = 0"#,
            "tasks[1].friction",
            "",
        ),
        (
            // A second balance task on the same body (each foot on its own) would replace the
            // first's polygon in the body's rate limits: refused.
            r#"feet = ["leg_left_6_link"]
[[tasks]]
body = "talos"
kind = "balance"
gate = "reach"
name = "right"
feet = ["leg_right_6_link"]"#,
            "tasks[2].body",
            "already has a balance task (`tasks[1]`)",
        ),
    ];
    for (keys, key, words) in cases {
        let e = error(keys);
        assert!(e.contains(key) && e.contains(words), "{keys}: {e}");
    }
}

#[test]
fn a_body_without_masses_has_no_balance() {
    let text = r#"
[[bodies]]
name = "arm"
robot = "builtin:paper-arm"
[[gates]]
name = "reach"
duration = 1.0
[[tasks]]
body = "arm"
kind = "balance"
gate = "reach"
support = [[0, 0], [0.1, 0], [0, 0.1]]
"#;
    let e = run_str(text, &repo()).map(|_| ()).unwrap_err().to_string();
    assert!(e.contains("tasks[0].body") && e.contains("no masses"), "{e}");
}

/// The zero-moment point (cart–table model) on scenarios/reach_while_standing.toml. Measured
/// only (`timing = "as_built"`), its 2 s leave the feet while the centre of mass stays over
/// them, and the report gives the factor that brings the point back; slowed by that factor, the
/// same path puts it on the polygon less the task's margin. (The gated flow keeps its path when every gate is slowed by α
/// and its accelerations scale by 1/α² exactly: what is left is the differences' error on 5 ms
/// samples, a millimetre.) As a rate limit (the default timing) the gesture is slowed only
/// where it must be, ends sooner than uniformly slowed, and keeps the point inside.
#[test]
fn the_zero_moment_point_is_kept_on_the_feet_by_the_timing() {
    let file = repo().join("scenarios/reach_while_standing.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    let dir = file.parent().unwrap();
    let as_built = |duration: f64| {
        let timed = text.replace("duration = 2.0", &format!("duration = {duration}"));
        run_str(&format!("timing = \"as_built\"\n{timed}"), dir).unwrap()
    };
    let fast = as_built(2.0);
    let b = &fast.balance[0];
    assert!(b.com_clearance >= 0.01 && b.zmp_clearance < -0.05 && b.slower_by > 1.5, "{b:?}");
    assert!(fast.annotations.warnings.iter().any(|w| w.kind == "zmp_outside" && w.key == "tasks[3]"));
    let slowed = as_built(2.0 * b.slower_by);
    let s = &slowed.balance[0];
    // On the polygon less the margin (0.01 m), where the timing keeps it.
    assert!((s.zmp_clearance - 0.01).abs() < 1e-3 && (s.slower_by - 1.0).abs() < 1e-2, "{s:?}");
    // Kept by the timing: late, but sooner than slowed throughout, the point inside.
    let kept = run_str(&text, dir).unwrap();
    let timing = kept.outcome.report.timing.clone().unwrap();
    let k = &kept.balance[0];
    assert!(k.zmp_clearance >= 0.01 - 1e-3 && kept.annotations.warnings.is_empty(), "{k:?}");
    assert!(timing.duration_s > 2.0 && timing.duration_s < 2.0 * b.slower_by, "{timing:?}");
    assert_eq!(timing.bound_by.unwrap().kind, pmp_synergy::LimitKind::Balance);
}

/// A posture of balance (`attract`): the same reach with the centre of mass also pulled toward
/// the feet's centroid (paced, so the goal still has the last word) still reaches, with the
/// centre of mass no nearer the edge, and leans less early: the hips go back sooner, so the
/// zero-moment point strays less and the gesture needs less slowing for its balance. Measured
/// (as built, 2 s): slower_by 3.17 with the barrier alone, 1.70 attracted (k = 50 N/m); the least
/// clearance of the centre of mass 1.91 and 2.01 cm.
#[test]
fn a_balance_that_attracts_leans_less() {
    let file = repo().join("scenarios/reach_while_standing.toml");
    let text = format!("timing = \"as_built\"\n{}", std::fs::read_to_string(&file).unwrap());
    let dir = file.parent().unwrap();
    let barrier = run_str(&text, dir).unwrap();
    let attracted = run_str(&text.replace("margin = 0.01\n", "margin = 0.01\nattract = 50.0\n"), dir).unwrap();
    let (b, a) = (&barrier.balance[0], &attracted.balance[0]);
    assert!(attracted.outcome.report.reached, "{:?}", attracted.outcome.report.tasks);
    assert!(a.com_clearance >= b.com_clearance, "{a:?} against {b:?}");
    assert!(a.slower_by < 0.75 * b.slower_by, "{a:?} against {b:?}");
}

/// Effort limits in double support, on scenarios/reach_while_standing.toml (the URDF's efforts):
/// the balance task's feet are the body's stance, and the ground's push is shared between them
/// (`pmp_synergy::Stance`). Shared, every joint keeps its limit, the left ankle's roll (the
/// chain's root joint) far inside. The same polygon given as bare `support` points has no
/// feet to share with: the chain's fixed left sole carries the whole body, and its ankle roll
/// needs more than its limit even standing still (the body's weight, 93 kg, at ~0.1 m sideways
/// of it against a 100 N·m limit), which no slowing can mend.
#[test]
fn standing_on_both_feet_shares_the_push_and_keeps_the_efforts() {
    let file = repo().join("scenarios/reach_while_standing.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    let dir = file.parent().unwrap();
    let effort = |run: &pmp_scenario::ScenarioRun| {
        let body = &run.outcome.report.bodies[0];
        let effort = body.limit_use.iter().find(|u| u.kind == pmp_synergy::LimitKind::Effort).unwrap().clone();
        (body.joint_names.clone(), effort)
    };
    let shared = run_str(&text, dir).unwrap();
    let (names, used) = effort(&shared);
    assert_eq!(names[0], "leg_left_6_joint");
    assert!(used.ratio.iter().all(|r| *r <= 1.0), "{:?}", used.ratio);
    assert!(used.ratio[0] < 0.3, "the root ankle's roll: {}", used.ratio[0]);
    let timing = shared.outcome.report.timing.clone().unwrap();
    assert!(timing.limits_kept, "{timing:?}");
    // The same polygon as points: no stance.
    let polygon = shared.annotations.barriers.iter().find_map(|b| b.balance.clone()).unwrap();
    let points: Vec<String> = polygon.polygon().iter().map(|p| format!("[{}, {}]", p.x, p.y)).collect();
    let bare = text
        .replace(r#"feet = ["leg_left_6_link", "leg_right_6_link"]"#, &format!("support = [{}]", points.join(", ")));
    assert_ne!(bare, text);
    let alone = run_str(&format!("timing = \"as_built\"\n{bare}"), dir).unwrap();
    let (_, used) = effort(&alone);
    assert!(used.ratio[0] > 1.0 && used.stretch[0].is_infinite(), "{:?}", used.ratio);
}
