//! The lines of text a gesture figure prints under its title: whether the gesture reached its
//! goals, and each task's final error against its tolerance.
//!
//! Self-contained (it uses only the library crates), so that tests/pictures.rs can include it:
//! `pmp` is a binary without a library target.

use pmp_field::TaskKind;
use pmp_synergy::Report;

/// The figure's status lines for `report`: a headline (reached yes/NO, how many tasks missed,
/// within the joint limits, the gesture's duration), then one line per task with its final
/// error and tolerance (poses in degrees) and `reached` or `NOT REACHED`.
pub fn status_lines(report: &Report) -> Vec<String> {
    let yes = |b: bool| if b { "yes" } else { "NO" };
    let missed = report.tasks.iter().filter(|t| !t.reached).count();
    let tasks = match (report.tasks.len(), missed) {
        (0, _) => "no task with a tolerance".to_owned(),
        (n, 0) => format!("{n} of {n} tasks within tolerance"),
        (n, m) => format!("{m} of {n} task{} NOT within tolerance", if n == 1 { "" } else { "s" }),
    };
    let mut lines = vec![format!(
        "reached: {} ({tasks}); within joint limits: {}; t = {:.3} s",
        yes(report.reached),
        yes(report.within_limits),
        report.final_time
    )];
    for t in &report.tasks {
        let (error, tolerance, unit) = match t.kind {
            TaskKind::Pose => (t.error.to_degrees(), t.tolerance.to_degrees(), " deg"),
            TaskKind::Position => (t.error, t.tolerance, " m"),
            TaskKind::Other => (t.error, t.tolerance, ""),
        };
        lines.push(format!(
            "{}/{}: {} {}{unit}, tolerance {}{unit}: {}",
            t.body,
            t.field,
            // A task whose gate closed before the end is judged at its deadline.
            if t.at < report.final_time { format!("error at t = {:.2} s", t.at) } else { "final error".into() },
            number(error),
            number(tolerance),
            if t.reached { "reached" } else { "NOT REACHED" }
        ));
    }
    lines
}

/// [`status_lines`] with the verdict of a scenario run: the headline says "reached: NO" when a
/// shape went through another although every goal was met, the gesture's faults follow it, and
/// each unmet task's reasons follow its line.
pub fn verdict_lines(report: &Report, verdict: &pmp_scenario::Verdict) -> Vec<String> {
    let lines = status_lines(report);
    let mut out = Vec::with_capacity(lines.len());
    let mut lines = lines.into_iter();
    if let Some(head) = lines.next() {
        out.push(if report.reached && !verdict.reached {
            head.replacen("reached: yes", "reached: NO (every goal met, but see below)", 1)
        } else {
            head
        });
    }
    out.extend(verdict.gesture.iter().map(|w| format!("NOT CLEAN ({}): {}", w.kind, w.message)));
    for (line, whys) in lines.zip(&verdict.tasks) {
        out.push(line);
        out.extend(whys.iter().map(|w| format!("    why ({}): {}", w.kind, w.message)));
    }
    out
}

/// A number as the status lines print it: three significant digits (trailing zeros dropped),
/// in plain notation from 0.001 to 10 000 and in scientific notation beyond.
pub fn number(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if !(1e-3..1e4).contains(&a) {
        return format!("{v:.2e}");
    }
    // Digits after the point for three significant ones, trailing zeros dropped.
    let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s }
}
