//! Stopping a run from outside: a Ctrl-C in the Python bindings, a caller's deadline.

use std::fmt;
use std::sync::Arc;

/// A poll that can stop a [`Simulation::run`](crate::Simulation::run) between integrator
/// steps (set with [`Simulation::set_interrupt`](crate::Simulation::set_interrupt)). The run
/// calls it before every step (forward Euler's, or each accepted or rejected Rosenbrock step,
/// the re-timing runs of `fit` included), and ends with
/// [`SynergyError::Interrupted`](crate::SynergyError::Interrupted) once it answers `true`.
///
/// A step costs microseconds or more, so the poll must cost far less: a flag's load, or a
/// clock read that only now and then does more (pmp-py checks Python's signals every 20 ms).
/// Polling allocates nothing; the `Arc` is cloned once per run.
#[derive(Clone)]
pub struct Interrupt(Arc<dyn Fn() -> bool + Send + Sync>);

impl Interrupt {
    /// An interrupt that stops the run once `poll` returns `true`.
    pub fn new(poll: impl Fn() -> bool + Send + Sync + 'static) -> Self {
        Self(Arc::new(poll))
    }

    /// Whether the run should stop now.
    pub(super) fn requested(&self) -> bool {
        (self.0)()
    }
}

impl fmt::Debug for Interrupt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Interrupt(..)")
    }
}
