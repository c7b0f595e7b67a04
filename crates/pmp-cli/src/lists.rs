//! List options (`--q 0.1,0.2`, `--hidden 64,64`, `--ranges-deg -10:20,…`): clap splits them
//! at commas (`value_delimiter = ','`), and the parsers here read one element each, with a
//! message that names the option and the element: `--q: `oops` is not a finite number`.

use std::ffi::OsStr;

use clap::builder::TypedValueParser;
use clap::error::ErrorKind;
use pmp_reach::Start;

/// A clap value parser from a function that reads one element (trimmed) or says what is
/// wrong with it.
#[derive(Clone, Copy)]
pub struct Element<T>(pub fn(&str) -> Result<T, String>);

impl<T: Clone + Send + Sync + 'static> TypedValueParser for Element<T> {
    type Value = T;

    fn parse_ref(&self, cmd: &clap::Command, arg: Option<&clap::Arg>, value: &OsStr) -> Result<T, clap::Error> {
        let option = arg.and_then(clap::Arg::get_long).map_or_else(|| "a value".to_owned(), |l| format!("--{l}"));
        let text = value.to_string_lossy();
        (self.0)(text.trim()).map_err(|reason| {
            clap::Error::raw(ErrorKind::ValueValidation, format!("{option}: {reason}")).format(&mut cmd.clone())
        })
    }
}

/// A finite number (rad, m, a gain).
pub const FINITE: Element<f64> = Element(finite);

/// A layer width: a whole number ≥ 1.
pub const WIDTH: Element<usize> = Element(|t| match t.parse::<usize>() {
    Ok(w) if w > 0 => Ok(w),
    _ => Err(format!("`{t}` is not a layer width (a whole number ≥ 1)")),
});

/// A range `lo:hi` of two finite numbers, lo ≤ hi.
pub const RANGE: Element<(f64, f64)> = Element(|t| {
    let (lo, hi) = t.split_once(':').ok_or_else(|| format!("`{t}` is not a lo:hi pair"))?;
    let (lo, hi) = (finite(lo.trim())?, finite(hi.trim())?);
    if lo > hi {
        return Err(format!("{lo}:{hi} has lo > hi"));
    }
    Ok((lo, hi))
});

/// A posture: `mid` (the middle of every range), `zero`, or values comma-separated (rad for
/// revolute joints, m for prismatic ones). One value (`--q 0,1` is not split by clap): the
/// words and a list cannot be mixed. Shared by `fk --q`, `reach --start` and `intent --start`.
pub const POSTURE: Element<Start> = Element(|t| match t {
    "mid" => Ok(Start::Mid),
    "zero" => Ok(Start::Zero),
    list => list
        .split(',')
        .map(|v| {
            finite(v.trim()).map_err(|e| {
                // A word alone is more likely a misspelt `mid` or `zero` than a number.
                if list.contains(',') || v.trim().parse::<f64>().is_ok() {
                    e
                } else {
                    format!("`{v}` is neither `mid`, `zero` nor a list of numbers V1,V2,…")
                }
            })
        })
        .collect::<Result<_, _>>()
        .map(Start::Posture),
});

/// `t` as a finite number.
pub fn finite(t: &str) -> Result<f64, String> {
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("`{t}` is not a finite number")),
    }
}
