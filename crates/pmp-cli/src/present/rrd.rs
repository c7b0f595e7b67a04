//! `DIR/gesture.rrd` (cargo feature `rerun`): a [rerun](https://rerun.io) recording of a
//! [`GestureView`], on the timeline `t` (seconds since the gesture's start).
//!
//! Entities (`<body>`, `<field>` and `<gate>` are the scenario's names):
//! - `world/<body>/skeleton`: per sample, line strips through the origins of the body's link
//!   frames (one strip per branch of the tree), and `world/<body>/links` the origins as points;
//! - for each position task: `world/<body>/<field>/path` (the whole hand path, static),
//!   `…/target_path` (the moving target's whole path, static), `…/goal` (static point) and,
//!   per sample, `…/hand` and `…/target` (points);
//! - `world/obstacles/<name>`: each obstacle's surface (a triangle mesh; a half-space as a
//!   2 m patch of its boundary), static for a fixed obstacle and per sample for a moving one;
//! - time series: `plots/speed/<body>/<field>` (|ẋ|, m/s for positions; the samples at
//!   interior gate deadlines, where the record holds q̇ = 0, are left out as in gesture.png),
//!   `plots/distance/<body>/<field>` (m), `plots/pose_error/<body>/<field>` (deg),
//!   `plots/error/<body>/<field>` (other tasks),
//!   `plots/gamma/<gate>` (Γ, 1/s, clipped at [`GAMMA_CLIP`](super::series::GAMMA_CLIP)
//!   as in gesture.png) and
//!   `plots/torque/<body>/<field>` (|τ| before gating), and `plots/clearance/<body>` (m, when
//!   the scenario measures clearance).

use std::path::Path;

use nalgebra::Vector3;
use pmp_chain::{Data, FrameId, Model, Pose};
use pmp_field::TaskKind;
use pmp_viz::{Color, GREY, PALETTE};
use rerun::{EntityPath, EntityPathPart, LineStrip3D, LineStrips3D, Mesh3D, Points3D, RecordingStream, Scalars};

use super::gesture::GestureView;
use super::series::{clipped, speeds_without_deadlines};
use crate::CliError;

/// The application id shown by the viewer.
pub const APP_ID: &str = "pmp";

/// Stages the recording of `view` for `path` in `batch` (its title and via points are not
/// recorded): rerun writes a temporary `….rrd` beside it, renamed when the batch commits.
pub fn stage(batch: &mut pmp_io::Batch, path: &Path, view: &GestureView) -> Result<(), CliError> {
    batch.write_with(path, |temporary| write(temporary, path, view))
}

/// Writes the recording to `temporary`; errors name `path`, the file the user asked for.
fn write(temporary: &Path, path: &Path, view: &GestureView) -> Result<(), CliError> {
    let fail = |e: &dyn std::fmt::Display| CliError::Message(format!("cannot write `{}`: {e}", path.display()));
    // `enabled(true)`: the `RERUN=off` environment variable must not silently skip the file.
    let rec = rerun::RecordingStreamBuilder::new(APP_ID).enabled(true).save(temporary).map_err(|e| fail(&e))?;
    log_gesture(&rec, view).map_err(|e| match e {
        LogError::Rerun(e) => fail(&e),
        LogError::Cli(e) => e,
    })?;
    rec.flush_blocking().map_err(|e| fail(&e))?;
    // Dropping the last handle closes the file (and writes its footer).
    drop(rec);
    Ok(())
}

enum LogError {
    Rerun(rerun::RecordingStreamError),
    Cli(CliError),
}

impl From<rerun::RecordingStreamError> for LogError {
    fn from(e: rerun::RecordingStreamError) -> Self {
        Self::Rerun(e)
    }
}

impl From<pmp_chain::ChainError> for LogError {
    fn from(e: pmp_chain::ChainError) -> Self {
        Self::Cli(e.into())
    }
}

/// `a/b/c` with each part taken literally (a `/` or a space in a scenario name is escaped).
fn entity(parts: &[&str]) -> EntityPath {
    EntityPath::new(parts.iter().map(|p| EntityPathPart::new(*p)).collect())
}

fn rgb(c: Color) -> rerun::Color {
    rerun::Color::from_rgb(c.0, c.1, c.2)
}

fn xyz(p: &Vector3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// The link frames of `model` as line strips through their origins, one strip per branch.
///
/// The model exposes no link parents, so each link's parent is inferred: among the earlier
/// links (parents come first) those moved by the longest prefix of the variables that move
/// this one (equal sets: a rigid attachment), the one whose origin is nearest at the posture
/// `data` was updated to. A link continues the current strip when its parent ends it.
pub fn skeleton_strips(model: &Model, data: &Data) -> Vec<Vec<FrameId>> {
    let links: Vec<(FrameId, Vec<usize>)> = model
        .frames()
        .filter_map(|name| model.frame_id(name).ok())
        .filter(|&f| model.is_link(f))
        .map(|f| (f, model.variables_moving(f)))
        .collect();
    let mut strips: Vec<Vec<FrameId>> = Vec::new();
    for (k, (frame, vars)) in links.iter().enumerate() {
        let candidates = || links[..k].iter().filter(|(_, v)| vars.starts_with(v));
        let Some(depth) = candidates().map(|(_, v)| v.len()).max() else { continue };
        let here = data.frame_position(*frame);
        let parent = candidates()
            .filter(|(_, v)| v.len() == depth)
            .map(|(f, _)| (*f, (data.frame_position(*f) - here).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(f, _)| f);
        let Some(parent) = parent else { continue };
        match strips.last_mut() {
            Some(strip) if strip.last() == Some(&parent) => strip.push(*frame),
            _ => strips.push(vec![parent, *frame]),
        }
    }
    strips
}

/// An obstacle's surface at `pose`, world coordinates.
fn obstacle_mesh(mesh: &pmp_collide::TriangleMesh, pose: &Pose) -> Mesh3D {
    let (points, triangles) = mesh;
    Mesh3D::new(points.iter().map(|p| xyz(&(pose * p).coords)))
        .with_triangle_indices(triangles.iter().map(|t| (t[0], t[1], t[2])))
        .with_albedo_factor((GREY.0, GREY.1, GREY.2, 160))
}

fn log_gesture(rec: &RecordingStream, view: &GestureView) -> Result<(), LogError> {
    let (record, models, gate_names, deadlines) =
        (&view.outcome.record, view.models, view.gate_names, view.marks.deadlines);
    let (obstacles, clearance) = view.surroundings.map_or((&[][..], &[][..]), |s| (s.world.obstacles(), s.clearance));
    let t0 = record.samples.first().map_or(0.0, |s| s.t);
    let meshes: Vec<_> = obstacles.iter().map(|o| o.surface_mesh()).collect();
    for (o, mesh) in obstacles.iter().zip(&meshes) {
        if let (Some(mesh), false) = (mesh, o.is_moving()) {
            rec.log_static(entity(&["world", "obstacles", o.name()]), &obstacle_mesh(mesh, &o.pose_at(t0)))?;
        }
    }
    let kind = |f: usize| record.samples.first().and_then(|s| s.tasks.get(f)?.task).map(|task| task.kind);
    let plot_entity = |what: &str, f: usize| {
        let info = &record.fields[f];
        entity(&["plots", what, &info.body, &info.name])
    };
    let world_entity = |f: usize, what: &str| {
        let info = &record.fields[f];
        entity(&["world", &info.body, &info.name, what])
    };

    // Static: whole paths and goals of the position tasks.
    let positions: Vec<usize> = (0..record.fields.len()).filter(|&f| kind(f) == Some(TaskKind::Position)).collect();
    for (i, &f) in positions.iter().enumerate() {
        let c = rgb(PALETTE[i % PALETTE.len()]);
        let path = LineStrip3D::from_iter(record.task_values(f).iter().map(xyz));
        rec.log_static(
            world_entity(f, "path"),
            &LineStrips3D::new([path]).with_colors([c]).with_radii([rerun::Radius::new_ui_points(1.5)]),
        )?;
        let target = LineStrip3D::from_iter(record.moving_targets(f).iter().map(xyz));
        rec.log_static(
            world_entity(f, "target_path"),
            &LineStrips3D::new([target]).with_colors([rgb(GREY)]).with_radii([rerun::Radius::new_ui_points(0.75)]),
        )?;
        if let Some(goal) = record.samples.first().and_then(|s| s.tasks.get(f)?.task).map(|t| t.goal) {
            rec.log_static(
                world_entity(f, "goal"),
                &Points3D::new([xyz(&goal)])
                    .with_colors([rerun::Color::from_rgb(0, 0, 0)])
                    .with_radii([rerun::Radius::new_ui_points(5.0)]),
            )?;
        }
    }

    // Per body: the skeleton's strips and a kinematics workspace.
    // (Without samples nothing is drawn: the strips are laid out at the middle posture.)
    let mut skeletons: Vec<(Vec<Vec<FrameId>>, Vec<FrameId>, Data)> = Vec::with_capacity(models.len());
    for (b, model) in models.iter().enumerate() {
        let mut data = Data::new(model);
        let q = record
            .samples
            .first()
            .and_then(|s| s.bodies.get(b))
            .map_or_else(|| model.mid_configuration(), |s| s.q.clone());
        data.update(model, &q)?;
        let strips = skeleton_strips(model, &data);
        let mut links: Vec<FrameId> = strips.iter().flatten().copied().collect();
        links.sort_unstable();
        links.dedup();
        skeletons.push((strips, links, data));
    }
    // Speeds per field without the samples at interior deadlines (NaN there).
    // (NaN where a sample has no velocity: never logged.)
    let times = record.times();
    let speeds: Vec<Vec<f64>> = (0..record.fields.len())
        .map(|f| {
            let v: Vec<f64> = record
                .samples
                .iter()
                .map(|s| s.tasks.get(f).and_then(|tr| tr.velocity).map_or(f64::NAN, |v| v.norm()))
                .collect();
            speeds_without_deadlines(&times, &v, deadlines)
        })
        .collect();
    let gammas: Vec<Vec<f64>> = (0..gate_names.len())
        .map(|g| clipped(&record.samples.iter().map(|s| s.gamma.get(g).copied().unwrap_or(0.0)).collect::<Vec<_>>()))
        .collect();

    for (k, sample) in record.samples.iter().enumerate() {
        if !sample.t.is_finite() || sample.t < 0.0 {
            continue; // not on a duration timeline
        }
        rec.set_duration_secs("t", sample.t);
        for (b, ((strips, links, data), model)) in skeletons.iter_mut().zip(models).enumerate() {
            let (Some(state), Some(name)) = (sample.bodies.get(b), record.bodies.get(b)) else { continue };
            data.update(model, &state.q)?;
            let c = rgb(PALETTE[b % PALETTE.len()]);
            let lines =
                strips.iter().map(|s| LineStrip3D::from_iter(s.iter().map(|&f| xyz(&data.frame_position(f).coords))));
            rec.log(
                entity(&["world", name, "skeleton"]),
                &LineStrips3D::new(lines).with_colors([c]).with_radii([rerun::Radius::new_ui_points(3.0)]),
            )?;
            let origins = links.iter().map(|&f| xyz(&data.frame_position(f).coords));
            rec.log(
                entity(&["world", name, "links"]),
                &Points3D::new(origins).with_colors([c]).with_radii([rerun::Radius::new_ui_points(4.0)]),
            )?;
        }
        for (i, &f) in positions.iter().enumerate() {
            let Some(task) = sample.tasks.get(f).and_then(|t| t.task) else { continue };
            let c = rgb(PALETTE[i % PALETTE.len()]);
            rec.log(
                world_entity(f, "hand"),
                &Points3D::new([xyz(&task.value)]).with_colors([c]).with_radii([rerun::Radius::new_ui_points(5.0)]),
            )?;
            rec.log(
                world_entity(f, "target"),
                &Points3D::new([xyz(&task.moving_target)])
                    .with_colors([rgb(GREY)])
                    .with_radii([rerun::Radius::new_ui_points(4.0)]),
            )?;
        }
        for (f, trace) in sample.tasks.iter().enumerate().take(record.fields.len()) {
            if let Some(task) = trace.task {
                match task.kind {
                    TaskKind::Position => rec.log(plot_entity("distance", f), &Scalars::single(task.error))?,
                    TaskKind::Pose => {
                        rec.log(plot_entity("pose_error", f), &Scalars::single(task.error.to_degrees()))?;
                    }
                    TaskKind::Other => rec.log(plot_entity("error", f), &Scalars::single(task.error))?,
                }
            }
            if let Some(&speed) = speeds[f].get(k).filter(|v| v.is_finite()) {
                rec.log(plot_entity("speed", f), &Scalars::single(speed))?;
            }
            rec.log(plot_entity("torque", f), &Scalars::single(trace.torque_norm))?;
        }
        for (g, name) in gate_names.iter().enumerate() {
            if let Some(&gamma) = gammas[g].get(k) {
                rec.log(entity(&["plots", "gamma", name]), &Scalars::single(gamma))?;
            }
        }
        for (o, mesh) in obstacles.iter().zip(&meshes) {
            if let (Some(mesh), true) = (mesh, o.is_moving()) {
                rec.log(entity(&["world", "obstacles", o.name()]), &obstacle_mesh(mesh, &o.pose_at(sample.t)))?;
            }
        }
        for c in clearance {
            if let Some(&Some(d)) = c.samples.get(k) {
                rec.log(entity(&["plots", "clearance", &c.body]), &Scalars::single(d))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use pmp_urdf::{Robot, Selection};

    use super::*;

    fn strips_at_mid(model: &Model) -> Vec<Vec<String>> {
        let mut data = Data::new(model);
        data.update(model, &model.mid_configuration()).unwrap();
        skeleton_strips(model, &data)
            .iter()
            .map(|s| s.iter().map(|&f| model.frame_name(f).to_owned()).collect())
            .collect()
    }

    fn link_count(model: &Model) -> usize {
        model.frames().filter(|n| model.frame_id(n).is_ok_and(|f| model.is_link(f))).count()
    }

    #[test]
    fn a_serial_arm_is_one_strip_through_every_link() {
        let model = Model::paper_arm();
        let strips = strips_at_mid(&model);
        assert_eq!(strips.len(), 1, "{strips:?}");
        assert_eq!(strips[0].len(), link_count(&model), "{strips:?}");
        assert_eq!(strips[0][0], "base");
    }

    #[test]
    fn a_tree_branches_at_each_arm_base() {
        let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/humanoid.urdf");
        let robot = Robot::from_file(urdf).unwrap();
        let selection = Selection::new("pelvis").tip("right_hand_tip").tip("left_hand_tip");
        let model = robot.select(&selection).unwrap().model().clone();
        let strips = strips_at_mid(&model);
        // Every link is drawn; a branch starts at a link already drawn.
        let mut drawn: Vec<&String> = strips.iter().flatten().collect();
        drawn.sort();
        drawn.dedup();
        assert_eq!(drawn.len(), link_count(&model), "{strips:?}");
        for (k, s) in strips.iter().enumerate() {
            assert!(s.len() >= 2, "{strips:?}");
            if k > 0 {
                assert!(strips[..k].iter().flatten().any(|l| *l == s[0]), "{s:?} starts nowhere: {strips:?}");
            }
        }
        // Each arm hangs from its own base, and each hand ends a strip.
        for side in ["right", "left"] {
            let yaw = format!("{side}_shoulder_yaw_link");
            let before = strips.iter().find_map(|s| s.iter().position(|l| *l == yaw).map(|i| &s[i.max(1) - 1]));
            assert_eq!(before.map(String::as_str), Some(format!("{side}_arm_base").as_str()), "{strips:?}");
            assert!(strips.iter().any(|s| s.last() == Some(&format!("{side}_hand_tip"))), "{strips:?}");
        }
    }
}
