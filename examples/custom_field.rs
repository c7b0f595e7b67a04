//! Two user-defined fields, to show what the `Field` trait admits:
//!
//! (a) `TableField`: a field acting at arbitrary points of arbitrary links — keep the hand tip
//!     and the elbow above a table top — with a one-sided spring pushed through
//!     `Data::add_force_torques` (τ = Jᵀ F at each point, Eq. 5);
//! (b) `LinearModelField`: a task space that is not the chain's own forward kinematics — a
//!     user-supplied linear forward model x = A q + b, a stand-in for the learned forward model
//!     of appendix A3 — with τ = Aᵀ K (x_T − x) (Eq. 7 with J replaced by A).
//!
//! Both run in one scene, on two paper arms, under ONE gate (Eq. 18).
//!
//! `cargo run --release --example custom_field`

use nalgebra::{DMatrix, Matrix3xX, Matrix6xX, Point3, Vector3};
use pmp::chain::{Data, FrameId, Model};
use pmp::field::{
    Clock, Field, FieldError, FieldWork, Gating, MovingTarget, PositionField, RangeOfMotion, State, Stiffness,
    TaskKind, TaskSample,
};
use pmp::synergy::{Gate, Integrator, Outcome, RunOptions, Scene, Simulation};

/// Keeps points of a body above a horizontal table top.
///
/// Coordinates: the paper arm's frame has z pointing DOWN along the hanging arm (Fig. 5), so a
/// table top at height `z_table` (m below the shoulder) is the plane z = z_table and "above the
/// table" means z ≤ z_table. The clearance of a point is c = z_table − z. Within `margin` of
/// the top a one-sided spring pushes the point up (−z): F = −k (margin − c) ẑ for c < margin,
/// 0 otherwise. It is a soft barrier: a strong enough pull can still press a point slightly
/// into the table, which the example measures.
#[derive(Debug, Clone)]
struct TableField {
    /// The guarded points: a frame and a point in its coordinates.
    points: Vec<(FrameId, Point3<f64>)>,
    z_table: f64,
    margin: f64,
    k: f64,
}

impl TableField {
    /// The world position and the spring's push (≥ 0, N) of each guarded point.
    fn pushes<'a>(&'a self, state: &'a State) -> impl Iterator<Item = (FrameId, Point3<f64>, f64)> + 'a {
        self.points.iter().map(move |(frame, local)| {
            let p = state.data.frame_point(*frame, local);
            let clearance = self.z_table - p.z;
            (*frame, p, self.k * (self.margin - clearance).max(0.0))
        })
    }
}

impl Field for TableField {
    fn name(&self) -> &str {
        "table"
    }
    fn gating(&self) -> Gating {
        Gating::Paced
    }
    fn add_torques(&self, state: &State, _: &Clock, _work: &mut FieldWork, tau: &mut [f64]) -> Result<(), FieldError> {
        for (frame, p, push) in self.pushes(state).filter(|x| x.2 > 0.0) {
            // Up is −z: τ += Jᵀ F at the point (Eq. 5).
            state.data.add_force_torques(state.model, frame, &p, &Vector3::new(0.0, 0.0, -push), tau);
        }
        Ok(())
    }
    fn add_stiffness(
        &self,
        state: &State,
        _: &Clock,
        _work: &mut FieldWork,
        jacobian: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        // While a spring is engaged, ∂F/∂x = −k ẑẑᵀ: Gauss–Newton H += k J_zᵀ J_z (J_z = row 2).
        for (frame, p, push) in self.pushes(state) {
            if push > 0.0 {
                state.data.jacobian_into(state.model, frame, &p, jacobian);
                let n = jacobian.ncols();
                for i in 0..n {
                    for j in 0..n {
                        h[(i, j)] += self.k * jacobian[(2, i)] * jacobian[(2, j)];
                    }
                }
            }
        }
    }
}

/// A position task in the space of a linear forward model x = A q + b (appendix A3's learned
/// model, here a fixed linearisation). It never looks at the chain's kinematics.
#[derive(Debug, Clone)]
struct LinearModelField {
    a: Matrix3xX<f64>,
    b: Vector3<f64>,
    target: MovingTarget,
    stiffness: Stiffness,
}

impl LinearModelField {
    /// x = A q + b, without allocating (it runs at every evaluation).
    fn predict(&self, q: &[f64]) -> Vector3<f64> {
        q.iter().enumerate().fold(self.b, |x, (j, qj)| x + self.a.column(j) * *qj)
    }
}

impl Field for LinearModelField {
    fn name(&self) -> &str {
        "linear_model"
    }
    fn gating(&self) -> Gating {
        Gating::Shared
    }
    fn begin(&mut self, state: &State) -> Result<(), FieldError> {
        if self.a.ncols() != state.model.dof() {
            return Err(FieldError::Invalid {
                field: self.name().into(),
                reason: format!("A has {} columns for {} DoF", self.a.ncols(), state.model.dof()),
            });
        }
        // Block A starts where the model says the task is.
        self.target.begin(self.predict(state.q));
        Ok(())
    }
    fn add_torques(
        &self,
        state: &State,
        clock: &Clock,
        _work: &mut FieldWork,
        tau: &mut [f64],
    ) -> Result<(), FieldError> {
        // Eq. (7) in model space: τ = Aᵀ K (x_T − x).
        let force = self.stiffness.apply(&(self.target.value(clock) - self.predict(state.q)));
        for (j, t) in tau.iter_mut().enumerate() {
            *t += self.a.column(j).dot(&force);
        }
        Ok(())
    }
    fn add_stiffness(&self, _: &State, _: &Clock, _work: &mut FieldWork, _: &mut Matrix6xX<f64>, h: &mut DMatrix<f64>) {
        // Exact here: −∂τ/∂q = Aᵀ K A.
        let k = self.stiffness.matrix();
        for i in 0..self.a.ncols() {
            for j in 0..self.a.ncols() {
                h[(i, j)] += self.a.column(i).dot(&(k * self.a.column(j)));
            }
        }
    }
    fn task(&self, state: &State, clock: &Clock) -> Option<TaskSample> {
        let (value, goal) = (self.predict(state.q), self.target.goal(clock.t));
        Some(TaskSample {
            kind: TaskKind::Position,
            value,
            moving_target: self.target.value(clock),
            goal,
            error: (goal - value).norm(),
        })
    }
    fn task_velocity(&self, _: &State, qdot: &[f64]) -> Option<Vector3<f64>> {
        Some(qdot.iter().enumerate().fold(Vector3::zeros(), |v, (j, qd)| v + self.a.column(j) * *qd))
    }
    fn gates(&self) -> Vec<pmp::field::GateId> {
        self.target.strokes().iter().map(|s| s.gate).collect()
    }
}

/// Table top 0.35 m below the shoulder; the spring engages 3 cm above it.
const Z_TABLE: f64 = 0.35;
const MARGIN: f64 = 0.03;
/// The table arm starts with the shoulder abducted 20° and flexed forward 60°, elbow 60° (hand
/// and elbow above the table), and reaches to a point 5 cm above the table top, forward and to
/// its right: left alone, the elbow drops 12 cm through the table on the way. (From a start
/// without abduction the elbow, held up, drives the shoulder pitch into its −40° limit and the
/// hand stops ~2 cm short: the barrier and the range of motion then balance the reach.)
const TABLE_START_DEG: [f64; 7] = [0.0, 20.0, 60.0, 60.0, 0.0, 0.0, 0.0];
const TABLE_GOAL: [f64; 3] = [0.2, -0.75, Z_TABLE - 0.05];

fn degrees(d: &[f64]) -> Vec<f64> {
    d.iter().map(|x| x.to_radians()).collect()
}

fn scene(with_table: bool) -> Result<Scene, Box<dyn std::error::Error>> {
    let arm = Model::paper_arm();
    let (hand, elbow) = (arm.frame_id("hand_tip")?, arm.frame_id("forearm")?);
    let mut scene = Scene::new();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0)?);

    // (a) The table arm: reach + range of motion (+ table).
    let body = scene.add_body("table_arm", arm.clone(), degrees(&TABLE_START_DEG))?;
    scene.add_field(body, gate, PositionField::reach(hand, Vector3::from(TABLE_GOAL), gate, 1.0, 50.0)?)?;
    scene.add_field(body, gate, RangeOfMotion::new(1.0, 50.0)?)?;
    if with_table {
        // The forearm frame's origin is the elbow joint (0, 0, l1) of the upper arm.
        let points = vec![(hand, Point3::origin()), (elbow, Point3::origin())];
        scene.add_field(body, gate, TableField { points, z_table: Z_TABLE, margin: MARGIN, k: 500.0 })?;
    }

    // (b) The model arm: the linear model is the hand's forward kinematics linearised at the
    // start, x ≈ x(q0) + J(q0)(q − q0); its goal is 15 cm away in model space.
    let q0 = degrees(&[0.0, 10.0, 30.0, 45.0, 0.0, 0.0, 0.0]);
    let mut data = Data::new(&arm);
    data.update(&arm, &q0)?;
    let x0 = data.frame_position(hand);
    let a: Matrix3xX<f64> = data.jacobian(&arm, hand, &x0).fixed_rows::<3>(0).into_owned();
    let b = x0.coords - &a * nalgebra::DVector::from_column_slice(&q0);
    let goal = x0.coords + Vector3::new(0.1, -0.1, -0.05);
    let target = MovingTarget::toward(gate, goal, Stiffness::isotropic(1.0)?)?;
    let model = LinearModelField { a, b, target, stiffness: Stiffness::isotropic(50.0)? };
    let body = scene.add_body("model_arm", arm, q0)?;
    scene.add_field(body, gate, model)?;
    Ok(scene)
}

/// Minimum clearance (m) of the hand tip and of the elbow over the whole record.
fn min_clearances(o: &Outcome) -> Result<(f64, f64), Box<dyn std::error::Error>> {
    let arm = Model::paper_arm();
    let (hand, elbow) = (arm.frame_id("hand_tip")?, arm.frame_id("forearm")?);
    let mut data = Data::new(&arm);
    let (mut h, mut e) = (f64::INFINITY, f64::INFINITY);
    for q in o.record.joint_angles(0) {
        data.update(&arm, &q)?;
        h = h.min(Z_TABLE - data.frame_position(hand).z);
        e = e.min(Z_TABLE - data.frame_position(elbow).z);
    }
    Ok((h, e))
}

/// The final error of the task served by field `field` of body `body` (the report lists only the
/// fields that serve a task, so its indices are not the record's).
fn task_error(o: &Outcome, body: &str, field: &str) -> Result<f64, Box<dyn std::error::Error>> {
    let task = o.report.tasks.iter().find(|t| t.body == body && t.field == field).ok_or("no such task")?;
    Ok(task.error)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let options = RunOptions { record_interval: Some(0.002), ..Default::default() };
    let clock = std::time::Instant::now();
    let free = Simulation::new(scene(false)?, Integrator::default())?.run(&options)?;
    let guarded = Simulation::new(scene(true)?, Integrator::default())?.run(&options)?;
    let ms = clock.elapsed().as_secs_f64() * 1e3;

    println!(
        "(a) table top at z = {Z_TABLE} m (z points down: above the table is z ≤ {Z_TABLE}); spring within {MARGIN} m"
    );
    for (name, o) in [("without table field", &free), ("with table field   ", &guarded)] {
        let (h, e) = min_clearances(o)?;
        let error = task_error(o, "table_arm", "position")?;
        println!(
            "    {name}: min clearance hand {h:+.4} m, elbow {e:+.4} m → {}; final hand error {:.2e} m",
            if h.min(e) >= 0.0 { "constraint held" } else { "went through the table" },
            error
        );
    }
    let task = guarded
        .report
        .tasks
        .iter()
        .find(|t| t.body == "model_arm" && t.field == "linear_model")
        .ok_or("no model task")?;
    let arm = Model::paper_arm();
    let mut data = Data::new(&arm);
    data.update(&arm, &guarded.report.bodies[1].q)?;
    let true_hand = data.frame_position(arm.frame_id("hand_tip")?).coords;
    println!("(b) linear forward model x = A q + b (A = J(q0), b = x(q0) − A q0), goal 15 cm away in model space");
    println!("    final error in model space {:.2e} m (the field's own task: expected ≈ 0)", task.error);
    println!(
        "    the real hand ends {:.4} m from the model's goal: the model's linearisation error, which a \
         learned model (appendix A3) would shrink",
        (true_hand - task.goal).norm()
    );
    println!("both scenes (2 bodies, 1 gate each) in {ms:.1} ms");
    Ok(())
}
