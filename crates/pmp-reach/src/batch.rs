//! Batch gestures in parallel (rayon).

use pmp_synergy::{Integrator, Outcome, RunOptions, Scene, Simulation, SynergyError};
use rayon::prelude::*;

use crate::ReachError;

/// Runs every scene to its end with `integrator` and `options`, in parallel on the current
/// rayon pool, and returns the outcomes in scene order. Gestures are independent and each is
/// deterministic, so the results do not depend on the number of threads.
///
/// ```
/// use pmp_chain::Model;
/// use pmp_field::PositionField;
/// use pmp_synergy::{Gate, Integrator, RunOptions, Scene};
/// let scenes = (0..3).map(|i| {
///     let arm = Model::paper_arm();
///     let hand = arm.frame_id("hand_tip").unwrap();
///     let q0 = arm.mid_configuration();
///     let mut scene = Scene::new();
///     let body = scene.add_body("arm", arm, q0).unwrap();
///     let gate = scene.add_gate(Gate::terminal(0.0, 1.0).unwrap());
///     let goal = nalgebra::Vector3::new(0.3, -0.4 - 0.05 * i as f64, 0.2);
///     scene.add_field(body, gate, PositionField::reach(hand, goal, gate, 1.0, 50.0).unwrap()).unwrap();
///     scene
/// }).collect();
/// let options = RunOptions { record_interval: None, ..Default::default() };
/// let outcomes = pmp_reach::run_batch(scenes, Integrator::default(), &options);
/// assert!(outcomes.iter().all(|o| o.as_ref().unwrap().report.reached));
/// ```
pub fn run_batch(
    scenes: Vec<Scene>,
    integrator: Integrator,
    options: &RunOptions,
) -> Vec<Result<Outcome, SynergyError>> {
    scenes.into_par_iter().map(|scene| Simulation::new(scene, integrator)?.run(options)).collect()
}

/// Runs `work` on a fresh rayon pool of `threads` threads (0: one per core), so that the
/// parallel functions it calls ([`run_batch`], [`Reacher::reach_all`](crate::Reacher::reach_all))
/// use exactly that many.
pub fn with_threads<R: Send>(threads: usize, work: impl FnOnce() -> R + Send) -> Result<R, ReachError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| ReachError::ThreadPool(e.to_string()))?;
    Ok(pool.install(work))
}
