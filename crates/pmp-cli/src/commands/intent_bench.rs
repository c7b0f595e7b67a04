//! `pmp intent-bench [--trials N] [--seed S] [--sequential] [--known-start] [--json]`.
//!
//! The seeded evaluation of intention reading (pmp-intent's `evaluation`): random trials of
//! the paper arm, observed reaches from two generators that are not the observer, top-1
//! accuracy of PMP intention reading and of the velocity-direction baseline per generator and
//! observed fraction, and the median wall time of one ranking.

use std::fmt::Write;
use std::time::Instant;

use pmp_intent::IntentOptions;
use pmp_intent::evaluation::{Evaluation, Report};
use serde::Serialize;

use crate::CliError;
use crate::output::emit;

/// The long help.
pub const LONG_ABOUT: &str = "\
Evaluate intention reading on the paper arm (tip hand_tip), seeded and deterministic.

Each trial draws a start posture (uniform in the middle 80 % of every joint range) and 6
reachable candidate goals (the hand at random postures, 15-45 cm from the start hand, at
least 10 cm apart); one is the true goal. Six generators make the observed reach from the
trial's true start, T in 0.7-1.5 s, each reported separately:
  pmp        the PMP model with other gains (K1, K2 each scaled by 0.6-1.4)
  min-jerk   a straight minimum-jerk hand path x0 + (g - x0)·ξ(t/T)
  other-arm  the PMP model of an arm whose segments are each 0.85-1.15 of the paper's
  curved     a minimum-jerk path bowed sideways by 2-6 cm at mid-reach
  skewed     a straight path with a skewed bell, ξ((t/T)^a), a in 0.75-1.33
  joint      joint-space minimum jerk to the posture the goal was drawn from
sampled at 100 Hz after 0-100 ms of stillness, Gaussian noise σ = 2 mm per coordinate. The
observer sees the first 20, 30, 50 and 70 % of the movement and is not told the start
posture (it infers its own from the first sample; --known-start tells it). Baseline: the
candidate best aligned with the velocity (least-squares slope of the last 5 samples).
Reported per generator and fraction: top-1 accuracy of both, the mean posterior of the
true goal, the rankings wrong at a top posterior ≥ 0.9 and ≥ 0.99, the expected
calibration error of the top posterior (10 bins), the median fitted-duration error; and the
median µs of one ranking (start posture, 6 covert gestures, fits).";

#[derive(clap::Args)]
pub struct Args {
    /// Trials per generator.
    #[arg(long, default_value_t = 200, value_name = "N")]
    trials: usize,
    /// Seed of the trials.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Run each ranking's covert gestures and fits on one thread (the single-thread cost).
    #[arg(long)]
    sequential: bool,
    /// Tell the observer the partner's true start posture (what it cannot know otherwise).
    #[arg(long)]
    known_start: bool,
    /// Explain the observations by the observer's own covert gesture only, without the
    /// straight minimum-jerk family (to measure what that family adds).
    #[arg(long)]
    own_gesture_only: bool,
    /// κ of the partner's deviation from each family's path (0 turns the deviation process off).
    #[arg(long, value_name = "KAPPA", default_value_t = IntentOptions::default().deviation)]
    deviation: f64,
    /// ε, a model error relative to the distance moved, added to the measurement variance.
    #[arg(long, value_name = "EPSILON", default_value_t = IntentOptions::default().model_error)]
    model_error: f64,
    /// Print one JSON object: {"trials", "seed", "cells": [{"generator", "fraction",
    /// "pmp_accuracy", "baseline_accuracy", "mean_true_posterior", "confident_wrong" (wrong at a
    /// top posterior ≥ 0.99), "wrong_at_90" (≥ 0.9), "calibration_error" (the top-1 posterior's
    /// expected calibration error, 10 bins), "mean_confidence" (the mean top-1 posterior),
    /// "median_duration_error", "median_samples"}…],
    /// "median_micros", "wall_s"}.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct JsonCell {
    generator: &'static str,
    fraction: f64,
    pmp_accuracy: f64,
    baseline_accuracy: f64,
    mean_true_posterior: f64,
    confident_wrong: usize,
    wrong_at_90: usize,
    calibration_error: f64,
    mean_confidence: f64,
    median_duration_error: f64,
    median_samples: f64,
}

#[derive(Serialize)]
struct JsonOutput {
    trials: usize,
    seed: u64,
    sequential: bool,
    known_start: bool,
    cells: Vec<JsonCell>,
    median_micros: f64,
    wall_s: f64,
}

fn table(args: &Args, report: &Report, wall_s: f64) -> String {
    let mut out = String::new();
    let trials = crate::robot_arg::plural(args.trials, "trial");
    let _ = writeln!(out, "intention reading, paper arm, {trials} per generator, seed {}", args.seed);
    let _ = writeln!(
        out,
        "generator  observed  PMP intent  baseline  true posterior  wrong@≥0.9  wrong@≥0.99     ECE  confidence  |ΔT|/T"
    );
    for c in &report.cells {
        let _ = writeln!(
            out,
            "{:<9}  {:>7.0} %  {:>8.1} %  {:>6.1} %  {:>14.3}  {:>10}  {:>11}  {:>4.1} %  {:>8.1} %  {:>6.3}",
            c.generator.name(),
            100.0 * c.fraction,
            100.0 * c.pmp_accuracy(),
            100.0 * c.baseline_accuracy(),
            c.mean_true_posterior,
            c.wrong_at_90,
            c.confident_wrong,
            100.0 * c.calibration_error,
            100.0 * c.mean_confidence,
            c.median_duration_error
        );
    }
    let threads = if args.sequential { "1 thread" } else { "all cores" };
    let _ = writeln!(out, "median ranking: {:.0} µs ({threads}); wall {wall_s:.1} s", report.median_micros());
    out
}

pub fn run(args: &Args) -> Result<(), CliError> {
    if args.trials == 0 {
        return Err(CliError::Message("--trials must be at least 1".to_owned()));
    }
    let options = IntentOptions {
        parallel: !args.sequential,
        straight_paths: !args.own_gesture_only,
        deviation: args.deviation,
        model_error: args.model_error,
        ..IntentOptions::default()
    };
    let evaluation = Evaluation {
        trials: args.trials,
        seed: args.seed,
        known_start: args.known_start,
        options,
        ..Evaluation::default()
    };
    let clock = Instant::now();
    let report = evaluation.run().map_err(CliError::from)?;
    let wall_s = clock.elapsed().as_secs_f64();
    if args.json {
        let out = JsonOutput {
            trials: args.trials,
            seed: args.seed,
            sequential: args.sequential,
            known_start: args.known_start,
            cells: report
                .cells
                .iter()
                .map(|c| JsonCell {
                    generator: c.generator.name(),
                    fraction: c.fraction,
                    pmp_accuracy: c.pmp_accuracy(),
                    baseline_accuracy: c.baseline_accuracy(),
                    mean_true_posterior: c.mean_true_posterior,
                    confident_wrong: c.confident_wrong,
                    wrong_at_90: c.wrong_at_90,
                    calibration_error: c.calibration_error,
                    mean_confidence: c.mean_confidence,
                    median_duration_error: c.median_duration_error,
                    median_samples: c.median_samples,
                })
                .collect(),
            median_micros: report.median_micros(),
            wall_s,
        };
        let text = serde_json::to_string(&out).map_err(|e| CliError::Message(format!("JSON output: {e}")))?;
        return emit(&(text + "\n"));
    }
    emit(&table(args, &report, wall_s))
}
