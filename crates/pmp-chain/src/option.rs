//! The one shape of a bad numeric option, shared by every crate's `*Options::validate`.

/// A gain, duration, tolerance or size out of its range: which option, its value, and what it
/// must be. Every `*Options::validate` of pmp returns this (wrapped in its crate's error), so
/// that a front end can name the option (`--k1`, `k1 = …`, `k1=`) in its own spelling.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("option `{name}` = {value}: {reason}")]
pub struct OptionError {
    /// The option's name, as the Rust API spells it.
    pub name: &'static str,
    /// Its value (a count is given as `f64`).
    pub value: f64,
    /// What it must be.
    pub reason: &'static str,
}

impl OptionError {
    /// `Ok(value)` if it is finite and > 0.
    pub fn positive(name: &'static str, value: f64) -> Result<f64, Self> {
        Self::require(name, value, value.is_finite() && value > 0.0, "must be finite and positive")
    }

    /// `Ok(value)` if it is finite and ≥ 0.
    pub fn non_negative(name: &'static str, value: f64) -> Result<f64, Self> {
        Self::require(name, value, value.is_finite() && value >= 0.0, "must be finite and ≥ 0")
    }

    /// `Ok(value)` if it is finite.
    pub fn finite(name: &'static str, value: f64) -> Result<f64, Self> {
        Self::require(name, value, value.is_finite(), "must be finite")
    }

    /// `Ok(value)` if `ok`, else the error with `reason`.
    pub fn require(name: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<f64, Self> {
        if ok { Ok(value) } else { Err(Self { name, value, reason }) }
    }
}

#[cfg(test)]
mod tests {
    use super::OptionError;

    #[test]
    fn checks_name_the_option_and_its_value() {
        assert_eq!(OptionError::positive("k1", 2.0), Ok(2.0));
        let e = OptionError::positive("k1", 0.0).unwrap_err();
        assert_eq!(e.to_string(), "option `k1` = 0: must be finite and positive");
        assert!(OptionError::positive("k1", f64::NAN).is_err());
        assert!(OptionError::positive("k1", f64::INFINITY).is_err());
        assert_eq!(OptionError::non_negative("noise", 0.0), Ok(0.0));
        assert!(OptionError::non_negative("noise", -1e-300).is_err());
        assert!(OptionError::finite("t", f64::NEG_INFINITY).is_err());
        assert_eq!(OptionError::finite("t", -3.0), Ok(-3.0));
    }
}
