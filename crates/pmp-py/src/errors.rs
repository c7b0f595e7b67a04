//! pmp's errors as Python exceptions. Bad input is an [`InputError`] (a `ValueError`), a
//! gesture that failed while running is a [`GestureError`] (a `RuntimeError`), a file that
//! cannot be read an `OSError`. The message is pmp's own, as `pmp` prints it.

use std::fmt::Display;

use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyRuntimeError, PyValueError};

create_exception!(
    pmp,
    InputError,
    PyValueError,
    "Bad input to pmp: a malformed file, an unknown name, a value out of range."
);
create_exception!(
    pmp,
    GestureError,
    PyRuntimeError,
    "A gesture that failed while it ran (a field's error, a diverging integration)."
);

/// Bad input.
pub fn input(e: impl Display) -> PyErr {
    InputError::new_err(e.to_string())
}

/// A failed gesture.
pub fn gesture(e: impl Display) -> PyErr {
    GestureError::new_err(e.to_string())
}

/// A file that could not be read: `FileNotFoundError` when it is missing.
pub fn io(e: &std::io::Error, message: impl Display) -> PyErr {
    match e.kind() {
        std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message.to_string()),
        _ => PyOSError::new_err(message.to_string()),
    }
}

/// A URDF error: unreadable files are OS errors, the rest bad input.
pub fn urdf(e: pmp_urdf::UrdfError) -> PyErr {
    match &e {
        pmp_urdf::UrdfError::Io { source, .. } => io(source, &e),
        _ => input(e),
    }
}
