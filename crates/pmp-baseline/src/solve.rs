//! Time to solution against DoF: whole covert PMP reaches and whole damped least-squares solves,
//! to the same tolerance, on the same targets, on snakes of fixed total length.
//!
//! Both `benches/scaling.rs` (`scaling/solve`) and `pmp bench scaling --solve` build their
//! subjects here, so they time the same thing.
//!
//! * **The snake**: [`pmp_chain::synthetic::spatial_snake`]`(n, `[`SOLVE_SNAKE_LENGTH`]`)`:
//!   1 m whatever n, links of 1/n. A snake that grows with n would change the problem, not only
//!   its size (see the module's note on hard chains in `BENCHMARKS.md`).
//! * **Targets**: [`pmp_reach::random_reachable_targets`] (postures uniform in [−π, π) per
//!   joint, the tip position there), the same for both methods; position only.
//! * **Start**: the reacher's default, mid-range, which for the snake's unlimited joints is
//!   q = 0, the snake stretched straight along z. Both methods start there.
//! * **PMP** ([`SolveTask::pmp`]): [`Reacher::reach_with`] (its buffers kept from solve to solve,
//!   as DLS keeps its own) with the default [`ReachOptions`] in
//!   [`Mode::Position`]: the tuned gains, the adaptive integrator, stop once within
//!   [`SOLVE_TOLERANCE`]. Its cost: derivative evaluations.
//! * **DLS** ([`SolveTask::dls`]): [`DlsSolver::solve`] on the position task (λ = 0.05, α = 1,
//!   the 3×3 task-space form) to the same tolerance, at most [`DLS_MAX_ITERATIONS`] steps. Its
//!   cost: iterations.

use std::time::Instant;

use pmp_chain::{Pose, synthetic};
use pmp_reach::{Mode, ReachOptions, ReachWork, Reacher, Target};

use crate::{BaselineError, DlsOptions, DlsSolver};

/// The joint counts of the time-to-solution measurement.
pub const SOLVE_DOFS: [usize; 4] = [16, 64, 256, 1024];

/// The snake's total length (m), whatever its number of joints.
pub const SOLVE_SNAKE_LENGTH: f64 = 1.0;

/// Both methods stop once the tip is this close to its target (m).
pub const SOLVE_TOLERANCE: f64 = 1e-4;

/// DLS gives up after this many steps (a miss).
pub const DLS_MAX_ITERATIONS: usize = 10_000;

/// The seed of the targets.
pub const SOLVE_SEED: u64 = 1;

/// One solve: how long it took, what it cost, whether it met the tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solve {
    /// Wall time (µs), setup included (PMP builds its scene; DLS copies its start posture).
    pub micros: f64,
    /// PMP: derivative evaluations over all attempts. DLS: iterations.
    pub work: usize,
    /// Within [`SOLVE_TOLERANCE`].
    pub reached: bool,
    /// The final tip position error (m).
    pub error_m: f64,
}

/// The snake, its targets, and both solvers.
#[derive(Debug)]
pub struct SolveTask {
    reacher: Reacher,
    /// PMP's buffers, kept from solve to solve as DLS keeps its own.
    work: ReachWork,
    dls: DlsSolver,
    targets: Vec<Target>,
    goals: Vec<Pose>,
}

impl SolveTask {
    /// An `n`-joint snake of [`SOLVE_SNAKE_LENGTH`] and `targets` random reachable targets of
    /// its tip (seed [`SOLVE_SEED`]).
    pub fn new(n: usize, targets: usize) -> Result<Self, BaselineError> {
        let model = synthetic::spatial_snake(n, SOLVE_SNAKE_LENGTH)?;
        let options = ReachOptions { mode: Mode::Position, position_tolerance: SOLVE_TOLERANCE, ..Default::default() };
        let reacher = Reacher::new(model.clone(), "tip", options)?;
        let targets = reacher.random_targets(targets, SOLVE_SEED)?;
        let goals = targets
            .iter()
            .map(|t| {
                let p = t.target_position();
                Pose::translation(p.x, p.y, p.z)
            })
            .collect();
        let dls_options = DlsOptions { mode: Mode::Position, ..Default::default() };
        let dls = DlsSolver::new(model, reacher.tip(), dls_options)?;
        Ok(Self { reacher, work: ReachWork::default(), dls, targets, goals })
    }

    /// Reaches target `i` (modulo the count) with PMP.
    pub fn pmp(&mut self, i: usize) -> Result<Solve, BaselineError> {
        let r = self.reacher.reach_with(&self.targets[i % self.targets.len()], &mut self.work)?;
        Ok(Solve { micros: r.micros, work: r.evaluations, reached: r.reached, error_m: r.position_error_m })
    }

    /// Solves target `i` (modulo the count) with DLS.
    pub fn dls(&mut self, i: usize) -> Result<Solve, BaselineError> {
        let goal = &self.goals[i % self.goals.len()];
        let clock = Instant::now();
        let s = self.dls.solve(goal, self.reacher.start_posture(), DLS_MAX_ITERATIONS, SOLVE_TOLERANCE)?;
        let micros = clock.elapsed().as_secs_f64() * 1e6;
        Ok(Solve { micros, work: s.iterations, reached: s.converged, error_m: s.final_error().position })
    }
}
