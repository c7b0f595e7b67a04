//! `gesture.png` as a newcomer reads it: the status lines under the title (reached or not, each
//! task's error against its tolerance, red where something failed), axis labels a person can
//! read on a tilted plane, legends placed off the data; and the file `pmp run` writes.

#[allow(dead_code, reason = "each test binary uses a part of the helpers")]
mod common;

// `pmp` is a binary without a library target: the status lines' module uses only the library
// crates, so it is compiled into this test as it is into the binary.
#[path = "../src/present/status.rs"]
mod status;

use std::path::Path;

use common::{pmp, scratch};
use nalgebra::Vector3;
use pmp_field::TaskKind;
use pmp_synergy::{Report, Stats, TaskReport};
use pmp_viz::{Legend, direction_label, legend_corner};

#[test]
fn tilted_axes_are_named_by_the_nearest_world_axis_and_the_tilt() {
    assert_eq!(direction_label([1.0, 0.0, 0.0]), "x (m)");
    assert_eq!(direction_label([-0.0, 0.0, 1.0]), "z (m)");
    assert_eq!(direction_label([0.0, -1.0, 0.0]), "−y (m)");
    // The label of the issue: "along (0.81, -0.00, 0.59) (m)".
    assert_eq!(direction_label([0.81, -0.0, 0.59]), "x tilted 36° toward +z (m)");
    assert_eq!(direction_label([0.59, -0.0, -0.81]), "−z tilted 36° toward +x (m)");
    // Not normalised: the same direction.
    assert_eq!(direction_label([8.1, 0.0, 5.9]), direction_label([0.81, 0.0, 0.59]));
    // A tilt shared by both other axes names both.
    assert_eq!(direction_label([0.3, 0.9, -0.3]), "y tilted 25° toward +x and −z (m)");
    // Under half a degree is the world axis (as printed, to whole degrees).
    assert_eq!(direction_label([1.0, 0.004, 0.0]), "x (m)");
    assert_eq!(direction_label([0.0, 0.0, 0.0]), "distance (m)");
    for d in [[0.81, -0.0, 0.59], [-1e-17, 0.7, -0.7], [0.577, -0.577, 0.577]] {
        let label = direction_label(d);
        assert!(!label.contains("-0") && !label.contains("−0"), "{label}");
    }
}

#[test]
fn a_legend_goes_to_the_first_corner_free_of_data() {
    let plot = (400.0, 300.0);
    let size = (100.0, 60.0);
    assert_eq!(legend_corner(plot, size, 8.0, &[]), Some(Legend::UpperRight));
    // A curve through the upper right: the upper left.
    let rising: Vec<(f64, f64)> = (0..=400).map(|x| (x as f64, 300.0 - 0.75 * x as f64)).collect();
    assert_eq!(legend_corner(plot, size, 8.0, &rising), Some(Legend::UpperLeft));
    // A joint angle that starts high and falls, another level near the top (the old legend at
    // the upper left covered their first 0.15 s): both upper corners are taken, the lower right
    // is free.
    let falling: Vec<(f64, f64)> =
        (0..=400).flat_map(|x| [(x as f64, 10.0 + 0.5 * x as f64), (x as f64, 20.0)]).collect();
    assert_eq!(legend_corner(plot, size, 8.0, &falling), Some(Legend::LowerRight));
    // The same with a curve along the bottom: the lower left, between the two.
    let bottom: Vec<(f64, f64)> = falling.iter().copied().chain((200..=400).map(|x| (x as f64, 280.0))).collect();
    assert_eq!(legend_corner(plot, size, 8.0, &bottom), Some(Legend::LowerLeft));
    // Data everywhere: no corner (the legend goes above the plot).
    let grid: Vec<(f64, f64)> =
        (0..40).flat_map(|i| (0..30).map(move |j| (i as f64 * 10.0, j as f64 * 10.0))).collect();
    assert_eq!(legend_corner(plot, size, 8.0, &grid), None);
    // A box larger than the plot fits nowhere.
    assert_eq!(legend_corner((90.0, 50.0), size, 8.0, &[]), None);
}

fn task(field: &str, kind: TaskKind, error: f64, tolerance: f64) -> TaskReport {
    TaskReport {
        body: "arm".into(),
        field: field.into(),
        kind,
        error,
        tolerance,
        reached: error <= tolerance,
        value: Vector3::zeros(),
        goal: Vector3::zeros(),
        // Judged at the end of `report`'s run.
        at: 1.5,
    }
}

fn report(tasks: Vec<TaskReport>) -> Report {
    Report {
        reached: tasks.iter().all(|t| t.reached),
        within_limits: true,
        final_time: 1.5,
        converged: true,
        tasks,
        bodies: Vec::new(),
        timing: None,
        stats: Stats::default(),
    }
}

#[test]
fn verdict_lines_flip_the_headline_on_penetration_and_put_reasons_under_their_task() {
    use pmp_scenario::{Verdict, Why};
    let why = |kind: &'static str, message: &str| Why { kind, message: message.into() };
    let met = report(vec![task("hand", TaskKind::Position, 2e-12, 1e-3), task("pose", TaskKind::Pose, 0.5, 1e-3)]);
    let verdict = Verdict {
        reached: false,
        tasks: vec![Vec::new(), vec![why("joint_limit", "held"), why("other_goal", "the hand")]],
        gesture: vec![why("penetration", "through the box")],
    };
    let lines = status::verdict_lines(&met, &verdict);
    assert_eq!(
        lines[1..],
        [
            "NOT CLEAN (penetration): through the box",
            "arm/hand: final error 2.00e-12 m, tolerance 0.001 m: reached",
            "arm/pose: final error 28.6 deg, tolerance 0.0573 deg: NOT REACHED",
            "    why (joint_limit): held",
            "    why (other_goal): the hand",
        ]
    );
    // The goals alone were not all met here; with every goal met, the headline still says NO.
    let all_met = report(vec![task("hand", TaskKind::Position, 2e-12, 1e-3)]);
    let through = Verdict { reached: false, tasks: vec![Vec::new()], gesture: verdict.gesture.clone() };
    assert!(status::verdict_lines(&all_met, &through)[0].starts_with("reached: NO (every goal met, but see below)"));
    let clean = Verdict { reached: true, tasks: vec![Vec::new()], gesture: Vec::new() };
    assert_eq!(status::verdict_lines(&all_met, &clean), status::status_lines(&all_met));
}

#[test]
fn status_lines_say_reached_or_not_per_task() {
    let reached = report(vec![
        task("hand", TaskKind::Position, 2.1e-12, 1e-3),
        task("hand_pose", TaskKind::Pose, 0.5f64.to_radians(), 1f64.to_radians()),
    ]);
    assert_eq!(
        status::status_lines(&reached),
        [
            "reached: yes (2 of 2 tasks within tolerance); within joint limits: yes; t = 1.500 s",
            "arm/hand: final error 2.10e-12 m, tolerance 0.001 m: reached",
            "arm/hand_pose: final error 0.5 deg, tolerance 1 deg: reached",
        ]
    );
    let missed = Report {
        within_limits: false,
        ..report(vec![task("hand", TaskKind::Position, 0.0421, 1e-3), task("hand_pose", TaskKind::Pose, 0.0, 1e-3)])
    };
    assert_eq!(
        status::status_lines(&missed),
        [
            "reached: NO (1 of 2 tasks NOT within tolerance); within joint limits: NO; t = 1.500 s",
            "arm/hand: final error 0.0421 m, tolerance 0.001 m: NOT REACHED",
            "arm/hand_pose: final error 0 deg, tolerance 0.0573 deg: reached",
        ]
    );
    assert_eq!(status::status_lines(&report(Vec::new())).len(), 1);
    // A task whose gate closed before the end (a hand-over's meeting) says when it was judged.
    let earlier = report(vec![TaskReport { at: 0.8, ..task("tip", TaskKind::Position, 3e-11, 1e-3) }]);
    assert_eq!(
        status::status_lines(&earlier)[1],
        "arm/tip: error at t = 0.80 s 3.00e-11 m, tolerance 0.001 m: reached"
    );
    assert_eq!(status::number(-0.000123456), "-1.23e-4");
    assert_eq!(status::number(12345.0), "1.23e4");
    assert_eq!(status::number(1.0), "1");
    assert_eq!(status::number(0.1 + 0.2), "0.3");
}

/// The decoded RGB pixels of a PNG and its size.
fn decode(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file)).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels = buf[..info.buffer_size()].chunks(channels).map(|p| [p[0], p[1], p[2]]).collect();
    (info.width, info.height, pixels)
}

/// Red text (antialiased on white): red well above green, green and blue alike. The data's red
/// (214, 39, 40) is never in the status band.
fn reddish(p: &[u8; 3]) -> bool {
    p[0] as i32 - p[1] as i32 > 60 && (p[1] as i32 - p[2] as i32).abs() <= 12
}

/// `pmp run` on Fig. 6 (reached) and on the same reach to a goal 3 m away (not reached): each
/// gesture.png is two panels wide, with a title, two status lines (headline and the one task;
/// then why it was missed) and whole rows of panels under them; the status lines are red only
/// when the goal is missed.
#[test]
fn gesture_png_prints_the_status_in_red_when_not_reached() {
    const TITLE: u32 = 40;
    const NOTES: u32 = 2 * 20 + 8;
    let scenarios = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let fig6 = std::fs::read_to_string(scenarios.join("fig6.toml")).unwrap();
    let (start, end) = (fig6.find("goal_offset").unwrap(), fig6.find("# m\ngate").unwrap());
    let far = format!("{}goal_offset = [3.0, 0.0, 0.0]   {}", &fig6[..start], &fig6[end..]);
    for (name, text, reached) in [("reached", fig6.clone(), true), ("missed", far, false)] {
        let dir = scratch(&format!("pictures-{name}"));
        let scenario = dir.join("scenario.toml");
        std::fs::write(&scenario, &text).unwrap();
        let out = dir.join("out");
        let o = pmp(&["run", scenario.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        let report = std::fs::read_to_string(out.join("report.json")).unwrap();
        assert_eq!(report.contains("\"reached\": true"), reached, "{name}: {report}");
        let (w, h, pixels) = decode(&out.join("gesture.png"));
        assert_eq!(w, 2 * 560, "{name}");
        // Whole rows of panels under the notes: two status lines when reached, and at least one
        // more (why the goal was missed) when not.
        let notes = (h - TITLE) % 400;
        assert!(h > TITLE + NOTES + 3 * 400, "{name}: height {h}");
        if reached {
            assert_eq!(notes, NOTES, "{name}: height {h}");
        } else {
            assert!(notes >= NOTES + 20, "{name}: height {h}, notes {notes}");
        }
        let band = &pixels[(TITLE * w) as usize..((TITLE + NOTES) * w) as usize];
        let text = band.iter().filter(|p| **p != [255, 255, 255]).count();
        let red = band.iter().filter(|p| reddish(p)).count();
        assert!(text > 500, "{name}: the status lines are drawn ({text} pixels)");
        if reached {
            assert_eq!(red, 0, "{name}: nothing failed, nothing red");
        } else {
            assert!(red > 200, "{name}: NOT REACHED in red ({red} pixels)");
        }
    }
}
