//! Time series as the figures and the recording draw them: `(t, y)` pairs, Γ clipped at
//! [`GAMMA_CLIP`], speeds without the samples at gate deadlines.

/// Γ is clipped here (1/s) in plots: it diverges at every deadline.
pub const GAMMA_CLIP: f64 = 10.0;

/// `(t, y)` pairs.
pub fn xy(t: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    t.iter().copied().zip(y.iter().copied()).collect()
}

/// Γ clipped at [`GAMMA_CLIP`]. The sample at a deadline reads Γ = 0 (the gate has closed)
/// where Γ → ∞: it is drawn at the clip, so the curve ends at the top as Γ does.
pub fn clipped(gamma: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = gamma.iter().map(|g| g.min(GAMMA_CLIP)).collect();
    for k in 1..out.len() {
        if gamma[k] == 0.0 && gamma[k - 1] >= GAMMA_CLIP && out[k - 1] == GAMMA_CLIP {
            out[k] = GAMMA_CLIP;
        }
    }
    out
}

/// Speeds with the samples at interior gate deadlines left out (NaN): there the record holds
/// q̇ = 0 because some gate's Γ is infinite, although the hand is moving (see the report).
pub fn speeds_without_deadlines(t: &[f64], v: &[f64], deadlines: &[f64]) -> Vec<f64> {
    let last = t.last().copied().unwrap_or(0.0);
    t.iter()
        .zip(v)
        .map(|(&ti, &vi)| {
            let at_deadline = deadlines.iter().any(|&d| (ti - d).abs() <= 1e-9 * d.abs().max(1.0) && ti < last);
            if at_deadline && vi == 0.0 { f64::NAN } else { vi }
        })
        .collect()
}
