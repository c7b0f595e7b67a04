//! What a run shows of its surroundings: the obstacles and the measured clearances
//! ([`Surroundings`]), drawn as outlines in the hand-path panel and as a clearance-over-time
//! panel.

use nalgebra::{Vector2, Vector3};
use pmp_collide::{Obstacle, Sphere, World, cover_spheres};
use pmp_field::convex_hull_2d;
use pmp_scenario::BodyClearance;
use pmp_viz::{Color, GREY, PALETTE, Panel, Series, Style};

/// What a scene holds besides its bodies: its obstacles and the clearances measured, for the
/// figure and the recording.
pub struct Surroundings<'a> {
    /// The obstacles.
    pub world: &'a World,
    /// Per body, the clearance at each sample.
    pub clearance: &'a [BodyClearance],
}

/// Points on a circle of `radius` round `c` in the plot plane (for balls and capsule ends).
fn circle(c: (f64, f64), radius: f64) -> impl Iterator<Item = (f64, f64)> {
    (0..32).map(move |k| {
        let a = 2.0 * std::f64::consts::PI * k as f64 / 32.0;
        (c.0 + radius * a.cos(), c.1 + radius * a.sin())
    })
}

/// An obstacle's outline on the plot plane at time `t`: the hull of its covering balls'
/// silhouettes (exact for a ball or a capsule, a box's or a mesh hull's corners, a cylinder's
/// rims; any other shape's bounding box).
fn outline(o: &Obstacle, t: f64, project: &dyn Fn(&Vector3<f64>) -> (f64, f64)) -> Vec<(f64, f64)> {
    let mut spheres: Vec<Sphere> = Vec::new();
    cover_spheres(&**o.shape(), &o.pose_at(t), &mut spheres);
    let mut points = Vec::new();
    for s in &spheres {
        let c = project(&s.center.coords);
        if s.radius > 0.0 {
            points.extend(circle(c, s.radius));
        } else {
            points.push(c);
        }
    }
    // Closed: the first point repeated.
    let mut hull: Vec<(f64, f64)> = convex_hull_2d(points.into_iter().map(|(x, y)| Vector2::new(x, y)).collect())
        .iter()
        .map(|p| (p.x, p.y))
        .collect();
    if let Some(&first) = hull.first() {
        hull.push(first);
    }
    hull
}

/// Adds each obstacle's outline (its silhouette projected on the plot plane, at the start of
/// the gesture) to the path panel, and the path of a moving obstacle's centre, dashed; a moving
/// obstacle also where it was at `closest` (s), the closest approach, in [`CLOSEST`].
/// The plane is mean + u e1 + v e2 (`axes`), `project` maps world points to (u, v), and
/// `bounds` = ((u_min, u_max), (v_min, v_max)) spans the trace of a half-space.
pub fn draw_obstacles(
    panel: &mut Panel,
    world: &World,
    times: &[f64],
    project: &dyn Fn(&Vector3<f64>) -> (f64, f64),
    axes: (&Vector3<f64>, &Vector3<f64>, &Vector3<f64>),
    bounds: ((f64, f64), (f64, f64)),
    closest: Option<f64>,
) {
    let (mean, e1, e2) = axes;
    let t0 = times.first().copied().unwrap_or(0.0);
    let mut moved = false;
    for (i, o) in world.obstacles().iter().enumerate() {
        let label = if i == 0 { "obstacles" } else { "" };
        let pose = o.pose_at(t0);
        if let Some(h) = o.shape().as_halfspace() {
            // The trace of n·x = n·o on the plane mean + u e1 + v e2.
            let n = pose.rotation * Vector3::new(h.normal.x, h.normal.y, h.normal.z);
            let rhs = n.dot(&(pose.translation.vector - mean));
            let (a, b) = (n.dot(e1), n.dot(e2));
            let ((u0, u1), (v0, v1)) = bounds;
            let line: Vec<(f64, f64)> = if b.abs() >= a.abs() && b != 0.0 {
                [u0, u1].iter().map(|&u| (u, (rhs - a * u) / b)).collect()
            } else if a != 0.0 {
                [v0, v1].iter().map(|&v| ((rhs - b * v) / a, v)).collect()
            } else {
                continue; // parallel to the plot plane
            };
            panel.push(Series::line(label, line).color(GREY));
            continue;
        }
        panel.push(Series::line(label, outline(o, t0, project)).color(GREY));
        if o.is_moving() {
            let path: Vec<(f64, f64)> = times.iter().map(|&t| project(&o.pose_at(t).translation.vector)).collect();
            panel.push(Series::dashed("", path).color(GREY).style(Style::Dashed(1)));
            if let Some(t) = closest {
                let label = if moved { String::new() } else { format!("obstacle at t = {t:.2} s") };
                moved = true;
                panel.push(Series::line(&label, outline(o, t, project)).color(CLOSEST));
            }
        }
    }
}

/// The colour of the closest approach, in the clearance panel and on the hand paths.
pub const CLOSEST: Color = Color(230, 120, 0);

/// Where and when one body came closest to something measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Approach<'a> {
    /// The body.
    pub body: &'a str,
    /// When (s).
    pub t: f64,
    /// The clearance then (m; negative: penetration).
    pub distance: f64,
    /// Which of its links, to what: `wrist_1_link to obstacle box`, `right_hand to self
    /// left_hand`, `panda_link7 to body b/panda_link7` (as the run's summary says it).
    pub between: String,
}

/// Each body's closest approach over the gesture, for the bodies that were measured.
pub fn closest_approach(clearance: &[BodyClearance]) -> Vec<Approach<'_>> {
    clearance
        .iter()
        .filter_map(|c| {
            let m = c.min.as_ref()?;
            let between = format!("{} to {} {}", m.link, m.kind, m.other);
            Some(Approach { body: &c.body, t: m.t, distance: m.distance, between })
        })
        .collect()
}

/// Clearance over time per body (the smallest gap between any of its links and anything
/// measured: obstacles, and its own links or other bodies where the scenario watches them),
/// each body's closest approach marked and named, and the zero line (below it, shapes
/// penetrate).
pub fn clearance_panel(times: &[f64], clearance: &[BodyClearance], many_bodies: bool) -> Option<Panel> {
    if clearance.iter().all(|c| c.samples.iter().all(Option::is_none)) {
        return None;
    }
    let mut panel =
        Panel::new("clearance: smallest gap of all links (< 0: penetration)").x_label("t (s)").y_label("clearance (m)");
    for (b, c) in clearance.iter().enumerate() {
        let points: Vec<(f64, f64)> = times.iter().zip(&c.samples).map(|(&t, d)| (t, d.unwrap_or(f64::NAN))).collect();
        let label = if many_bodies { c.body.clone() } else { "smallest gap".into() };
        panel.push(Series::line(&label, points).color(PALETTE[b % PALETTE.len()]));
    }
    for a in closest_approach(clearance) {
        let who = if many_bodies { format!("{}: ", a.body) } else { String::new() };
        let label = format!("{who}{:.3} m at {:.2} s, {}", a.distance, a.t, a.between);
        panel.push(Series::markers(&label, vec![(a.t, a.distance)]).color(CLOSEST));
    }
    let ends = (times.first().copied().unwrap_or(0.0), times.last().copied().unwrap_or(1.0));
    panel.push(Series::dashed("", vec![(ends.0, 0.0), (ends.1, 0.0)]).color(Color(0, 0, 0)).style(Style::Dashed(1)));
    Some(panel)
}
