//! `gesture.png`: a run's figure, drawn from one [`GestureView`]. Under the title, the status
//! lines (reached or not, each task's final error); then the hand path in the plane of largest
//! motion and seen across it (with obstacles, via points, goals and the closest approach), the
//! bodies as stick figures among the obstacles, clearances, speeds, distances, pose errors,
//! gates Γ, joint angles per body (by the joints' names), rates, the balance seen from above
//! for a body with a balance task, and torque norms.

use nalgebra::{Matrix3, Vector3};
use pmp_chain::{Data, Model};
use pmp_field::TaskKind;
use pmp_synergy::{Outcome, RateLimits, Record};
use pmp_viz::{Color, Figure, GREY, PALETTE, Panel, Series, direction_label};

use super::balance::balance_panel;
use super::scenery::{CLOSEST, Surroundings, clearance_panel, closest_approach, draw_obstacles};
use super::series::{GAMMA_CLIP, clipped, speeds_without_deadlines, xy};

/// Instants a gesture figure marks.
#[derive(Clone, Copy)]
pub struct Marks<'a> {
    /// Gate deadlines (where Γ diverges: speeds are left out there).
    pub deadlines: &'a [f64],
    /// When a goal changed (drawn as dashed lines and as markers on the path).
    pub events: &'a [f64],
    /// When a tool changed hands (drawn as dashed lines of their own colour).
    pub handovers: &'a [f64],
}

/// What the presenters show of one gesture: [`GestureView::figure`] draws it and, with the
/// feature `rerun`, `present::rrd::stage` records it.
#[derive(Clone, Copy)]
pub struct GestureView<'a> {
    /// The figure's title.
    pub title: &'a str,
    /// Lines printed under the title as given, any number (e.g. [`verdict_lines`](super::status::verdict_lines)); a line
    /// with the word `NO` or `NOT` in it is printed in red.
    pub status: &'a [String],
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

/// The colour of a status line: red when it says something failed (a word `NO` or `NOT`).
pub fn status_color(line: &str) -> Color {
    let failed = line.split(|c: char| !c.is_alphanumeric()).any(|w| w == "NO" || w == "NOT");
    if failed { Color(200, 0, 0) } else { Color(30, 30, 30) }
}

/// A plane to draw 3-D points on: `origin + u e1 + v e2`, the origin the foot of the world
/// origin on it, so that u and v are world coordinates along e1 and e2 (not offsets).
#[derive(Clone, Copy, Debug)]
struct Plane {
    origin: Vector3<f64>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
}

impl Plane {
    /// The plane through `point` spanned by the unit vectors `e1` and `e2`.
    fn through(point: Vector3<f64>, e1: Vector3<f64>, e2: Vector3<f64>) -> Self {
        Self { origin: point - point.dot(&e1) * e1 - point.dot(&e2) * e2, e1, e2 }
    }

    fn project(&self, p: &Vector3<f64>) -> (f64, f64) {
        ((p - self.origin).dot(&self.e1), (p - self.origin).dot(&self.e2))
    }

    /// The plane seen edge-on: the one across it through the same centre, spanned by its
    /// normal and the one of its axes nearer the world's vertical (z up, as a side view),
    /// or by its first axis and the normal when the normal is the nearer (a plane seen from
    /// above is then seen from its side).
    fn across(&self, centre: Vector3<f64>) -> Self {
        let mut n = self.e1.cross(&self.e2).normalize();
        // Deterministic sign: the largest component positive.
        if n[n.iamax()] < 0.0 {
            n = -n;
        }
        let (a, b) = if n.z.abs() >= self.e1.z.abs().max(self.e2.z.abs()) {
            (self.e1, n)
        } else if self.e1.z.abs() >= self.e2.z.abs() {
            (n, self.e1)
        } else {
            (n, self.e2)
        };
        Self::through(centre, a, b)
    }

    fn labels(&self) -> (String, String) {
        (direction_label(self.e1.into()), direction_label(self.e2.into()))
    }
}

/// The plane of largest motion of a point cloud, and the cloud's mean. A world coordinate
/// plane that keeps at least 90 % of the spread is used as is (readable axes, e.g. a writing
/// plane); otherwise the two principal directions.
fn principal_plane(points: &[Vector3<f64>]) -> (Plane, Vector3<f64>) {
    let n = points.len().max(1) as f64;
    let mean = points.iter().sum::<Vector3<f64>>() / n;
    let cov = points.iter().map(|p| (p - mean) * (p - mean).transpose()).sum::<Matrix3<f64>>() / n;
    let total = cov.trace();
    if total > 0.0 {
        // Drop the world axis with the least spread if the other two keep 90 % of it.
        let drop = (0..3).min_by(|&a, &b| cov[(a, a)].total_cmp(&cov[(b, b)])).expect("three axes");
        if cov[(drop, drop)] <= 0.1 * total {
            let keep: Vec<usize> = (0..3).filter(|&k| k != drop).collect();
            return (Plane::through(mean, Vector3::ith(keep[0], 1.0), Vector3::ith(keep[1], 1.0)), mean);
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
    (Plane::through(mean, e1, e2), mean)
}

/// The names of body `b`'s joints in the record's order: its model's variables, else the
/// report's, else q1, q2, …
fn joint_names(view: &GestureView, b: usize, dof: usize) -> Vec<String> {
    let from_model = view
        .models
        .get(b)
        .filter(|_| view.models.len() == view.outcome.record.bodies.len())
        .map(|m| m.variables().iter().map(|v| v.name.clone()).collect::<Vec<_>>());
    let from_report = view.outcome.report.bodies.get(b).map(|r| r.joint_names.clone());
    from_model
        .into_iter()
        .chain(from_report)
        .find(|names| names.len() == dof)
        .unwrap_or_else(|| (1..=dof).map(|j| format!("q{j}")).collect())
}

/// The joints drawn in one panel: as many as the palette has colours, so that the legend
/// tells every curve apart.
const JOINTS_PER_PANEL: usize = PALETTE.len();

/// A body's `dof` joints split into panels of at most [`JOINTS_PER_PANEL`], as even as can be
/// (17 joints: 9 and 8).
fn joint_groups(dof: usize) -> Vec<std::ops::Range<usize>> {
    let panels = dof.div_ceil(JOINTS_PER_PANEL).max(1);
    (0..panels).map(|k| k * dof / panels..(k + 1) * dof / panels).collect()
}

/// A joint panel's title: `what: body`, and which joints when the body has more panels.
fn joint_title(what: &str, body: &str, group: &std::ops::Range<usize>, dof: usize) -> String {
    if group.len() == dof {
        format!("{what}: {body}")
    } else {
        format!("{what}: {body}, joints {}–{} of {dof}", group.start + 1, group.end)
    }
}

impl GestureView<'_> {
    /// The record's panels: path in its plane and across it, postures, clearance, speed,
    /// distances (with Γ scaled as in the paper), pose errors, Γ, joint angles per body, rates,
    /// torque norms; the status lines under the title.
    pub fn figure(&self) -> Figure {
        let GestureView { title, status, outcome, gate_names, marks, surroundings: collisions, limits, .. } = *self;
        let (record, deadlines) = (&outcome.record, marks.deadlines);
        let t = record.times();
        let kind = |f: usize| record.samples.first().and_then(|s| s.tasks[f].task).map(|task| task.kind);
        let positions: Vec<usize> = (0..record.fields.len()).filter(|&f| kind(f) == Some(TaskKind::Position)).collect();
        let poses: Vec<usize> = (0..record.fields.len()).filter(|&f| kind(f) == Some(TaskKind::Pose)).collect();
        let label = |f: usize| {
            let info = &record.fields[f];
            if record.bodies.len() > 1 { format!("{} {}", info.body, info.name) } else { info.name.clone() }
        };
        let mut fig = Figure::new(2).title(title);
        for line in status {
            fig.push_note(line, status_color(line));
        }

        // Paths in the plane of largest motion, and across it.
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
            let (plane, mean) = principal_plane(&plane_cloud);
            let side = plane.across(mean);
            let with_obstacles = collisions.is_some_and(|c| !c.world.obstacles().is_empty());
            fig.push(self.path_panel("hand path (plane of largest motion)", &plane, &positions, &cloud));
            // A projection can show the hand crossing an obstacle it passes in front of: the view
            // across the plane shows the depth, wherever there are obstacles or the path leaves
            // the plane by more than a centimetre (a flat path would be a line there).
            let normal = plane.e1.cross(&plane.e2);
            let depth = cloud.iter().map(|p| (p - mean).dot(&normal).abs()).fold(0.0, f64::max);
            if with_obstacles || depth > 0.01 {
                // The same markers as beside it: no second legend.
                let across = self.path_panel("the same path, seen across that plane", &side, &positions, &cloud);
                fig.push(across.legend(pmp_viz::Legend::Hidden));
            }
            if let Some(panel) = posture_panel(self, &positions, &plane, with_obstacles.then_some(&cloud)) {
                fig.push(panel);
            }
            if let Some(panel) = collisions.and_then(|c| clearance_panel(&t, c.clearance, record.bodies.len() > 1)) {
                fig.push(panel);
            }

            let mut speed = Panel::new("hand speed").x_label("t (s)").y_label("|v| (m/s)");
            let mut fastest: f64 = 0.0;
            for &f in &positions {
                let v = speeds_without_deadlines(&t, &record.task_speeds(f), deadlines);
                fastest = fastest.max(v.iter().copied().filter(|x| x.is_finite()).fold(0.0, f64::max));
                speed.push(Series::line(&label(f), xy(&t, &v)));
            }
            push_event_lines(&mut speed, marks.events, fastest, "goal changes", GREY);
            push_event_lines(&mut speed, marks.handovers, fastest, "hand-overs", HANDOVER);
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
            push_event_lines(&mut dist, marks.events, top, "goal changes", GREY);
            push_event_lines(&mut dist, marks.handovers, top, "hand-overs", HANDOVER);
            fig.push(dist);
        } else if let Some(panel) = collisions.and_then(|c| clearance_panel(&t, c.clearance, record.bodies.len() > 1)) {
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
        fig.push(gamma.y_range(0.0, GAMMA_CLIP * 1.05));

        for (b, name) in record.bodies.iter().enumerate() {
            let q = record.joint_angles(b);
            let dof = q.first().map_or(0, Vec::len);
            let names = joint_names(self, b, dof);
            for group in joint_groups(dof) {
                let title = joint_title("joint angles", name, &group, dof);
                let mut panel = Panel::new(&title).x_label("t (s)").y_label("q (deg)");
                for j in group {
                    let series: Vec<f64> = q.iter().map(|row| row[j].to_degrees()).collect();
                    panel.push(Series::line(&names[j], xy(&t, &series)));
                }
                fig.push(panel);
            }
        }

        for (b, name) in record.bodies.iter().enumerate() {
            if let Some(limits) = limits.get(b) {
                let dof = record.samples.first().map_or(0, |s| s.bodies[b].q.len());
                rate_panels(&mut fig, record, b, name, limits, &joint_names(self, b, dof));
            }
            let support = limits.get(b).and_then(|l| l.support.as_ref());
            if let (Some(support), Some(model)) = (support, self.models.get(b))
                && let Some(panel) = balance_panel(record, b, name, model, support)
            {
                fig.push(panel);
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
fn rate_panels(fig: &mut Figure, record: &Record, b: usize, name: &str, limits: &RateLimits, joints: &[String]) {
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
    let dof = qdot.first().map_or(0, |q| q.len());
    for group in joint_groups(dof) {
        // Speed and acceleration side by side, on a row of their own.
        if rows.iter().all(|(limit, _, _)| limit.is_some()) {
            fig.new_row();
        }
        for (i, (limit, title, unit)) in rows.iter().enumerate() {
            let Some(limit) = limit else { continue };
            let mut panel = Panel::new(&joint_title(title, name, &group, dof)).x_label("t (s)").y_label(unit);
            for j in group.clone() {
                let Some(l) = limit.get(j).filter(|l| l.is_finite()) else { continue };
                let ratio: Vec<f64> =
                    (0..n).map(|k| if i == 0 { qdot[k][j].abs() / l } else { qddot(k, j).abs() / l }).collect();
                let joint = joints.get(j).map_or_else(|| format!("q{}", j + 1), Clone::clone);
                // The colour of the joint's angle curve: its place in the group.
                let c = PALETTE[(j - group.start) % PALETTE.len()];
                panel.push(Series::line(&joint, xy(&t, &ratio)).color(c));
            }
            let span = [t[0], t[n - 1]];
            panel.push(Series::dashed("limit", xy(&span, &[1.0, 1.0])).color(GREY));
            fig.push(panel);
        }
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
/// (which is drawn behind them), among the obstacles (`cloud`: the points their half-spaces'
/// traces must span, `None` without obstacles), the hands marked. `None` without models.
fn posture_panel(
    view: &GestureView,
    positions: &[usize],
    plane: &Plane,
    cloud: Option<&[Vector3<f64>]>,
) -> Option<Panel> {
    let (record, models) = (&view.outcome.record, view.models);
    let n = record.samples.len();
    if models.len() != record.bodies.len() || n == 0 {
        return None;
    }
    let project = |p: &Vector3<f64>| plane.project(p);
    let (x, y) = plane.labels();
    let mut panel = Panel::new("posture (stick figures, same plane)").x_label(&x).y_label(&y);
    for &f in positions {
        let path = record.task_values(f).iter().map(project).collect();
        panel.push(Series::line("", path).color(Color(200, 200, 200)).style(pmp_viz::Style::Line(1)));
    }
    let instants: Vec<usize> = (0..POSTURES).map(|k| k * (n - 1) / (POSTURES - 1).max(1)).collect();
    // And at the closest approach (the link that came closest is on the figure, not
    // necessarily the hand), in its colour: of the body that came nearest.
    let t = record.times();
    let closest = view
        .surroundings
        .and_then(|c| closest_approach(c.clearance).into_iter().min_by(|a, b| a.distance.total_cmp(&b.distance)))
        .and_then(|a| (0..n).min_by(|&i, &j| (t[i] - a.t).abs().total_cmp(&(t[j] - a.t).abs())));
    let shaded = instants.iter().enumerate().map(|(k, &sample)| {
        let shade = (190.0 * (1.0 - k as f64 / (POSTURES - 1) as f64)) as u8;
        (sample, Color(shade, shade, 255u8.saturating_sub(shade / 3)), format!("t = {:.2} s", t[sample]))
    });
    let nearest = closest.map(|sample| (sample, CLOSEST, format!("closest approach, t = {:.2} s", t[sample])));
    for (sample, colour, label) in shaded.chain(nearest) {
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
    if let (Some(c), Some(cloud)) = (view.surroundings, cloud) {
        let at = closest.map(|k| t[k]);
        draw_obstacles(&mut panel, c.world, &t, &project, plane_axes(plane), spans(cloud, plane), at);
    }
    Some(panel.equal_aspect())
}

/// The plane as `draw_obstacles` takes it: a point on it and its two axes.
fn plane_axes(plane: &Plane) -> (&Vector3<f64>, &Vector3<f64>, &Vector3<f64>) {
    (&plane.origin, &plane.e1, &plane.e2)
}

/// The span of `cloud` on the plane's two axes, padded by a quarter of it (at least 2.5 cm):
/// how far the trace of a half-space (a floor, a wall) is drawn.
fn spans(cloud: &[Vector3<f64>], plane: &Plane) -> ((f64, f64), (f64, f64)) {
    let (us, vs): (Vec<f64>, Vec<f64>) = cloud.iter().map(|p| plane.project(p)).unzip();
    let span = |x: &[f64]| {
        let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
        let pad = 0.25 * (hi - lo).max(0.1);
        (lo - pad, hi + pad)
    };
    (span(&us), span(&vs))
}

impl GestureView<'_> {
    /// The hand paths of the position tasks `positions` on `plane`: each with its moving
    /// target, start, the hand at goal changes, via points, goals, the obstacles and the hand
    /// at each body's closest approach. `cloud` (paths and targets) spans the half-spaces.
    fn path_panel(&self, title: &str, plane: &Plane, positions: &[usize], cloud: &[Vector3<f64>]) -> Panel {
        let (record, outcome) = (&self.outcome.record, self.outcome);
        let t = record.times();
        let project = |p: &Vector3<f64>| plane.project(p);
        // The sample nearest each goal change.
        let nearest = |e: f64| (0..t.len()).min_by(|&a, &b| (t[a] - e).abs().total_cmp(&(t[b] - e).abs()));
        let event_samples: Vec<usize> = self.marks.events.iter().filter_map(|&e| nearest(e)).collect();
        let label = |f: usize| {
            let info = &record.fields[f];
            if record.bodies.len() > 1 { format!("{} {}", info.body, info.name) } else { info.name.clone() }
        };
        let (x, y) = plane.labels();
        let mut panel = Panel::new(title).x_label(&x).y_label(&y);
        if let Some(c) = self.surroundings.filter(|c| !c.world.obstacles().is_empty()) {
            let at = closest_approach(c.clearance).into_iter().min_by(|a, b| a.distance.total_cmp(&b.distance));
            draw_obstacles(&mut panel, c.world, &t, &project, plane_axes(plane), spans(cloud, plane), at.map(|a| a.t));
        }
        for (i, &f) in positions.iter().enumerate() {
            let c = PALETTE[i % PALETTE.len()];
            let values = record.task_values(f);
            // Legend entries for the markers once (the first task's).
            let once = |text: &'static str| if i == 0 { text } else { "" };
            panel.push(Series::line(&label(f), values.iter().map(project).collect()).color(c));
            panel.push(
                Series::dashed(once("moving target"), record.moving_targets(f).iter().map(project).collect()).color(c),
            );
            if let Some(p) = values.first() {
                panel.push(Series::markers(once("start"), vec![project(p)]).color(c));
            }
            if !event_samples.is_empty() {
                let at: Vec<(f64, f64)> = event_samples.iter().filter_map(|&k| values.get(k)).map(project).collect();
                panel.push(Series::markers(once("hand at a goal change"), at).color(GREY));
            }
            let points = self.via.iter().find(|(b, n, _)| *b == record.fields[f].body && *n == record.fields[f].name);
            if let Some((_, _, points)) = points.filter(|(_, _, p)| !p.is_empty()) {
                let points = points.iter().map(project).collect();
                panel.push(Series::markers(once("via points"), points).color(GREY).style(pmp_viz::Style::Markers(4)));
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
                panel.push(Series::dashed(once("goal (moving)"), moving).color(GREY).style(pmp_viz::Style::Dashed(1)));
            }
            if !left.is_empty() {
                panel.push(Series::crosses(once("earlier goals"), left).color(GREY));
            }
            if let Some(task) = outcome.report.task(&record.fields[f].body, &record.fields[f].name) {
                panel.push(Series::crosses(once("goal"), vec![project(&task.goal)]).color(Color(0, 0, 0)));
            }
        }
        // Where each body came closest (its clearance panel says to what): its hands then.
        if let Some(c) = self.surroundings {
            let mut first = true;
            for closest in closest_approach(c.clearance) {
                let Some(k) = nearest(closest.t) else { continue };
                let hands: Vec<(f64, f64)> = positions
                    .iter()
                    .filter(|&&f| record.fields[f].body == closest.body)
                    .filter_map(|&f| record.task_values(f).get(k).map(project))
                    .collect();
                let text = format!("closest approach (t = {:.2} s)", closest.t);
                let name = if first && !hands.is_empty() { text.as_str() } else { "" };
                first &= hands.is_empty();
                panel.push(Series::markers(name, hands).color(CLOSEST).style(pmp_viz::Style::Markers(4)));
            }
        }
        panel.equal_aspect()
    }
}

/// The colour of the hand-overs' lines (the goal changes' are grey).
const HANDOVER: Color = Color(148, 103, 189);

/// Dashed vertical lines from 0 to `top` at `events` (goal changes, hand-overs), the first
/// labelled.
fn push_event_lines(panel: &mut Panel, events: &[f64], top: f64, label: &str, color: Color) {
    for (i, &e) in events.iter().enumerate() {
        let label = if i == 0 { label } else { "" };
        panel.push(Series::dashed(label, vec![(e, 0.0), (e, top)]).color(color).style(pmp_viz::Style::Dashed(1)));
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
    use nalgebra::Vector3;
    use pmp_chain::{Data, Model, PAPER_L1, PAPER_L2, PAPER_L3};
    use pmp_viz::Color;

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

    /// Fig. 6's gesture figure: the paper arm (`models`), its gate closing at 1 s, no status
    /// lines, goal changes, via points, obstacles or limits.
    fn fig6_view<'a>(outcome: &'a pmp::synergy::Outcome, models: &'a [&'a Model]) -> super::GestureView<'a> {
        super::GestureView {
            title: "fig6",
            status: &[],
            outcome,
            models,
            gate_names: &[],
            marks: super::Marks { deadlines: &[1.0], events: &[], handovers: &[] },
            via: &[],
            surroundings: None,
            limits: &[],
        }
    }

    /// gesture.png's posture panel for Fig. 6: the hand path behind, then at each of the six
    /// instants the arm's three links and the hand, the first at the start posture.
    #[test]
    fn the_gesture_figure_draws_the_arm_at_six_instants() {
        let arm = Model::paper_arm();
        let outcome = pmp::figures::fig6_reach(pmp::synergy::Integrator::default()).run().unwrap();
        let (models, gates) = ([&arm], ["Γ".into()]);
        let view = super::GestureView { gate_names: &gates, ..fig6_view(&outcome, &models) };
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

    /// Goal changes and hand-overs are vertical lines in the speed and distance panels, each
    /// kind labelled once.
    #[test]
    fn goal_changes_and_hand_overs_are_marked_in_time() {
        let arm = Model::paper_arm();
        let outcome = pmp::figures::fig6_reach(pmp::synergy::Integrator::default()).run().unwrap();
        let models = [&arm];
        let marks = super::Marks { deadlines: &[1.0], events: &[0.3], handovers: &[0.5, 0.7] };
        let view = super::GestureView { marks, ..fig6_view(&outcome, &models) };
        let figure = view.figure();
        for name in ["hand speed", "distance to the goal (dashed: moving target)"] {
            let panel = figure.panels().iter().find(|p| p.name() == name).expect(name);
            // The second hand-over's line is kept out of the legend.
            let at =
                |label: Option<&str>, t: f64| panel.series().iter().any(|s| s.label() == label && s.points()[0].0 == t);
            assert!(at(Some("goal changes"), 0.3) && at(Some("hand-overs"), 0.5) && at(None, 0.7), "{name}");
        }
    }

    /// The joint panels' legends are the URDF's joint names, in the record's order: from the
    /// model, and from the report when the view has no models; the status lines are the notes,
    /// red where they say NO or NOT.
    #[test]
    fn the_legends_name_the_joints_and_the_notes_are_the_status() {
        let arm = Model::paper_arm();
        let outcome = pmp::figures::fig6_reach(pmp::synergy::Integrator::default()).run().unwrap();
        let names: Vec<String> = arm.variables().iter().map(|v| v.name.clone()).collect();
        assert!(names.iter().all(|n| !n.starts_with('q')), "{names:?}");
        let status = crate::present::status::status_lines(&outcome.report);
        let models = [&arm];
        let view = super::GestureView { status: &status, ..fig6_view(&outcome, &models) };
        let labels = |view: &super::GestureView| -> Vec<String> {
            let figure = view.figure();
            let panel = figure.panels().iter().find(|p| p.name() == "joint angles: right").expect("a joint panel");
            panel.series().iter().filter_map(|s| s.label().map(str::to_owned)).collect()
        };
        assert_eq!(labels(&view), names);
        assert_eq!(labels(&super::GestureView { models: &[], ..view }), names, "the report's names");
        assert_eq!(super::status_color(&status[0]), Color(30, 30, 30), "{status:?}");
        assert_eq!(super::status_color("reached: NO (1 of 1 task NOT within tolerance)"), Color(200, 0, 0));
        assert_eq!(super::status_color("right/hand: ...: NOT REACHED"), Color(200, 0, 0));
        assert_eq!(super::status_color("NOTE: NOW"), Color(30, 30, 30), "whole words only");
    }

    /// The hand path is also drawn across its plane when it leaves the plane; the view across
    /// a world plane keeps z up, and the axes are world axes.
    #[test]
    fn the_path_is_also_seen_across_its_plane() {
        let xy = super::Plane::through(Vector3::new(0.3, 0.2, 0.5), Vector3::x(), Vector3::y());
        // The foot of the world origin: (u, v) are world coordinates.
        assert_eq!(xy.project(&Vector3::new(0.4, -0.1, 7.0)), (0.4, -0.1));
        let side = xy.across(Vector3::new(0.3, 0.2, 0.5));
        assert_eq!((side.e1, side.e2), (Vector3::x(), Vector3::z()));
        let yz = super::Plane::through(Vector3::zeros(), Vector3::y(), Vector3::z());
        let side = yz.across(Vector3::new(0.5, 0.0, 0.0));
        assert_eq!((side.e1, side.e2), (Vector3::x(), Vector3::z()));
        assert_eq!(side.labels(), ("x (m)".to_owned(), "z (m)".to_owned()));
        // Fig. 6's reach leaves every plane: two path panels, then the postures.
        let arm = Model::paper_arm();
        let outcome = pmp::figures::fig6_reach(pmp::synergy::Integrator::default()).run().unwrap();
        let models = [&arm];
        let view = fig6_view(&outcome, &models);
        let figure = view.figure();
        let names: Vec<&str> = figure.panels().iter().map(|p| p.name()).take(3).collect();
        assert_eq!(
            names,
            [
                "hand path (plane of largest motion)",
                "the same path, seen across that plane",
                "posture (stick figures, same plane)"
            ]
        );
    }

    /// A body with more joints than colours gets more joint panels, as even as can be.
    #[test]
    fn many_joints_are_split_into_panels() {
        // Up to ten: one panel of them all.
        for dof in [0, 7, 10] {
            assert_eq!(super::joint_groups(dof), std::iter::once(0..dof).collect::<Vec<_>>());
        }
        assert_eq!(super::joint_groups(17), [0..8, 8..17]);
        assert_eq!(super::joint_groups(25), [0..8, 8..16, 16..25]);
        assert_eq!(
            super::joint_title("joint angles", "humanoid", &(8..17), 17),
            "joint angles: humanoid, joints 9–17 of 17"
        );
        assert_eq!(super::joint_title("joint angles", "arm", &(0..6), 6), "joint angles: arm");
    }
}
