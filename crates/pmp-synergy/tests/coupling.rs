//! Couplings between two bodies: a spring between two hands, bound by `Scene::add_coupling`,
//! moves both arms through their own Jacobians under one gate, and the terminal attractor
//! closes the gap by the deadline, for both integrators. Bad bindings are typed errors.

use nalgebra::{DMatrix, Matrix6xX, Point3, Vector3};
use pmp_chain::{Data, FrameId, Model, Pose};
use pmp_field::{Clock, CouplingField, FieldError, FieldWork, Gating, Pair, Side, State};
use pmp_synergy::{Gate, Integrator, RunOptions, Scene, Simulation, SynergyError};

/// F = k (x_b − x_a) on hand a, −F on hand b: the potential ½ k |x_b − x_a|².
#[derive(Debug)]
struct HandSpring {
    hand_a: FrameId,
    hand_b: FrameId,
    k: f64,
}

impl HandSpring {
    fn gap(&self, a: &State, b: &State) -> Vector3<f64> {
        b.data.frame_position(self.hand_b) - a.data.frame_position(self.hand_a)
    }
}

impl CouplingField for HandSpring {
    fn name(&self) -> &str {
        "hand_spring"
    }
    fn gating(&self) -> Gating {
        Gating::Shared
    }

    fn add_torques(
        &self,
        Pair { a, b }: &Pair,
        _: &Clock,
        _work: &mut FieldWork,
        ta: &mut [f64],
        tb: &mut [f64],
    ) -> Result<(), FieldError> {
        let f = self.k * self.gap(a, b);
        let origin = Point3::origin();
        let (pa, pb) = (a.data.frame_point(self.hand_a, &origin), b.data.frame_point(self.hand_b, &origin));
        a.data.add_force_torques(a.model, self.hand_a, &pa, &f, ta);
        b.data.add_force_torques(b.model, self.hand_b, &pb, &(-f), tb);
        Ok(())
    }

    fn add_stiffness(
        &self,
        Pair { a, b }: &Pair,
        _: &Clock,
        _work: &mut FieldWork,
        side: Side,
        jac: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        // Each block is k Jᵀ J of its own hand.
        let (s, frame) = match side {
            Side::A => (a, self.hand_a),
            Side::B => (b, self.hand_b),
        };
        let p = s.data.frame_position(frame);
        s.data.jacobian_into(s.model, frame, &p, jac);
        let lin = jac.rows(0, 3);
        *h += self.k * lin.transpose() * lin;
    }

    fn add_cross_stiffness(
        &self,
        Pair { a, b }: &Pair,
        _: &Clock,
        _work: &mut FieldWork,
        jac_a: &mut Matrix6xX<f64>,
        jac_b: &mut Matrix6xX<f64>,
        h_ab: &mut DMatrix<f64>,
    ) {
        // −∂τ_a/∂q_b = −k J_aᵀ J_b.
        a.data.jacobian_into(a.model, self.hand_a, &a.data.frame_position(self.hand_a), jac_a);
        b.data.jacobian_into(b.model, self.hand_b, &b.data.frame_position(self.hand_b), jac_b);
        *h_ab -= self.k * jac_a.rows(0, 3).transpose() * jac_b.rows(0, 3);
    }
}

fn two_arms() -> (Scene, FrameId, FrameId) {
    let mut scene = Scene::new();
    let right = Model::paper_arm().placed_at(&Pose::translation(0.25, 0.0, 0.0));
    let left = Model::paper_arm_left().placed_at(&Pose::translation(-0.25, 0.0, 0.0));
    let (hr, hl) = (right.frame_id("hand_tip").unwrap(), left.frame_id("hand_tip").unwrap());
    let (qr, ql) = (right.mid_configuration(), left.mid_configuration());
    scene.add_body("right", right, qr).unwrap();
    scene.add_body("left", left, ql).unwrap();
    (scene, hr, hl)
}

fn hand_gap(sim: &Simulation, hr: FrameId, hl: FrameId) -> f64 {
    let bodies = sim.scene().bodies();
    let at = |i: usize, frame: FrameId| {
        let mut d = Data::new(&bodies[i].model);
        d.update(&bodies[i].model, sim.q(i)).unwrap();
        d.frame_position(frame)
    };
    (at(0, hr) - at(1, hl)).norm()
}

#[test]
fn a_spring_between_two_hands_closes_by_the_deadline() {
    for integrator in [Integrator::default(), Integrator::Euler { dt: 1e-4 }, Integrator::Settle] {
        let (mut scene, hr, hl) = two_arms();
        let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
        let (a, b) = (pmp_synergy::BodyId(0), pmp_synergy::BodyId(1));
        scene.add_coupling(a, b, gate, HandSpring { hand_a: hr, hand_b: hl, k: 50.0 }).unwrap();
        let mut sim = Simulation::new(scene, integrator).unwrap();
        let start = hand_gap(&sim, hr, hl);
        let (q0r, q0l) = (sim.q(0).to_vec(), sim.q(1).to_vec());
        sim.run(&RunOptions { record_interval: None, ..RunOptions::default() }).unwrap();
        let end = hand_gap(&sim, hr, hl);
        // Both arms moved, and alike (the mirrored arms share the 9 cm gap, 4.5 cm each, about
        // 0.025 rad on their largest joint): the spring acts on both, through each one's
        // Jacobian…
        let moved = |q: &[f64], q0: &[f64]| q.iter().zip(q0).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        let (mr, ml) = (moved(sim.q(0), &q0r), moved(sim.q(1), &q0l));
        assert!(mr > 0.01 && (mr - ml).abs() < 0.1 * mr, "{integrator:?}: moved {mr} {ml}, gap {start} → {end}");
        // …and the gap closed: by e^(−λσ) with σ → ∞ at the deadline in the adaptive flow,
        // which factors the two arms together (with block-diagonal stages the gap closed to
        // 1e-16 and then drifted back to 7e-5 over the last 50 ms). The paper's saturated Euler
        // stops short at σ_eff ≈ 8: only most of the way.
        // Settle steps to the same equilibrium (σ → ∞) without following the path.
        let bound = match integrator {
            Integrator::Adaptive { .. } | Integrator::Settle => 1e-6,
            Integrator::Euler { .. } => 0.1,
        };
        assert!(end < bound * start, "{integrator:?}: gap {start} → {end}");
    }
}

#[test]
fn bad_couplings_are_typed_errors() {
    let (mut scene, hr, hl) = two_arms();
    let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
    let spring = || HandSpring { hand_a: hr, hand_b: hl, k: 1.0 };
    let (a, b) = (pmp_synergy::BodyId(0), pmp_synergy::BodyId(1));
    assert!(matches!(scene.add_coupling(a, a, gate, spring()), Err(SynergyError::SameBody { .. })));
    assert!(matches!(scene.add_coupling(a, pmp_synergy::BodyId(7), gate, spring()), Err(SynergyError::UnknownBody(7))));
    let e = scene.add_coupling(a, b, pmp_field::GateId(3), spring()).unwrap_err();
    assert!(matches!(e, SynergyError::UnknownGate { gate: 3, .. }), "{e}");
}
