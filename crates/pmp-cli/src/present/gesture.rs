//! `gesture.png`: a run's figure, drawn from one [`GestureView`]. The hand path in the plane of
//! largest motion (with obstacles, via points and goals), the bodies as stick figures, speeds,
//! distances, pose errors, clearances, gates Γ, joint angles per body and torque norms.

use nalgebra::{Matrix3, Vector3};
use pmp_chain::{Data, Model};
use pmp_field::TaskKind;
use pmp_synergy::{Outcome, RateLimits, Record};
use pmp_viz::{Color, Figure, GREY, Legend, PALETTE, Panel, Series};

use super::scenery::{Surroundings, clearance_panel, draw_obstacles};
use super::series::{GAMMA_CLIP, clipped, speeds_without_deadlines, xy};

/// Instants a gesture figure marks.
#[derive(Clone, Copy)]
pub struct Marks<'a> {
    /// Gate deadlines (where Γ diverges: speeds are left out there).
    pub deadlines: &'a [f64],
    /// When a goal changed (drawn as dashed lines and as markers on the path).
    pub events: &'a [f64],
}

/// What the presenters show of one gesture: [`GestureView::figure`] draws it and, with the
/// feature `rerun`, `present::rrd::stage` records it.
#[derive(Clone, Copy)]
pub struct GestureView<'a> {
    /// The figure's title.
    pub title: &'a str,
    /// The run: its record and its report.
    pub outcome: &'a Outcome,
    /// The bodies' models, in the record's order (any other count: no posture panel).
    pub models: &'a [&'a Model],
    /// The gates' names, in the record's order (a gate without one is called by its number).
    pub gate_names: &'a [String],
    /// Deadlines and goal changes.
    pub marks: Marks<'a>,
    /// Via points per (body, field), drawn on the hand path.
    pub via: &'a [(String, String, Vec<Vector3<f64>>)],
    /// The obstacles and the measured clearances, if the scene has any.
    pub surroundings: Option<&'a Surroundings<'a>>,
    /// Each body's rate limits, in the record's order (empty: none drawn).
    pub limits: &'a [RateLimits],
}

/// The plane of largest motion of a point cloud: its mean and two in-plane unit axes. A world
/// coordinate plane that keeps at least 90 % of the spread is used as is (readable axes, e.g.
/// a writing plane); otherwise the two principal directions.
fn principal_plane(points: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let n = points.len().max(1) as f64;
    let mean = points.iter().sum::<Vector3<f64>>() / n;
    let cov = points.iter().map(|p| (p - mean) * (p - mean).transpose()).sum::<Matrix3<f64>>() / n;
    let total = cov.trace();
    if total > 0.0 {
        // Drop the world axis with the least spread if the other two keep 90 % of it.
        let drop = (0..3).min_by(|&a, &b| cov[(a, a)].total_cmp(&cov[(b, b)])).expect("three axes");
        if cov[(drop, drop)] <= 0.1 * total {
            let keep: Vec<usize> = (0..3).filter(|&k| k != drop).collect();
            // World coordinates, not offsets: the axes read x, y or z.
            return (Vector3::zeros(), Vector3::ith(keep[0], 1.0), Vector3::ith(keep[1], 1.0));
        }
    }
    let eig = cov.symmetric_eigen();
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let axis = |k: usize| {
        let v: Vector3<f64> = eig.eigenvectors.column(order[k]).into();
        // Deterministic sign: the largest component positive.
        let i = v.iamax();
        if v[i] < 0.0 { -v } else { v }
    };
    let (mut e1, mut e2) = (axis(0), axis(1));
    if !(e1.norm() > 0.5 && e2.norm() > 0.5) || eig.eigenvalues[order[0]] <= 0.0 {
        (e1, e2) = (Vector3::x(), Vector3::y());
    }
    (mean, e1, e2)
}

/// An axis label: `x (m)` for a world axis, else the direction.
fn direction_label(e: &Vector3<f64>) -> String {
    match (0..3).find(|&k| e[k] == 1.0) {
        Some(k) => format!("{} (m)", ["x", "y", "z"][k]),
        None => format!("along ({:.2}, {:.2}, {:.2}) (m)", e.x, e.y, e.z),
    }
}

impl GestureView<'_> {
    /// The record's panels: path, postures, speed, distances (with Γ scaled as in the paper),
    /// clearance, pose errors, Γ, joint angles per body, torque norms.
    pub fn figure(&self) -> Figure {
        let GestureView { title, outcome, models, gate_names, marks, via, surroundings: collisions, limits } = *self;
        let (record, deadlines) = (&outcome.record, marks.deadlines);
        let t = record.times();
        // The sample nearest each goal change.
        let event_samples: Vec<usize> = marks
            .events
            .iter()
            .filter_map(|e| (0..t.len()).min_by(|&a, &b| (t[a] - e).abs().total_cmp(&(t[b] - e).abs())))
            .collect();
        let kind = |f: usize| record.samples.first().and_then(|s| s.tasks[f].task).map(|task| task.kind);
        let positions: Vec<usize> = (0..record.fields.len()).filter(|&f| kind(f) == Some(TaskKind::Position)).collect();
        let poses: Vec<usize> = (0..record.fields.len()).filter(|&f| kind(f) == Some(TaskKind::Pose)).collect();
        let label = |f: usize| {
            let info = &record.fields[f];
            if record.bodies.len() > 1 { format!("{} {}", info.body, info.name) } else { info.name.clone() }
        };
        let mut fig = Figure::new(2).title(title);

        // Paths in the plane of largest motion.
        if !positions.is_empty() {
            let mut cloud: Vec<Vector3<f64>> = Vec::new();
            for &f in &positions {
                cloud.extend(record.task_values(f));
                cloud.extend(record.moving_targets(f));
            }
            // The obstacles' centres too, so that the plane shows the path against them.
            let mut plane_cloud = cloud.clone();
            if let Some(c) = collisions {
                let t0 = t.first().copied().unwrap_or(0.0);
                let centres = c.world.obstacles().iter().filter(|o| o.shape().as_halfspace().is_none());
                plane_cloud.extend(centres.map(|o| o.pose_at(t0).translation.vector));
            }
            let (mean, e1, e2) = principal_plane(&plane_cloud);
            let project = |p: &Vector3<f64>| ((p - mean).dot(&e1), (p - mean).dot(&e2));
            let mut panel = Panel::new("hand path (plane of largest motion)")
                .x_label(&direction_label(&e1))
                .y_label(&direction_label(&e2));
            for (i, &f) in positions.iter().enumerate() {
                let c = PALETTE[i % PALETTE.len()];
                let values = record.task_values(f);
                // Legend entries for the markers once (the first task's).
                let once = |text: &'static str| if i == 0 { text } else { "" };
                panel.push(Series::line(&label(f), values.iter().map(project).collect()).color(c));
                panel.push(
                    Series::dashed(once("moving target"), record.moving_targets(f).iter().map(project).collect())
                        .color(c),
                );
                if let Some(p) = values.first() {
                    panel.push(Series::markers(once("start"), vec![project(p)]).color(c));
                }
                if !event_samples.is_empty() {
                    let at: Vec<(f64, f64)> =
                        event_samples.iter().filter_map(|&k| values.get(k)).map(project).collect();
                    panel.push(Series::markers(once("hand at a goal change"), at).color(GREY));
                }
                let points = via.iter().find(|(b, n, _)| *b == record.fields[f].body && *n == record.fields[f].name);
                if let Some((_, _, points)) = points.filter(|(_, _, p)| !p.is_empty()) {
                    let points = points.iter().map(project).collect();
                    panel.push(
                        Series::markers(once("via points"), points).color(GREY).style(pmp_viz::Style::Markers(4)),
                    );
                }
                // A goal that moved (a partner's hand) dashed; goals left by a change, grey crosses.
                let goals: Vec<Vector3<f64>> =
                    record.samples.iter().filter_map(|s| s.tasks[f].task.map(|task| task.goal)).collect();
                let (mut path, mut left) = (vec![goals.first().map(project)], Vec::new());
                for w in goals.windows(2) {
                    let step = (w[1] - w[0]).norm();
                    if step > 1e-3 {
                        left.push(project(&w[0]));
                        path.push(None);
                    } else if step > 1e-12 {
                        path.push(Some(project(&w[1])));
                    }
                }
                let moving: Vec<(f64, f64)> = path.into_iter().flatten().collect();
                if moving.len() > 2 {
                    panel.push(
                        Series::dashed(once("goal (moving)"), moving).color(GREY).style(pmp_viz::Style::Dashed(1)),
                    );
                }
                if !left.is_empty() {
                    panel.push(Series::crosses(once("earlier goals"), left).color(GREY));
                }
                if let Some(task) = outcome.report.task(&record.fields[f].body, &record.fields[f].name) {
                    panel.push(Series::crosses(once("goal"), vec![project(&task.goal)]).color(Color(0, 0, 0)));
                }
            }
            if let Some(c) = collisions.filter(|c| !c.world.obstacles().is_empty()) {
                let (us, vs): (Vec<f64>, Vec<f64>) = cloud.iter().map(project).unzip();
                let span = |x: &[f64]| {
                    let (lo, hi) =
                        x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
                    let pad = 0.25 * (hi - lo).max(0.1);
                    (lo - pad, hi + pad)
                };
                draw_obstacles(&mut panel, c.world, &t, &project, (&mean, &e1, &e2), (span(&us), span(&vs)));
            }
            fig.push(panel.equal_aspect().legend(Legend::UpperRight));
            if let Some(panel) = posture_panel(record, models, &positions, &project, (&e1, &e2)) {
                fig.push(panel);
            }

            let mut speed = Panel::new("hand speed").x_label("t (s)").y_label("|v| (m/s)");
            let mut fastest: f64 = 0.0;
            for &f in &positions {
                let v = speeds_without_deadlines(&t, &record.task_speeds(f), deadlines);
                fastest = fastest.max(v.iter().copied().filter(|x| x.is_finite()).fold(0.0, f64::max));
                speed.push(Series::line(&label(f), xy(&t, &v)));
            }
            push_event_lines(&mut speed, marks.events, fastest);
            fig.push(speed);

            let mut dist =
                Panel::new("distance to the goal (dashed: moving target)").x_label("t (s)").y_label("distance (m)");
            let mut top: f64 = 0.0;
            for (i, &f) in positions.iter().enumerate() {
                let c = PALETTE[i % PALETTE.len()];
                let goal = outcome.report.task(&record.fields[f].body, &record.fields[f].name).map(|r| r.goal);
                let e = record.task_errors(f);
                top = top.max(e.iter().copied().fold(0.0, f64::max));
                dist.push(Series::line(&label(f), xy(&t, &e)).color(c));
                if let Some(g) = goal {
                    let target: Vec<f64> = record.moving_targets(f).iter().map(|p| (g - p).norm()).collect();
                    dist.push(Series::dashed("", xy(&t, &target)).color(c));
                }
            }
            push_scaled_gamma(&mut dist, record, &t, top);
            push_event_lines(&mut dist, marks.events, top);
            fig.push(dist);
        }
        if let Some(panel) = collisions.and_then(|c| clearance_panel(&t, c.clearance, record.bodies.len() > 1)) {
            fig.push(panel);
        }
        if !poses.is_empty() {
            let mut panel = Panel::new("pose error").x_label("t (s)").y_label("angle to the goal (deg)");
            let mut top: f64 = 0.0;
            for &f in &poses {
                let e: Vec<f64> = record.task_errors(f).iter().map(|x| x.to_degrees()).collect();
                top = top.max(e.iter().copied().fold(0.0, f64::max));
                panel.push(Series::line(&label(f), xy(&t, &e)));
            }
            push_scaled_gamma(&mut panel, record, &t, top);
            fig.push(panel);
        }

        let mut gamma =
            Panel::new(&format!("gates Γ (clipped at {GAMMA_CLIP} /s)")).x_label("t (s)").y_label("Γ (1/s)");
        // Every gate of the record is drawn; one the caller did not name is called by its number.
        let gates = record.samples.first().map_or(0, |s| s.gamma.len());
        let many = gates > 6;
        for g in 0..gates {
            let name = gate_names.get(g).cloned().unwrap_or_else(|| format!("gate {}", g + 1));
            let values: Vec<f64> = record.samples.iter().map(|s| s.gamma[g]).collect();
            let series = Series::line(if many { "" } else { &name }, xy(&t, &clipped(&values)));
            gamma.push(if many { series.style(pmp_viz::Style::Line(1)) } else { series });
        }
        fig.push(gamma.y_range(0.0, GAMMA_CLIP * 1.05).legend(Legend::UpperLeft));

        for (b, name) in record.bodies.iter().enumerate() {
            let q = record.joint_angles(b);
            let mut panel = Panel::new(&format!("joint angles: {name}")).x_label("t (s)").y_label("q (deg)");
            let dof = q.first().map_or(0, Vec::len);
            for j in 0..dof {
                let series: Vec<f64> = q.iter().map(|row| row[j].to_degrees()).collect();
                panel.push(Series::line(&format!("q{}", j + 1), xy(&t, &series)));
            }
            fig.push(panel.legend(if dof > 8 { Legend::Hidden } else { Legend::UpperLeft }));
        }

        for (b, name) in record.bodies.iter().enumerate() {
            if let Some(limits) = limits.get(b) {
                rate_panels(&mut fig, record, b, name, limits);
            }
        }

        let mut torque = Panel::new("torque norms |τ| (before gating)").x_label("t (s)").y_label("|τ| (field units)");
        for f in 0..record.fields.len() {
            torque.push(Series::line(&label(f), xy(&t, &record.torque_norms(f))));
        }
        fig.push(torque);
        fig
    }
}

/// Body `b`'s joint speed and acceleration as fractions of its limits, side by side, where it
/// has them: q̇ as recorded, q̈ by central differences of it. A curve above the dashed line at 1
/// broke its limit.
fn rate_panels(fig: &mut Figure, record: &Record, b: usize, name: &str, limits: &RateLimits) {
    let t = record.times();
    let qdot: Vec<&[f64]> = record.samples.iter().map(|s| s.bodies[b].qdot.as_slice()).collect();
    let n = t.len();
    if n < 3 {
        return;
    }
    let qddot = |k: usize, j: usize| {
        let (a, c) = (k.saturating_sub(1), (k + 1).min(n - 1));
        (qdot[c][j] - qdot[a][j]) / (t[c] - t[a])
    };
    let rows: [(Option<&[f64]>, &str, &str); 2] = [
        (limits.velocity.as_deref(), "joint speed / limit", "|q̇| / limit"),
        (limits.acceleration.as_deref(), "joint acceleration / limit", "|q̈| / limit"),
    ];
    for (i, (limit, title, unit)) in rows.into_iter().enumerate() {
        let Some(limit) = limit else { continue };
        let mut panel = Panel::new(&format!("{title}: {name}")).x_label("t (s)").y_label(unit);
        for (j, l) in limit.iter().enumerate().filter(|(_, l)| l.is_finite()) {
            let ratio: Vec<f64> =
                (0..n).map(|k| if i == 0 { qdot[k][j].abs() / l } else { qddot(k, j).abs() / l }).collect();
            panel.push(Series::line(&format!("q{}", j + 1), xy(&t, &ratio)));
        }
        let span = [t[0], t[n - 1]];
        panel.push(Series::dashed("limit", xy(&span, &[1.0, 1.0])).color(GREY));
        fig.push(panel.legend(if limit.len() > 8 { Legend::Hidden } else { Legend::UpperLeft }));
    }
}

/// Instants of the stick figures: evenly spread over the record, both ends included.
const POSTURES: usize = 6;

/// A body drawn as a stick figure: every joint origin joined to its parent's (the base's
/// origin for a joint on the base), and every link out to the joint that carries it (the hand
/// tip beyond the wrist, a tool frame). Zero-length segments are left out.
pub fn skeleton(model: &Model, data: &Data) -> Vec<[Vector3<f64>; 2]> {
    let base = model
        .frames()
        .next()
        .and_then(|name| model.frame_id(name).ok())
        .map_or(Vector3::zeros(), |f| data.frame_position(f).coords);
    let origin = |joint: Option<usize>| joint.map_or(base, |j| data.joint_origin_axis(j).0.coords);
    let mut segments: Vec<[Vector3<f64>; 2]> =
        (0..model.joint_count()).map(|j| [origin(model.joint_parent(j)), origin(Some(j))]).collect();
    for name in model.frames() {
        if let Ok(frame) = model.frame_id(name) {
            segments.push([origin(model.frame_joint(frame)), data.frame_position(frame).coords]);
        }
    }
    segments.retain(|[a, b]| (a - b).norm() > 1e-9);
    segments
}

/// The bodies as stick figures at a few instants, light to dark, in the plane of the hand path
/// (which is drawn behind them), the hands marked. `None` without models.
fn posture_panel(
    record: &Record,
    models: &[&Model],
    positions: &[usize],
    project: &dyn Fn(&Vector3<f64>) -> (f64, f64),
    (e1, e2): (&Vector3<f64>, &Vector3<f64>),
) -> Option<Panel> {
    let n = record.samples.len();
    if models.len() != record.bodies.len() || n == 0 {
        return None;
    }
    let mut panel =
        Panel::new("posture (stick figures, same plane)").x_label(&direction_label(e1)).y_label(&direction_label(e2));
    for &f in positions {
        let path = record.task_values(f).iter().map(project).collect();
        panel.push(Series::line("", path).color(Color(200, 200, 200)).style(pmp_viz::Style::Line(1)));
    }
    let instants: Vec<usize> = (0..POSTURES).map(|k| k * (n - 1) / (POSTURES - 1).max(1)).collect();
    for (k, &sample) in instants.iter().enumerate() {
        let shade = (190.0 * (1.0 - k as f64 / (POSTURES - 1) as f64)) as u8;
        let colour = Color(shade, shade, 255u8.saturating_sub(shade / 3));
        let label = format!("t = {:.2} s", record.samples[sample].t);
        let mut first = true;
        for (b, model) in models.iter().enumerate() {
            let mut data = Data::new(model);
            if data.update(model, &record.samples[sample].bodies[b].q).is_err() {
                continue;
            }
            for [a, c] in skeleton(model, &data) {
                let name = if first { label.as_str() } else { "" };
                first = false;
                panel.push(Series::line(name, vec![project(&a), project(&c)]).color(colour));
            }
        }
        let hands: Vec<(f64, f64)> =
            positions.iter().filter_map(|&f| record.task_values(f).get(sample).map(project)).collect();
        panel.push(Series::markers("", hands).color(colour));
    }
    Some(panel.equal_aspect().legend(Legend::UpperRight))
}

/// Dashed vertical lines from 0 to `top` at the goal changes.
fn push_event_lines(panel: &mut Panel, events: &[f64], top: f64) {
    for (i, &e) in events.iter().enumerate() {
        let label = if i == 0 { "goal changes" } else { "" };
        panel.push(Series::dashed(label, vec![(e, 0.0), (e, top)]).color(GREY).style(pmp_viz::Style::Dashed(1)));
    }
}

/// Overlays every gate's Γ, clipped and scaled to `top` (the paper's Figs. 6–9 do so).
fn push_scaled_gamma(panel: &mut Panel, record: &Record, t: &[f64], top: f64) {
    let gates = record.samples.first().map_or(0, |s| s.gamma.len());
    if gates == 0 || gates > 3 || top <= 0.0 {
        return;
    }
    for g in 0..gates {
        let gamma: Vec<f64> = record.samples.iter().map(|s| s.gamma[g]).collect();
        let values: Vec<f64> = clipped(&gamma).iter().map(|x| x / GAMMA_CLIP * top).collect();
        let label = if g == 0 { "Γ (clipped, scaled)" } else { "" };
        panel.push(Series::dashed(label, xy(t, &values)).color(GREY).style(pmp_viz::Style::Dashed(1)));
    }
}

#[cfg(test)]
mod tests {
    use pmp_chain::{Data, Model, PAPER_L1, PAPER_L2, PAPER_L3};

    use super::skeleton;

    /// The paper arm's stick figure is its three links, shoulder → elbow → wrist → hand tip,
    /// whatever the posture: their lengths are the model's constants and the figure ends at the
    /// hand tip.
    #[test]
    fn the_paper_arms_stick_figure_is_its_links() {
        let arm = Model::paper_arm();
        let tip = arm.frame_id("hand_tip").unwrap();
        let mut data = Data::new(&arm);
        for q in [[0.0; 7], [0.3, -0.4, 0.5, 1.2, -0.7, 0.2, 0.9]] {
            data.update(&arm, &q).unwrap();
            let segments = skeleton(&arm, &data);
            let mut lengths: Vec<f64> = segments.iter().map(|[a, b]| (a - b).norm()).collect();
            lengths.sort_by(f64::total_cmp);
            let mut expected = [PAPER_L1, PAPER_L2, PAPER_L3];
            expected.sort_by(f64::total_cmp);
            assert_eq!(lengths.len(), 3, "{segments:?}");
            for (l, e) in lengths.iter().zip(expected) {
                assert!((l - e).abs() <= 1e-12, "{lengths:?}");
            }
            let hand = data.frame_position(tip).coords;
            assert!(segments.iter().any(|[_, b]| (b - hand).norm() <= 1e-12), "ends at the hand tip");
        }
    }

    /// gesture.png's posture panel for Fig. 6: the hand path behind, then at each of the six
    /// instants the arm's three links and the hand, the first at the start posture.
    #[test]
    fn the_gesture_figure_draws_the_arm_at_six_instants() {
        let arm = Model::paper_arm();
        let outcome = pmp::figures::fig6_reach(pmp::synergy::Integrator::default()).run().unwrap();
        let marks = super::Marks { deadlines: &[1.0], events: &[] };
        let gates = ["Γ".into()];
        let view = super::GestureView {
            title: "fig6",
            outcome: &outcome,
            models: &[&arm],
            gate_names: &gates,
            marks,
            via: &[],
            surroundings: None,
            limits: &[],
        };
        let figure = view.figure();
        let panel = figure.panels().iter().find(|p| p.name().starts_with("posture")).expect("a posture panel");
        // The hand path, then per instant three links and the hand marker.
        assert_eq!(panel.series().len(), 1 + super::POSTURES * (3 + 1));
        // Each instant's three links are drawn as two-point segments, joined end to end.
        for k in 0..super::POSTURES {
            let links = &panel.series()[1 + 4 * k..4 + 4 * k];
            assert!(links.iter().all(|l| l.points().len() == 2), "instant {k}");
        }
        // Without models (or with the wrong number) there is no such panel.
        let bare = super::GestureView { models: &[], ..view }.figure();
        assert!(bare.panels().iter().all(|p| !p.name().starts_with("posture")));
    }
}
