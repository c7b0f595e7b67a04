//! numpy in and out. Inputs are anything numpy turns into float64 (arrays of any dtype, lists),
//! checked for shape and finiteness with messages that name the argument.

use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, PyArrayMethods};
use pyo3::prelude::*;

use crate::errors::input;

/// Rows of `n` values: `(values, Some(count))` for an `(count, n)` array, `(values, None)`
/// for a single `(n,)` row. Every value finite.
pub fn rows(
    array: &PyArrayLikeDyn<'_, f64, AllowTypeChange>,
    n: usize,
    what: &str,
    per: &str,
) -> PyResult<(Vec<f64>, Option<usize>)> {
    let view = array.as_array();
    let (count, batched) = match view.shape() {
        [m] if *m == n => (1, false),
        [count, m] if *m == n => (*count, true),
        shape => {
            return Err(input(format!("{what}: expected shape ({n},) or (N, {n}) ({per}), got {shape:?}")));
        }
    };
    let values: Vec<f64> = view.iter().copied().collect();
    if let Some(i) = values.iter().position(|x| !x.is_finite()) {
        let at = if batched { format!("[{}, {}]", i / n, i % n) } else { format!("[{i}]") };
        return Err(input(format!("{what}{at} is {}: every value must be finite", values[i])));
    }
    Ok((values, batched.then_some(count)))
}

/// `values` as an array of `shape`.
pub fn shaped<'py, T: numpy::Element>(py: Python<'py>, values: Vec<T>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, values).reshape(shape)?.into_any())
}
