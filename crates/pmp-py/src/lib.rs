//! # pmp-py
//!
//! The Python module `pmp` (this crate is its extension `pmp._pmp`; `python/pmp` holds the
//! pure-Python scene builder, the type stubs and the package's `__init__`).
//!
//! One file per concern: `errors.rs` (pmp's errors as Python exceptions), `arrays.rs` (numpy
//! in and out), `robot.rs` (`Robot`, `Chain`: kinematics and pickling), `reach.rs`
//! (`pmp.reach`, the rayon batch without the GIL), `scenario.rs` (`run_scenario`, the scene
//! builder's run), `controller.rs` (`pmp.Controller`, a scenario as a control loop),
//! `intent.rs` (`pmp.Observer`, intention reading sample by sample),
//! `trajectory.rs` (a run's joint trajectories, `trajectory_rate=`) and `field.rs` (a field
//! defined by a Python callable, mapped through Jᵀ) and `interrupt.rs` (Ctrl-C during the long
//! calls that release the GIL).
//!
//! Nothing here computes anything pmp's Rust crates do not: the bindings convert, check and
//! call, so that a result from Python is the result of `pmp` on the command line.

mod arrays;
mod controller;
mod errors;
mod field;
mod intent;
mod interrupt;
mod reach;
mod robot;
mod scenario;
mod trajectory;

use pyo3::prelude::*;

#[pymodule]
fn _pmp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("GestureError", py.get_type::<errors::GestureError>())?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<controller::PyController>()?;
    m.add_class::<intent::PyObserver>()?;
    m.add_class::<robot::Chain>()?;
    m.add_function(wrap_pyfunction!(robot::restore_robot, m)?)?;
    m.add_function(wrap_pyfunction!(robot::restore_chain, m)?)?;
    m.add_function(wrap_pyfunction!(reach::reach, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::run_scenario_str, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::scene_toml, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::run_scene, m)?)?;
    m.add_function(wrap_pyfunction!(interrupt::signal_checks, m)?)?;
    Ok(())
}
