//! Test support for the pmp workspace (dev-dependency only, not published).
//!
//! [`Counting`] is a global allocator that counts, per thread, the allocations and bytes it
//! serves, so a test can assert that a hot path allocates nothing (the test harness's other
//! threads do not interfere). Install it in a test binary with
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: pmp_testkit::Counting = pmp_testkit::Counting;
//! ```
//!
//! and measure with [`allocations_in`] or [`bytes_in`].
//!
//! [`rng::SplitMix64`] is the seeded generator of the tests and benches; [`sway`] the
//! postures the collision benches and tests move through.

pub mod rng;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<usize> = const { Cell::new(0) };
}

/// The system allocator, counting what it serves on each thread.
pub struct Counting;

// SAFETY: every call is forwarded unchanged to the system allocator; the counters are
// thread-local cells that never allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        BYTES.with(|c| c.set(c.get() + layout.size()));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        BYTES.with(|c| c.set(c.get() + new_size));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations (and reallocations) made on this thread so far.
pub fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

/// Bytes requested on this thread so far (allocations plus reallocations' new sizes).
pub fn bytes() -> usize {
    BYTES.with(|c| c.get())
}

/// The allocations `f` makes on this thread.
pub fn allocations_in(f: impl FnOnce()) -> usize {
    let before = allocations();
    f();
    allocations() - before
}

/// The bytes `f` requests on this thread, and its result.
pub fn bytes_in<T>(f: impl FnOnce() -> T) -> (usize, T) {
    let before = bytes();
    let value = f();
    (bytes() - before, value)
}

/// `period` postures about `q` that sway as a gesture moves between evaluations: each joint
/// moves `step` (rad) per posture, alternate joints in opposite senses, out and back (±`step`·
/// `period`/4 about `q`). Collision benches and tests run warm-started queries along it, so
/// that a warm start begins where the last posture left it, not on its own last answer.
pub fn sway(q: &[f64], period: usize, step: f64) -> Vec<Vec<f64>> {
    let half = period / 2;
    (0..period)
        .map(|k| {
            let s = if k < half { k as f64 } else { (period - k) as f64 } - (half / 2) as f64;
            q.iter().enumerate().map(|(j, v)| v + step * s * if j % 2 == 0 { 1.0 } else { -1.0 }).collect()
        })
        .collect()
}
