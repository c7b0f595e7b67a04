//! Success rate and timing percentiles of a batch of reaches.

use crate::{ReachError, ReachResult};

/// A batch in three numbers (and its size).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    /// Number of targets.
    pub count: usize,
    /// Targets reached.
    pub reached: usize,
    /// Reaches that ended in an error (counted as not reached).
    pub errors: usize,
    /// reached / count (0 for an empty batch).
    pub success_rate: f64,
    /// Median of the reaches' µs (NaN if none ran).
    pub median_micros: f64,
    /// 95th percentile of the reaches' µs, nearest rank (NaN if none ran).
    pub p95_micros: f64,
    /// Median derivative evaluations (NaN if none ran).
    pub median_evaluations: f64,
}

/// The median of `values` (mean of the two middle ones for an even count; NaN if empty).
pub fn median(values: &[f64]) -> f64 {
    let v = sorted(values);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// The `p`-th percentile (0 < p ≤ 100) by nearest rank: the smallest value with at least p % of
/// the values at or below it (NaN if empty).
pub fn percentile(values: &[f64], p: f64) -> f64 {
    let v = sorted(values);
    if v.is_empty() {
        return f64::NAN;
    }
    let rank = (p / 100.0 * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

fn sorted(values: &[f64]) -> Vec<f64> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v
}

impl Summary {
    /// Summarises the results of a batch.
    pub fn of(results: &[Result<ReachResult, ReachError>]) -> Self {
        let ok: Vec<&ReachResult> = results.iter().filter_map(|r| r.as_ref().ok()).collect();
        let micros: Vec<f64> = ok.iter().map(|r| r.micros).collect();
        let evaluations: Vec<f64> = ok.iter().map(|r| r.evaluations as f64).collect();
        let reached = ok.iter().filter(|r| r.reached).count();
        let count = results.len();
        Self {
            count,
            reached,
            errors: count - ok.len(),
            success_rate: if count == 0 { 0.0 } else { reached as f64 / count as f64 },
            median_micros: median(&micros),
            p95_micros: percentile(&micros, 95.0),
            median_evaluations: median(&evaluations),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_nearest_rank_percentile() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&[]).is_nan());
        let hundred: Vec<f64> = (1..=100).rev().map(f64::from).collect();
        assert_eq!(percentile(&hundred, 95.0), 95.0);
        assert_eq!(percentile(&hundred, 100.0), 100.0);
        assert_eq!(percentile(&[7.0], 95.0), 7.0);
        // 20 values: rank ⌈0.95·20⌉ = 19.
        let twenty: Vec<f64> = (1..=20).map(f64::from).collect();
        assert_eq!(percentile(&twenty, 95.0), 19.0);
    }
}
