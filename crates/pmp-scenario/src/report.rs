//! The outputs of a run that are data: `report.json` (the report with units in the key names)
//! and `record.csv` (one row per sample), also as named columns.

use pmp_field::TaskKind;
use pmp_synergy::Record;
use serde::Serialize;

use crate::ScenarioRun;
use crate::clearance::BodyClearance;

/// The unit of a task kind's error, as report.json's `error_unit` says: `m`, `rad` or nothing.
pub fn error_unit(kind: TaskKind) -> &'static str {
    match kind {
        TaskKind::Position => "m",
        TaskKind::Pose => "rad",
        TaskKind::Other => "",
    }
}

/// A task kind as report.json spells it.
pub fn kind_str(kind: TaskKind) -> &'static str {
    match kind {
        TaskKind::Position => "position",
        TaskKind::Pose => "pose",
        TaskKind::Other => "other",
    }
}

#[derive(Serialize)]
struct TaskJson<'a> {
    body: &'a str,
    field: &'a str,
    kind: &'static str,
    error_unit: &'static str,
    error: f64,
    /// Pose errors also in degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    error_deg: Option<f64>,
    tolerance: f64,
    reached: bool,
    /// Why it was not reached (absent when it was).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    why: Vec<WhyJson<'a>>,
    value: [f64; 3],
    goal: [f64; 3],
    /// When it was judged: its gate's deadline, or the end of the run.
    at_s: f64,
}

/// A reason, or a warning: its kind and its sentence.
#[derive(Serialize)]
struct WhyJson<'a> {
    kind: &'static str,
    message: &'a str,
}

#[derive(Serialize)]
struct WarningJson<'a> {
    kind: &'static str,
    key: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    line: Option<usize>,
    message: &'a str,
}

#[derive(Serialize)]
struct BodyJson<'a> {
    name: &'a str,
    /// The joints in record order (q1… of record.csv).
    joint_names: &'a [String],
    /// record.csv's columns of those joints, in the same order.
    record_columns: Vec<String>,
    q_rad: &'a [f64],
    limit_margins_rad: &'a [Option<f64>],
    min_limit_margin_rad: f64,
    worst_limit_violation_rad: f64,
    /// Each rate limit the body has: its peak use per joint.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    rate_limits: Vec<LimitUseJson<'a>>,
    /// [first, last] time (s) the joint speeds were held under their ceiling (an obstacle
    /// thrown into the body, a gesture timed far faster than its limits); absent if never.
    #[serde(skip_serializing_if = "Option::is_none")]
    speed_ceiling_s: Option<[f64; 2]>,
    /// Only when the scenario has obstacles or collision tasks.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    clearance: Option<ClearanceJson<'a>>,
}

/// A body's clearance entries in report.json.
#[derive(Serialize)]
struct ClearanceJson<'a> {
    /// The smallest clearance over the gesture (m), negative when shapes penetrated.
    min_clearance_m: f64,
    link: &'a str,
    /// The obstacle, the body's own other link, or `body/link`.
    other: &'a str,
    /// `obstacle`, `self` or `body`.
    kind: &'static str,
    t_s: f64,
    /// Samples with clearance < 0.
    penetrations: usize,
}

impl<'a> ClearanceJson<'a> {
    fn of(c: &'a BodyClearance) -> Option<Self> {
        let m = c.min.as_ref()?;
        Some(Self {
            min_clearance_m: m.distance,
            link: &m.link,
            other: &m.other,
            kind: m.kind,
            t_s: m.t,
            penetrations: c.penetrations,
        })
    }
}

/// One rate limit of a body in report.json: per joint, in `joint_names` order.
#[derive(Serialize)]
struct LimitUseJson<'a> {
    /// `velocity` (rad/s), `acceleration` (rad/s²), `jerk` (rad/s³) or `effort` (N·m).
    kind: &'static str,
    /// Peak |value| / limit: ≤ 1 where the limit was kept at every sample.
    peak_over_limit: &'a [f64],
    /// Peak |value| (the kind's unit).
    peak: &'a [f64],
    /// When the peak happened (s).
    peak_t_s: &'a [f64],
}

/// How the gesture was timed to keep the rate limits.
#[derive(Serialize)]
struct TimingJson<'a> {
    /// The gesture's span as the scenario asks it (s).
    asked_s: f64,
    /// As run (s).
    duration_s: f64,
    /// How much later than asked it ended (s).
    late_s: f64,
    /// The earliest span that keeps every limit (s).
    earliest_s: f64,
    /// Every gate's clock slowed by this factor.
    stretch: f64,
    /// Every rate limit held at every sample.
    limits_kept: bool,
    /// The limit that set the timing: `body`, `joint`, `kind`, and the stretch it asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    bound_by: Option<BoundJson<'a>>,
    /// Gestures run to find the timing.
    attempts: usize,
}

#[derive(Serialize)]
struct BoundJson<'a> {
    body: &'a str,
    joint: &'a str,
    kind: &'static str,
    stretch: f64,
}

#[derive(Serialize)]
struct StatsJson {
    evaluations: usize,
    stiffness_evaluations: usize,
    steps: usize,
    rejected: usize,
    record_evaluations: usize,
}

#[derive(Serialize)]
struct ReportJson<'a> {
    scenario: &'a str,
    description: &'a str,
    /// Every goal met and no shape through another.
    reached: bool,
    /// Every task within its tolerance (penetration aside).
    goals_met: bool,
    /// What is wrong with the gesture as a whole (penetration, a start in collision).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    why: Vec<WhyJson<'a>>,
    within_limits: bool,
    /// The posture stopped moving (|dq/dσ| < 1e-11) at every deadline.
    posture_settled: bool,
    /// The former name of `posture_settled`, kept for existing scripts.
    converged: bool,
    /// What the scenario probably did not mean (scenarios/README.md lists the kinds).
    warnings: Vec<WarningJson<'a>>,
    final_time_s: f64,
    max_limit_violation_rad: f64,
    gates: &'a [String],
    tasks: Vec<TaskJson<'a>>,
    bodies: Vec<BodyJson<'a>>,
    /// Only when a body has rate limits.
    #[serde(skip_serializing_if = "Option::is_none")]
    timing: Option<TimingJson<'a>>,
    /// Each balance task's centre of mass and zero-moment point (only with balance tasks).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    balance: Vec<BalanceJson<'a>>,
    /// Each tool handed between bodies (only with hand-overs).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    handovers: Vec<HandOverJson<'a>>,
    stats: StatsJson,
}

/// A tool handed between bodies (crate::HandOver).
#[derive(Serialize)]
struct HandOverJson<'a> {
    tool: &'a str,
    from: &'a str,
    to: &'a str,
    t_s: f64,
    /// How far apart the two bodies' copies of the tool's frame were then.
    gap_m: f64,
    turn_deg: f64,
}

/// A balance task over the record (crate::BalanceMeasure).
#[derive(Serialize)]
struct BalanceJson<'a> {
    body: &'a str,
    task: &'a str,
    /// The least clearance inside the support polygon of the centre of mass's projection, and
    /// of the zero-moment point (m; negative: outside), and when the latter was least.
    com_clearance_m: f64,
    zmp_clearance_m: f64,
    zmp_at_s: f64,
    /// How much longer the gates must be for the zero-moment point to stay inside.
    slower_by: f64,
}

fn whys(w: &[crate::Why]) -> Vec<WhyJson<'_>> {
    w.iter().map(|w| WhyJson { kind: w.kind, message: &w.message }).collect()
}

fn report<'a>(scenario: &'a str, run: &'a ScenarioRun) -> ReportJson<'a> {
    let r = &run.outcome.report;
    let (gates, clearance) = (&run.annotations.gate_names, &run.clearance);
    ReportJson {
        scenario,
        description: &run.annotations.description,
        reached: run.verdict.reached,
        goals_met: r.reached,
        why: whys(&run.verdict.gesture),
        within_limits: r.within_limits,
        posture_settled: r.converged,
        converged: r.converged,
        warnings: run
            .annotations
            .warnings
            .iter()
            .map(|w| WarningJson { kind: w.kind, key: &w.key, line: w.line, message: &w.message })
            .collect(),
        final_time_s: r.final_time,
        max_limit_violation_rad: r.max_limit_violation(),
        gates,
        tasks: r
            .tasks
            .iter()
            .zip(&run.verdict.tasks)
            .map(|(t, why)| TaskJson {
                body: &t.body,
                field: &t.field,
                kind: kind_str(t.kind),
                error_unit: error_unit(t.kind),
                error: t.error,
                error_deg: (t.kind == TaskKind::Pose).then(|| t.error.to_degrees()),
                tolerance: t.tolerance,
                reached: t.reached,
                why: whys(why),
                value: t.value.into(),
                goal: t.goal.into(),
                at_s: t.at,
            })
            .collect(),
        bodies: r
            .bodies
            .iter()
            .map(|b| BodyJson {
                name: &b.name,
                joint_names: &b.joint_names,
                record_columns: (0..b.joint_names.len()).map(|j| joint_column(&b.name, j)).collect(),
                q_rad: &b.q,
                limit_margins_rad: &b.limit_margins,
                min_limit_margin_rad: b.min_limit_margin,
                worst_limit_violation_rad: b.worst_limit_violation,
                rate_limits: b
                    .limit_use
                    .iter()
                    .map(|u| LimitUseJson {
                        kind: u.kind.name(),
                        peak_over_limit: &u.ratio,
                        peak: &u.peak,
                        peak_t_s: &u.at,
                    })
                    .collect(),
                speed_ceiling_s: b.speed_ceiling.map(|(a, b)| [a, b]),
                clearance: clearance.iter().find(|c| c.body == b.name).and_then(ClearanceJson::of),
            })
            .collect(),
        timing: r.timing.as_ref().map(|t| TimingJson {
            asked_s: t.asked_s,
            duration_s: t.duration_s,
            late_s: t.late_s,
            earliest_s: t.earliest_s,
            stretch: t.stretch,
            limits_kept: t.limits_kept,
            bound_by: t.bound_by.as_ref().map(|b| BoundJson {
                body: &b.body,
                joint: &b.joint,
                kind: b.kind.name(),
                stretch: b.stretch,
            }),
            attempts: t.attempts,
        }),
        balance: run
            .balance
            .iter()
            .map(|b| BalanceJson {
                body: &b.body,
                task: &b.task,
                com_clearance_m: b.com_clearance,
                zmp_clearance_m: b.zmp_clearance,
                zmp_at_s: b.zmp_at,
                slower_by: b.slower_by,
            })
            .collect(),
        handovers: run
            .handovers
            .iter()
            .map(|h| HandOverJson {
                tool: &h.tool,
                from: &h.from,
                to: &h.to,
                t_s: h.t,
                gap_m: h.gap,
                turn_deg: h.turn.to_degrees(),
            })
            .collect(),
        stats: StatsJson {
            evaluations: r.stats.evaluations,
            stiffness_evaluations: r.stats.stiffness_evaluations,
            steps: r.stats.steps,
            rejected: r.stats.rejected,
            record_evaluations: r.stats.record_evaluations,
        },
    }
}

/// `report.json`: the report with units in the key names. `scenario` is what its `scenario`
/// key says (`pmp run` puts the file's path there).
pub fn report_json(scenario: &str, run: &ScenarioRun) -> String {
    let mut text = serde_json::to_string_pretty(&report(scenario, run)).expect("plain data serialises");
    text.push('\n');
    text
}

/// [`report_json`] as a JSON value.
pub fn report_value(scenario: &str, run: &ScenarioRun) -> serde_json::Value {
    serde_json::to_value(report(scenario, run)).expect("plain data serialises")
}

/// record.csv's column of joint `j` (0-based) of body `body`: `BODY.q1_rad`, …
fn joint_column(body: &str, j: usize) -> String {
    format!("{body}.q{}_rad", j + 1)
}

/// The record as a table: the column names of record.csv and its columns, `None` for an empty
/// cell (a task's trace missing from a sample, a clearance not measured there).
fn table(record: &Record, gates: &[String], clearance: &[BodyClearance]) -> (Vec<String>, Vec<Vec<Option<f64>>>) {
    let mut head: Vec<String> = vec!["t_s".into()];
    head.extend(gates.iter().map(|g| format!("gamma.{g}_1/s")));
    let Some(first) = record.samples.first() else { return (head, Vec::new()) };
    for (b, name) in record.bodies.iter().enumerate() {
        head.extend((0..first.bodies[b].q.len()).map(|j| joint_column(name, j)));
    }
    for (f, info) in record.fields.iter().enumerate() {
        let id = format!("{}.{}", info.body, info.name);
        if let Some(task) = first.tasks[f].task {
            let (u, v) = match task.kind {
                TaskKind::Position => ("m", "m/s"),
                TaskKind::Pose => ("1", "1/s"), // Rodrigues vector tan(θ/2)·u: no unit
                TaskKind::Other => ("", ""),
            };
            for what in ["value", "target"] {
                head.extend(["x", "y", "z"].iter().map(|c| format!("{id}.{what}_{c}_{u}")));
            }
            head.push(format!("{id}.error_{}", error_unit(task.kind)));
            if first.tasks[f].velocity.is_some() {
                head.push(format!("{id}.speed_{v}"));
            }
        }
        head.push(format!("{id}.torque_norm"));
    }
    head.extend(clearance.iter().map(|c| format!("{}.clearance_m", c.body)));
    let mut columns: Vec<Vec<Option<f64>>> = vec![Vec::with_capacity(record.samples.len()); head.len()];
    let mut row: Vec<Option<f64>> = Vec::with_capacity(head.len());
    for (k, s) in record.samples.iter().enumerate() {
        row.clear();
        row.push(Some(s.t));
        row.extend(s.gamma.iter().copied().map(Some));
        for b in &s.bodies {
            row.extend(b.q.iter().copied().map(Some));
        }
        for (f, trace) in s.tasks.iter().enumerate() {
            if first.tasks[f].task.is_some() {
                match trace.task {
                    Some(task) => {
                        row.extend(task.value.iter().chain(task.moving_target.iter()).copied().map(Some));
                        row.push(Some(task.error));
                    }
                    None => row.extend(std::iter::repeat_n(None, 7)),
                }
                if first.tasks[f].velocity.is_some() {
                    row.push(trace.velocity.map(|v| v.norm()));
                }
            }
            row.push(Some(trace.torque_norm));
        }
        row.extend(clearance.iter().map(|c| c.samples[k]));
        for (column, cell) in columns.iter_mut().zip(&row) {
            column.push(*cell);
        }
    }
    (head, columns)
}

/// `record.csv`: `t_s`, Γ per gate, q per body and joint, each task's value, moving target,
/// error and speed, each field's torque norm, and each body's smallest clearance when the
/// scenario measures it. Numbers are written shortest-exact (they parse back to the same
/// `f64`); an empty cell is a value missing from that sample.
pub fn record_csv(record: &Record, gates: &[String], clearance: &[BodyClearance]) -> String {
    let (head, columns) = table(record, gates, clearance);
    let mut out = head.join(",");
    out.push('\n');
    let rows = columns.first().map_or(0, Vec::len);
    let mut row: Vec<String> = Vec::with_capacity(columns.len());
    for k in 0..rows {
        row.clear();
        row.extend(columns.iter().map(|c| c[k].map(|v| v.to_string()).unwrap_or_default()));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

/// The columns of [`record_csv`], with its headers and in its order; an empty cell is NaN.
pub fn record_columns(record: &Record, gates: &[String], clearance: &[BodyClearance]) -> Vec<(String, Vec<f64>)> {
    let (head, columns) = table(record, gates, clearance);
    if columns.is_empty() {
        // No samples: the header still names the time and the gates.
        return head.into_iter().map(|h| (h, Vec::new())).collect();
    }
    head.into_iter().zip(columns).map(|(h, c)| (h, c.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())).collect()
}

/// The data files of a run.
impl ScenarioRun {
    /// report.json's text; `scenario` is what its `scenario` key says (`pmp run`: the file).
    pub fn report_json(&self, scenario: &str) -> String {
        report_json(scenario, self)
    }

    /// report.json as a JSON value.
    pub fn report_value(&self, scenario: &str) -> serde_json::Value {
        report_value(scenario, self)
    }

    /// record.csv's text.
    pub fn record_csv(&self) -> String {
        record_csv(&self.outcome.record, &self.annotations.gate_names, &self.clearance)
    }

    /// record.csv's columns: its headers, in its order, with NaN for an empty cell.
    pub fn record_columns(&self) -> Vec<(String, Vec<f64>)> {
        record_columns(&self.outcome.record, &self.annotations.gate_names, &self.clearance)
    }
}
