//! The evaluation of `pmp intent-bench` at a smaller size: 100 trials per generator (seed 3,
//! neither the tuning seed nor the reported ones), against the accuracy targets and the
//! velocity-direction baseline. Why 100 and not 40: at 40 trials the standard error of the
//! paired PMP − baseline difference at 20–30 % observed (~6 points) is too close to the
//! difference itself (~15–20 points) for "clearly above" to be a test that passes reliably.

use pmp_intent::evaluation::{Evaluation, Generator};

/// Two binomial standard errors of an accuracy `p` measured on `n` trials.
fn two_se(p: f64, n: usize) -> f64 {
    2.0 * (p * (1.0 - p) / n as f64).sqrt()
}

/// The generators the observer's families model: its own gesture (other gains, another arm's
/// proportions) and the straight minimum-jerk path (with its bell skewed). The bowed and the
/// joint-space reaches ([`Generator::Curved`], [`Generator::Joint`]) are modelled only as
/// deviations from those paths: they are held to the baseline, not to the targets.
const MODELLED: [Generator; 4] = [Generator::Pmp, Generator::MinJerk, Generator::Proportions, Generator::Skewed];

#[test]
fn accuracy_meets_the_targets_and_never_falls_below_the_baseline() {
    let trials = 100;
    let report = Evaluation { trials, seed: 3, ..Evaluation::default() }.run().unwrap();
    for generator in MODELLED {
        // Targets: ≥ 95 % at 50 % observed, ≥ 90 % at 30 %. At n = 100 a true 95 % shows as
        // ≥ 90.6 % (two standard errors) in all but ~2 % of draws, a true 90 % as ≥ 84 %.
        for (fraction, target) in [(0.5, 0.95), (0.3, 0.90)] {
            let cell = report.cell(generator, fraction).unwrap();
            let floor = target - two_se(target, trials);
            assert!(cell.pmp_accuracy() >= floor, "{cell:?}: below {floor:.3}");
        }
        // Confident errors (a wrong goal at a posterior ≥ 0.9): the target is ≤ 2 %; at n = 100
        // a true 2 % shows as at most 2 + 2·1.4 = 4.8 % in all but ~2 % of draws.
        for cell in report.cells.iter().filter(|c| c.generator == generator) {
            assert!(cell.wrong_at_90 <= 4, "{cell:?}: {} confident errors in {trials}", cell.wrong_at_90);
        }
    }
    // Never below the baseline, on every generator: PMP's accuracy minus the baseline's, on the
    // same trials, may fall short of 0 by at most two standard errors of a paired difference
    // (the trials only one of them got right carry all of it).
    for cell in &report.cells {
        let (d, se) = cell.paired_difference();
        assert!(d >= -2.0 * se, "{cell:?}: PMP below the baseline by {:.3} (2 SE = {:.3})", -d, 2.0 * se);
    }
    // Where the PMP generator's paths curve (20 % and 30 % observed, pooled: 200 paired
    // rankings), the covert model must be clearly above the baseline: by more than two
    // standard errors of the paired difference.
    let (mut only_pmp, mut only_baseline) = (0.0, 0.0);
    for fraction in [0.2, 0.3] {
        let cell = report.cell(Generator::Pmp, fraction).unwrap();
        only_pmp += cell.only_pmp_correct as f64;
        only_baseline += cell.only_baseline_correct as f64;
    }
    let n = 2.0 * trials as f64;
    let d = (only_pmp - only_baseline) / n;
    let se = (only_pmp + only_baseline - (only_pmp - only_baseline).powi(2) / n).sqrt() / n;
    assert!(d > 2.0 * se, "PMP generator, 20–30 %: PMP ahead of the baseline by {d:.3}, 2 SE = {:.3}", 2.0 * se);
    assert_eq!(report.micros.len(), Generator::ALL.len() * 4 * trials);
}
