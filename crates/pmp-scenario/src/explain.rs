//! Why a gesture fell short: every unmet goal of a run gets the reasons a user can act on, and
//! the gesture as a whole is judged (a hand on its goal through an obstacle is not "reached").
//!
//! The reasons are read off what the run measured, never guessed from the scenario alone: the
//! report's final errors and limit margins, the clearances at the deadline, the gates' deadlines
//! as run, and each frame's reach bound ([`Model::reach_bound`](pmp_chain::Model::reach_bound)).

use pmp_synergy::{Report, Simulation, TaskReport};

use crate::clearance::{BodyClearance, Closest};
use crate::{Annotations, BarrierNote};

/// One reason a goal was not met, or a fault of the whole gesture.
#[derive(Debug, Clone, PartialEq)]
pub struct Why {
    /// What kind of reason, as report.json spells it (scenarios/README.md lists them):
    /// `cut_short`, `beyond_reach`, `barrier_at_deadline`, `joint_limit`, `start_in_collision`,
    /// `other_goal`, `unexplained`; for the gesture, `penetration` and `start_in_collision`.
    pub kind: &'static str,
    /// The reason and what to change, in a sentence or two.
    pub message: String,
}

/// The judgement of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Every goal met its tolerance and no shape went through another: what the headline and
    /// report.json's `reached` say.
    pub reached: bool,
    /// Why each task of the report (same order) was not met; empty for a task that was.
    pub tasks: Vec<Vec<Why>>,
    /// What is wrong with the gesture as a whole (shapes penetrating, a start in collision).
    pub gesture: Vec<Why>,
}

/// A length (m) as a person reads it: 4 decimals, or 2 significant digits below 0.1 mm.
fn metres(x: f64) -> String {
    if x != 0.0 && x.abs() < 1e-4 { format!("{x:.1e} m") } else { format!("{x:.4} m") }
}

fn closest_text(c: &Closest) -> String {
    if c.distance < 0.0 {
        format!("link `{}` ends {} inside {} `{}`", c.link, metres(-c.distance), kind_noun(c.kind), c.other)
    } else {
        format!("link `{}` ends {} from {} `{}`", c.link, metres(c.distance), kind_noun(c.kind), c.other)
    }
}

fn kind_noun(kind: &str) -> &'static str {
    match kind {
        "obstacle" => "obstacle",
        "self" => "its own link",
        _ => "the other body's link",
    }
}

/// The verdict on a run: its report, its clearances, what the scenario said about its tasks.
pub(crate) fn judge(
    report: &Report,
    clearance: &[BodyClearance],
    notes: &Annotations,
    simulation: &Simulation,
) -> Verdict {
    let mut gesture = Vec::new();
    for c in clearance {
        let started_inside: Vec<&Closest> = c.first.iter().filter(|f| f.distance < 0.0).collect();
        for f in &started_inside {
            gesture.push(Why {
                kind: "start_in_collision",
                message: format!(
                    "body `{}` starts in collision: link `{}` is {} inside {} `{}` at t = 0; move the start \
                     posture (`q0_deg`) or the obstacle",
                    c.body,
                    f.link,
                    metres(-f.distance),
                    kind_noun(f.kind),
                    f.other
                ),
            });
        }
        if c.penetrations > 0
            && let Some(m) = &c.min
        {
            let guarded = notes.barriers.iter().find(|b| b.body == c.body && b.kind == m.kind);
            let advice = match (guarded, m.kind) {
                (Some(b), _) => format!(
                    ": the barrier `{}` gave way to the goals pushing through it (a goal inside or behind the \
                     shape, or beyond reach past it); move the goal, or raise the barrier's `k`",
                    b.task
                ),
                (None, "obstacle") => ": add an `obstacles` task for the body".to_owned(),
                (None, "self") => ": add a `self_collision` task for the body".to_owned(),
                (None, _) => ": add a `body_collision` task for the two bodies".to_owned(),
            };
            gesture.push(Why {
                kind: "penetration",
                message: format!(
                    "body `{}` went into {} `{}` in {} sample{} (link `{}`, {} deep at t = {:.3} s){advice}",
                    c.body,
                    kind_noun(m.kind),
                    m.other,
                    c.penetrations,
                    if c.penetrations == 1 { "" } else { "s" },
                    m.link,
                    metres(-m.distance),
                    m.t,
                ),
            });
        }
    }
    let tasks: Vec<Vec<Why>> = report
        .tasks
        .iter()
        .map(|t| if t.reached { Vec::new() } else { why(t, report, clearance, notes, simulation) })
        .collect();
    // A goal unmet with no reason of its own is held by another unmet goal of its body.
    let tasks: Vec<Vec<Why>> = tasks
        .iter()
        .enumerate()
        .map(|(i, whys)| {
            if whys.is_empty() || whys[0].kind != "unexplained" {
                return whys.clone();
            }
            let t = &report.tasks[i];
            let other =
                report.tasks.iter().zip(&tasks).find(|(o, w)| {
                    o.body == t.body && o.field != t.field && !w.is_empty() && w[0].kind != "unexplained"
                });
            match other {
                Some((o, w)) => vec![Why {
                    kind: "other_goal",
                    message: format!(
                        "the body's goal `{}` is not met either ({}): both pull on the same joints, and the posture \
                         settles between them; fix that one first",
                        o.field, w[0].kind
                    ),
                }],
                None => whys.clone(),
            }
        })
        .collect();
    Verdict { reached: report.reached && gesture.is_empty(), tasks, gesture }
}

/// Why task `t` (not met) fell short.
fn why(
    t: &TaskReport,
    report: &Report,
    clearance: &[BodyClearance],
    notes: &Annotations,
    sim: &Simulation,
) -> Vec<Why> {
    let mut out = Vec::new();
    let note = notes.tasks.iter().find(|n| n.body == t.body && n.field == t.field);
    // The run cut before the task's gate closed (times as the scenario gives them: rate limits
    // may stretch both alike).
    let end = note.and_then(|n| sim.scene().gates().get(n.gate).and_then(|g| g.end()).map(|e| (n.gate, e)));
    if let (Some((gate, end)), Some(until)) = (end, notes.duration)
        && until < end
    {
        let stretched = if (report.final_time - until).abs() > 1e-9 {
            format!(" (rate limits stretched it to {:.3} s)", report.final_time)
        } else {
            String::new()
        };
        return vec![Why {
            kind: "cut_short",
            message: format!(
                "the run stops at `duration = {until}` s{stretched}, before gate `{}` closes at {end} s: the gate \
                 never closed; remove `duration`, or make it at least {end}",
                notes.gate_names.get(gate).map_or("?", String::as_str),
            ),
        }];
    }
    // Beyond the chain's reach.
    if let Some(w) = note.and_then(|n| n.reach.as_ref()).and_then(|r| r.why_beyond(&t.goal)) {
        out.push(Why { kind: "beyond_reach", message: w });
    }
    let body_clearance = clearance.iter().find(|c| c.body == t.body);
    // Starting inside a shape: no barrier can push a link out.
    if let Some(c) = body_clearance
        && let Some(f) = c.first.iter().find(|f| f.distance < 0.0)
    {
        out.push(Why {
            kind: "start_in_collision",
            message: format!("the body starts in collision ({}), and barriers cannot push it out", closest_text(f)),
        });
    }
    // A barrier still inside its influence at the deadline.
    for b in notes.barriers.iter().filter(|b| b.body == t.body) {
        if let Some(why) = barrier_why(b, body_clearance) {
            out.push(why);
        }
    }
    // A joint held at its range by the range of motion.
    if let Some(rom) = notes.barriers.iter().find(|b| b.body == t.body && b.kind == "range_of_motion")
        && let Some(body) = report.bodies.iter().find(|b| b.name == t.body)
        && let Some(model) = sim.scene().bodies().iter().find(|b| b.name == t.body).map(|b| &b.model)
    {
        // Within its hold zone (3Δq of a limit, Δq = range/γ), the barrier stops the goals.
        let held: Vec<String> = body
            .limit_margins
            .iter()
            .zip(model.variables())
            .filter_map(|(m, v)| {
                let (m, l) = (m.as_ref()?, v.limits?);
                (*m < rom.reach * (l.upper - l.lower)).then(|| format!("`{}` ({:.2}° from it)", v.name, m.to_degrees()))
            })
            .collect();
        if !held.is_empty() {
            out.push(Why {
                kind: "joint_limit",
                message: format!(
                    "the range of motion holds {} at {} limit: {}; the goal needs {} past it: a goal the \
                     joints can reach, another start posture, or a wider range in the URDF",
                    if held.len() == 1 { "joint" } else { "joints" },
                    if held.len() == 1 { "its" } else { "their" },
                    held.join(", "),
                    if held.len() == 1 { "it" } else { "them" },
                ),
            });
        }
    }
    // The centre of mass held at the support polygon's edge by a balance task.
    for b in notes.barriers.iter().filter(|b| b.body == t.body) {
        if let Some(why) = balance_why(b, report, sim) {
            out.push(why);
        }
    }
    if out.is_empty() {
        let (error, unit) = match t.kind {
            pmp_field::TaskKind::Pose => (t.error.to_degrees(), "°"),
            _ => (t.error, " m"),
        };
        out.push(Why {
            kind: "unexplained",
            message: format!(
                "no cut, barrier, joint limit or reach explains it: the fields came to rest {error:.3e}{unit} from \
                 the goal (tolerance {:.1e}); a stiffer field (`k2`), a longer gate, or a looser tolerance",
                match t.kind {
                    pmp_field::TaskKind::Pose => t.tolerance.to_degrees(),
                    _ => t.tolerance,
                }
            ),
        });
    }
    out
}

/// The barrier `b`, if it holds the goal back at the deadline: a shared barrier whose influence
/// reaches the last sample's closest pair of its kind (its push grows with Γ, as the goal's
/// does), or a paced one within the last twentieth of its influence, where it stops the goals
/// from pushing the link in ([`Barrier::hold`](pmp_collide::Barrier::hold)).
/// A balance task holding the centre of mass within d₀/20 of its margin at the end (where the
/// goals' push toward the edge yields).
fn balance_why(b: &BarrierNote, report: &Report, sim: &Simulation) -> Option<Why> {
    let field = b.balance.as_ref()?;
    let q = &report.bodies.iter().find(|r| r.name == b.body)?.q;
    let model = &sim.scene().bodies().iter().find(|r| r.name == b.body)?.model;
    let mut data = pmp_chain::Data::new(model);
    data.update(model, q).ok()?;
    let c = pmp_chain::CenterOfMass::new(model).update(model, &data).ok()?;
    let clearance = field.clearance(&nalgebra::Vector2::new(c.x, c.y));
    (clearance < 0.05 * b.reach).then(|| Why {
        kind: "balance",
        message: format!(
            "the balance task `{}` holds the centre of mass {:.1} mm from the support polygon's edge less its {} m \
             margin: the goal needs the body to lean past its feet; a nearer goal, a wider stance, or a smaller margin",
            b.task,
            clearance * 1e3,
            field.margin()
        ),
    })
}

fn barrier_why(b: &BarrierNote, clearance: Option<&BodyClearance>) -> Option<Why> {
    let d0 = b.reach;
    let last = clearance?.last.iter().find(|c| c.kind == b.kind && c.distance < d0)?;
    let message = if b.shared {
        format!(
            "the {} barrier `{}` is gated \"shared\" and still pushes at the deadline: {}, inside its influence {d0} m, \
             and its push grows with Γ as the goal's does; remove `gating = \"shared\"` from {} (the paced default \
             fades it by the deadline), or make `influence` smaller than the clearance the goal leaves",
            b.kind,
            b.task,
            closest_text(last),
            b.key
        )
    } else if last.distance < HOLD_FRACTION * d0 {
        format!(
            "the {} barrier `{}` holds the goal back: {}, within {} of contact (a twentieth of its influence {d0} m), \
             where a barrier stops the goals pushing the link in; the goal is too close to it for this link: move \
             the goal away, or make `influence` in {} smaller",
            b.kind,
            b.task,
            closest_text(last),
            metres(HOLD_FRACTION * d0),
            b.key
        )
    } else {
        return None;
    };
    Some(Why { kind: "barrier_at_deadline", message })
}

/// A paced barrier holds the goals within this fraction of its influence of contact.
const HOLD_FRACTION: f64 = 0.05;
