//! A watchdog field: ends a gesture that has spent its evaluation budget.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use pmp_field::{Clock, Field, FieldError, State};

/// The field name by which a spent budget is told apart from real failures.
pub(crate) const NAME: &str = "watchdog";

/// Adds no torque and no stiffness; counts its evaluations (one per derivative evaluation of
/// the gesture) and fails once `budget` are spent, which ends the integration. A gesture
/// caught against a joint limit can otherwise spend 10⁴–10⁶ evaluations on step rejections
/// before its deadline, while one that reaches its target needs a few hundred.
#[derive(Debug)]
pub(crate) struct Watchdog {
    budget: usize,
    calls: Arc<AtomicUsize>,
}

impl Watchdog {
    /// A watchdog of `budget` evaluations and the counter it shares with the caller.
    pub fn new(budget: usize) -> (Self, Arc<AtomicUsize>) {
        let calls = Arc::new(AtomicUsize::new(0));
        (Self { budget, calls: Arc::clone(&calls) }, calls)
    }
}

impl Field for Watchdog {
    fn name(&self) -> &str {
        NAME
    }
    fn add_torques(&self, _: &State, _: &Clock, _: &mut [f64]) -> Result<(), FieldError> {
        // Relaxed: one gesture runs on one thread; the counter is only read after it ends.
        if self.calls.fetch_add(1, Ordering::Relaxed) >= self.budget {
            return Err(FieldError::Invalid { field: NAME.to_owned(), reason: "evaluation budget spent".to_owned() });
        }
        Ok(())
    }
    fn add_stiffness_product(&self, _: &State, _: &Clock, _: &[f64], _: &mut [f64]) -> bool {
        // No stiffness, and saying so keeps long chains on the scheduler's matrix-free path.
        true
    }
}
