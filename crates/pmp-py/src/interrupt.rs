//! Ctrl-C during long calls. Python runs its signal handlers (SIGINT's raises
//! `KeyboardInterrupt`) only when the main thread runs Python code or asks for them
//! (`check_signals`); a call that releases the GIL for seconds would otherwise raise only when
//! it ends. So long calls ask between pieces of work:
//!
//! * a batch (`pmp.reach`) between chunks of targets, on the calling thread, GIL held;
//! * one long simulation (scenarios, scenes, the `Controller`'s timing) through pmp-synergy's
//!   [`Interrupt`], polled before every integrator step: the poll reads a clock, and once every
//!   [`CHECK_INTERVAL`] re-attaches to the interpreter and checks the signals there.
//!
//! Either way the handler's exception (`KeyboardInterrupt`, or what a user's handler raises)
//! is raised from the call, with a note saying how far the work went.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use pmp_synergy::Interrupt;
use pyo3::prelude::*;

/// How much work runs between two signal checks: a Ctrl-C is answered within about this
/// (0.02 s, well under what a person notices), and a check (taking the GIL, ~1 µs when it is
/// free) costs nothing at this rate.
pub const CHECK_INTERVAL: Duration = Duration::from_millis(20);

/// Signal checks made so far by the long calls (all threads): tests count by it that a call
/// stops at the first check after a signal (`pmp._pmp._signal_checks`).
static CHECKS: AtomicUsize = AtomicUsize::new(0);

/// Python's signal handlers, run now (counted in [`CHECKS`]).
pub fn check(py: Python<'_>) -> PyResult<()> {
    CHECKS.fetch_add(1, Ordering::Relaxed);
    py.check_signals()
}

/// The number of signal checks pmp's long calls have made in this process (for tests: a call
/// interrupted by a signal stops at the first check after it).
#[pyfunction]
#[pyo3(name = "_signal_checks")]
pub fn signal_checks() -> usize {
    CHECKS.load(Ordering::Relaxed)
}

/// Adds `note` to an exception (PEP 678, Python ≥ 3.11; older Pythons go without it).
pub fn with_note(py: Python<'_>, error: PyErr, note: &str) -> PyErr {
    let value = error.value(py);
    if value.hasattr("add_note").unwrap_or(false) {
        // A note that cannot be added leaves the exception as it was.
        let _ = value.call_method1("add_note", (note,));
    }
    error
}

/// Python's signals as a run's [`Interrupt`]: every [`CHECK_INTERVAL`] of the run, the poll
/// takes the GIL and runs the handlers; the first exception is kept for the caller to raise
/// ([`Signals::take`]) and stops the run.
#[derive(Clone, Default)]
pub struct Signals {
    raised: Arc<Mutex<Option<PyErr>>>,
}

impl Signals {
    /// The interrupt to give the simulation (its clock starts now).
    pub fn interrupt(&self) -> Interrupt {
        let raised = self.raised.clone();
        let start = Instant::now();
        // The run's time (ns since `start`) of the next check.
        let next = AtomicU64::new(CHECK_INTERVAL.as_nanos() as u64);
        Interrupt::new(move || {
            let now = start.elapsed().as_nanos() as u64;
            if now < next.load(Ordering::Relaxed) {
                return false;
            }
            next.store(now + CHECK_INTERVAL.as_nanos() as u64, Ordering::Relaxed);
            match Python::attach(check) {
                Ok(()) => false,
                Err(e) => {
                    if let Ok(mut slot) = raised.lock() {
                        slot.get_or_insert(e);
                    }
                    true
                }
            }
        })
    }

    /// The exception a signal handler raised during the run, if one did.
    pub fn take(&self) -> Option<PyErr> {
        self.raised.lock().ok().and_then(|mut r| r.take())
    }
}
