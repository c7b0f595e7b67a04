//! Observed hand trajectories (CSV `t_s,x,y,z`) and candidate goals (JSON `[[x, y, z], …]`).

use nalgebra::Vector3;

use crate::IntentError;

/// Columns of an observation file, in order.
pub const HEADER: [&str; 4] = ["t_s", "x", "y", "z"];

/// An observed partial hand trajectory: strictly increasing times (s) and positions (m) in the
/// body's base frame. Built only through the validating constructors, so it is never empty and
/// always finite.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    t: Vec<f64>,
    x: Vec<Vector3<f64>>,
}

impl Observation {
    /// An observation from times and positions (same length, at least one sample, finite,
    /// times strictly increasing). Errors name the sample as `line` = index + 2 (the line it
    /// would have in a CSV file).
    pub fn new(t: Vec<f64>, x: Vec<Vector3<f64>>) -> Result<Self, IntentError> {
        if t.len() != x.len() {
            return Err(IntentError::Lengths { times: t.len(), positions: x.len() });
        }
        if t.is_empty() {
            return Err(IntentError::Empty);
        }
        for (i, (ti, xi)) in t.iter().zip(&x).enumerate() {
            let line = i + 2;
            for (column, value) in HEADER.iter().zip([*ti, xi.x, xi.y, xi.z]) {
                if !value.is_finite() {
                    return Err(IntentError::NonFinite { line, column, value });
                }
            }
            if i > 0 && *ti <= t[i - 1] {
                return Err(IntentError::TimeNotIncreasing { line, t: *ti, previous: t[i - 1] });
            }
        }
        Ok(Self { t, x })
    }

    /// Parses CSV text: the header `t_s,x,y,z`, then one sample per line. Blank lines are
    /// skipped; spaces around cells and `\r\n` line ends are allowed.
    pub fn from_csv(text: &str) -> Result<Self, IntentError> {
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty());
        let (line, header) = lines.next().ok_or(IntentError::Empty)?;
        let cells: Vec<&str> = header.split(',').map(str::trim).collect();
        if cells != HEADER {
            return Err(IntentError::Header { line, found: header.to_owned() });
        }
        let (mut t, mut x) = (Vec::new(), Vec::new());
        for (line, text) in lines {
            let cells: Vec<&str> = text.split(',').map(str::trim).collect();
            if cells.len() != HEADER.len() {
                return Err(IntentError::Columns { line, found: cells.len() });
            }
            let mut v = [0.0; 4];
            for ((slot, cell), column) in v.iter_mut().zip(&cells).zip(HEADER) {
                let value: f64 =
                    cell.parse().map_err(|_| IntentError::NotANumber { line, column, text: (*cell).to_owned() })?;
                if !value.is_finite() {
                    return Err(IntentError::NonFinite { line, column, value });
                }
                *slot = value;
            }
            if let Some(&previous) = t.last()
                && v[0] <= previous
            {
                return Err(IntentError::TimeNotIncreasing { line, t: v[0], previous });
            }
            t.push(v[0]);
            x.push(Vector3::new(v[1], v[2], v[3]));
        }
        if t.is_empty() {
            return Err(IntentError::Empty);
        }
        Ok(Self { t, x })
    }

    /// The CSV text of this observation (full precision: it parses back to the same values).
    pub fn to_csv(&self) -> String {
        let mut out = HEADER.join(",");
        out.push('\n');
        for (t, x) in self.t.iter().zip(&self.x) {
            out.push_str(&format!("{t},{},{},{}\n", x.x, x.y, x.z));
        }
        out
    }

    /// Sample times (s).
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// Hand positions (m).
    pub fn positions(&self) -> &[Vector3<f64>] {
        &self.x
    }

    /// Number of samples (at least 1).
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Always false (an observation has at least one sample); for clippy's `len` convention.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Appends a sample (a stream's next): finite, later than the last. Errors name it as
    /// [`new`](Self::new) does (`line` = index + 2).
    pub fn push(&mut self, t: f64, x: Vector3<f64>) -> Result<(), IntentError> {
        let line = self.t.len() + 2;
        for (column, value) in [("t_s", t), ("x", x.x), ("y", x.y), ("z", x.z)] {
            if !value.is_finite() {
                return Err(IntentError::NonFinite { line, column, value });
            }
        }
        if let Some(&previous) = self.t.last()
            && t <= previous
        {
            return Err(IntentError::TimeNotIncreasing { line, t, previous });
        }
        self.t.push(t);
        self.x.push(x);
        Ok(())
    }

    /// The first `n` samples (all if `n` ≥ len; at least 1).
    pub fn prefix(&self, n: usize) -> Self {
        let n = n.clamp(1, self.len());
        Self { t: self.t[..n].to_vec(), x: self.x[..n].to_vec() }
    }
}

/// Parses candidate goals: a JSON list of [x, y, z] (m, in the body's base frame).
pub fn parse_candidates(text: &str) -> Result<Vec<Vector3<f64>>, IntentError> {
    let json: serde_json::Value =
        serde_json::from_str(text).map_err(|e| IntentError::Candidates(format!("invalid JSON: {e}")))?;
    let list = json.as_array().ok_or_else(|| IntentError::Candidates("expected a JSON list of [x, y, z]".into()))?;
    let goals = list
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let xyz = item.as_array().filter(|a| a.len() == 3);
            let xyz = xyz.ok_or_else(|| IntentError::Candidates(format!("[{i}]: expected [x, y, z], got {item}")))?;
            let mut p = [0.0; 3];
            for (k, (slot, v)) in p.iter_mut().zip(xyz).enumerate() {
                *slot = v
                    .as_f64()
                    .ok_or_else(|| IntentError::Candidates(format!("[{i}][{k}]: expected a number, got {v}")))?;
            }
            Ok(Vector3::from(p))
        })
        .collect::<Result<Vec<_>, IntentError>>()?;
    check_candidates(&goals)?;
    Ok(goals)
}

/// Two candidates closer than this (m) are the same goal to any observer: σ is millimetres.
pub const SAME_GOAL: f64 = 1e-3;

/// At least two candidates (with one there is nothing to read), all finite, no two within
/// [`SAME_GOAL`] of each other (their posteriors would split one goal's evidence).
pub(crate) fn check_candidates(goals: &[Vector3<f64>]) -> Result<(), IntentError> {
    match goals.len() {
        0 => return Err(IntentError::NoCandidates),
        1 => return Err(IntentError::OneCandidate),
        _ => {}
    }
    if let Some(index) = goals.iter().position(|g| g.iter().any(|c| !c.is_finite())) {
        let g = goals[index];
        return Err(IntentError::NonFiniteCandidate { index, position: [g.x, g.y, g.z] });
    }
    for (j, b) in goals.iter().enumerate() {
        if let Some(i) = goals[..j].iter().position(|a| (a - b).norm() < SAME_GOAL) {
            return Err(IntentError::DuplicateCandidates { first: i, second: j, distance_m: (goals[i] - b).norm() });
        }
    }
    Ok(())
}
