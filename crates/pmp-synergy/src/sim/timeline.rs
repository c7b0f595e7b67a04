//! The gesture's timeline: gate events, the independent variable of each stretch between them
//! (t, or a gate's progress σ), and the changes scheduled on the way (goals, shapes carried).

use pmp_chain::{FrameId, OptionError};
use pmp_field::{Clock, GateId, Goal, Side};

use super::warp::{Clocked, Warp};
use super::{Method, Run, Simulation};
use crate::{BodyId, FieldId, Gate, SynergyError};

/// A deadline segment ends at the latest this fraction of the gate's duration before the
/// deadline (σ ≈ 39, every target within e^(−39·K₁/B) of its goal). A slow mode that keeps the
/// tasks moving, such as a joint-limit barrier balancing the attractor on the same terminal
/// gate, still moves the posture visibly near the end (6° over Fig. 8's last 2 %, Eq. 11 as
/// written): that is the ideal flow's squeeze of the mode into the last instant, which no
/// horizon removes without a halt. Gating the barrier by a bounded gate does
/// (`pmp::figures::fig8_reach`).
const DEADLINE_HORIZON: f64 = 1e-6;

/// The independent variable of a stretch of integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Mode {
    /// Independent variable t.
    Time,
    /// Independent variable σ of gate g*.
    Gate(usize),
}

/// A stretch of integration in `mode` from x0 to x1. `deadline`: x1 is a gate's deadline
/// horizon, and the stretch may end earlier once the posture has settled.
#[derive(Debug, Clone, Copy)]
pub(super) struct Segment {
    pub mode: Mode,
    pub x0: f64,
    pub x1: f64,
    pub deadline: bool,
}

/// How a change of goal in mid-gesture is timed ([`Simulation::retarget`]). In both, the task's
/// moving target continues from its current value and velocity, so the hand speed does not jump.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Retiming {
    /// The gesture still ends at the deadline of the task's gate.
    KeepDeadline,
    /// The task's gate is re-timed to close `duration` seconds from now, with Γ continuous
    /// ([`Gate::retimed`]). Every field bound to that gate follows the new time course (range
    /// of motion, other tasks sharing it): give a task its own gate to re-time it alone.
    NewGate { duration: f64 },
}

/// A change waiting for its time.
#[derive(Clone)]
pub(super) struct Scheduled {
    pub t: f64,
    pub change: Change,
}

/// What changes in mid-gesture.
#[derive(Clone)]
pub(super) enum Change {
    /// A task's goal ([`Simulation::retarget`]).
    Goal { field: FieldId, goal: Goal, timing: Retiming },
    /// A body takes up or puts down its shapes on a frame ([`Simulation::carry`]).
    Carry { body: BodyId, frame: FrameId, carried: bool },
}

/// Where a gate's deadline segment ends: `DEADLINE_HORIZON` of its course before the deadline
/// (`None` for a constant gate).
pub(super) fn deadline_horizon(gate: Clocked) -> Option<f64> {
    let g = gate.gate;
    g.end().map(|e| gate.warp.t(e - DEADLINE_HORIZON * (e - g.start())))
}

/// Every gate's start and deadline, sorted, without repeats (into `events`, whose capacity
/// holds two per gate: no allocation).
pub(super) fn gate_events(gates: &[Gate], warp: &Warp, events: &mut Vec<f64>) {
    events.clear();
    events.extend(gates.iter().map(|gate| Clocked { gate, warp }).flat_map(|g| [Some(g.start()), g.end()]).flatten());
    events.sort_unstable_by(f64::total_cmp);
    events.dedup();
}

impl Simulation {
    /// Changes the goal of the task served by `field` now (from a control loop, between
    /// [`step`](Self::step)s): its moving target continues from its current value and velocity
    /// toward `goal` ([`Goal::Point`] or [`Goal::Path`] for a position task, [`Goal::Rotation`]
    /// for a pose task), timed by `timing`. The posture and the hand speed are continuous. No
    /// allocation (a [`Goal::Path`] is allocated by the caller).
    ///
    /// Errors: an unknown field, a field without a goal, a goal of the wrong kind or not
    /// finite, a gate that has already closed (the gesture is over: start a new one), a
    /// [`Retiming::NewGate`] duration that is not positive or too long for the gate to slow
    /// down to without a jump in speed ([`GateError::TooLong`](crate::GateError::TooLong)).
    pub fn retarget(&mut self, field: FieldId, goal: Goal, timing: Retiming) -> Result<(), SynergyError> {
        let flow = &mut self.flow;
        let t = flow.t;
        let binding = flow.scene.bindings.get(field.0).ok_or(SynergyError::UnknownField(field.0))?;
        let g = binding.gate;
        let name = || binding.field.name().to_owned();
        let gate = flow.scene.gates[g];
        if let Some(closed) = flow.clocked(g).end().filter(|&end| t >= end) {
            return Err(SynergyError::GateClosed { field: name(), t, closed });
        }
        if let Retiming::NewGate { duration } = timing {
            // In the gates' own time: the span of gesture time the real `duration` covers.
            let s = flow.warp.s(t);
            let retimed = gate.retimed(s, flow.warp.s(t + duration) - s).map_err(|source| SynergyError::Retime {
                field: name(),
                t,
                source,
            })?;
            flow.scene.gates[g] = retimed;
            gate_events(&flow.scene.gates, &flow.warp, &mut self.events);
        }
        for (gamma, gate) in self.gamma_now.iter_mut().zip(&flow.scene.gates) {
            *gamma = Clocked { gate, warp: &flow.warp }.gamma(t);
        }
        // σ is the integrator's own (Euler's saturated one included), never recomputed here.
        let clock = Clock { t, sigma: &flow.sigma };
        let binding = &mut flow.scene.bindings[field.0];
        binding.field.retarget(&clock, &self.gamma_now, GateId(g), &goal).map_err(|e| SynergyError::Field {
            body: flow.scene.bodies[binding.body].name.clone(),
            field: binding.field.name().to_owned(),
            source: e,
        })
    }

    /// Changes the goal of `field` at time `t` (≥ now), during a later [`step`](Self::step) or
    /// [`run`](Self::run): the integration stops at `t`, applies [`retarget`](Self::retarget)
    /// and goes on. Scenario events use it. Its errors come from the step or run that reaches
    /// `t`; the field and the time are checked now.
    pub fn schedule(&mut self, t: f64, field: FieldId, goal: Goal, timing: Retiming) -> Result<(), SynergyError> {
        OptionError::require("t", t, t.is_finite() && t >= self.flow.t, "must be finite and not before now")?;
        if field.0 >= self.flow.scene.bindings.len() {
            return Err(SynergyError::UnknownField(field.0));
        }
        self.schedule_change(t, Change::Goal { field, goal, timing });
        Ok(())
    }

    /// Takes up (`carried`) or puts down now the shapes that `body`'s fields keep on `frame`:
    /// a tool picked up, let go of, or handed over from one body to another (one puts its
    /// copy of the tool's frame down, the other takes its own up, at the same instant). A
    /// shape put down is skipped by its obstacle, self- and body–body collision fields until
    /// taken up again; every shape is carried as built, and a gesture run again from its start
    /// carries them all again ([`Field::carry`](pmp_field::Field::carry)). Returns how many
    /// fields changed. Each one gets a fresh workspace, which is the only allocation.
    ///
    /// Errors: an unknown body, a frame not in its model.
    pub fn carry(&mut self, body: BodyId, frame: FrameId, carried: bool) -> Result<usize, SynergyError> {
        self.check_frame(body, frame)?;
        let flow = &mut self.flow;
        let mut changed = 0;
        for (binding, work) in flow.scene.bindings.iter_mut().zip(flow.work.iter_mut()) {
            if binding.body == body.0 && binding.field.carry(frame, carried) {
                *work = binding.field.make_work(&flow.scene.bodies[body.0].model);
                changed += 1;
            }
        }
        for (c, work) in flow.scene.couplings.iter_mut().zip(flow.coupling_work.iter_mut()) {
            let sides = [(c.a == body.0).then_some(Side::A), (c.b == body.0).then_some(Side::B)];
            let mut any = false;
            for side in sides.into_iter().flatten() {
                any |= c.field.carry(side, frame, carried);
            }
            if any {
                let (a, b) = (&flow.scene.bodies[c.a].model, &flow.scene.bodies[c.b].model);
                *work = c.field.make_work(a, b);
                changed += 1;
            }
        }
        Ok(changed)
    }

    /// [`carry`](Self::carry) at time `t` (≥ now), during a later [`step`](Self::step) or
    /// [`run`](Self::run), as [`schedule`](Self::schedule) does for a change of goal (a gesture
    /// run again re-times it with the gates). The body and the frame are checked now.
    pub fn schedule_carry(&mut self, t: f64, body: BodyId, frame: FrameId, carried: bool) -> Result<(), SynergyError> {
        OptionError::require("t", t, t.is_finite() && t >= self.flow.t, "must be finite and not before now")?;
        self.check_frame(body, frame)?;
        self.schedule_change(t, Change::Carry { body, frame, carried });
        Ok(())
    }

    /// `body` is in the scene and `frame` in its model.
    fn check_frame(&self, body: BodyId, frame: FrameId) -> Result<(), SynergyError> {
        let b = self.flow.scene.bodies.get(body.0).ok_or(SynergyError::UnknownBody(body.0))?;
        if frame.index() >= b.model.frames().len() {
            let source = pmp_chain::ChainError::UnknownFrame(format!("#{}", frame.index()));
            return Err(SynergyError::Body { body: b.name.clone(), source });
        }
        Ok(())
    }

    /// Queues `change` at `t`, after any already queued at the same instant; a change queued
    /// before the gesture starts is part of it as built, and is queued again when it runs again.
    fn schedule_change(&mut self, t: f64, change: Change) {
        let change = Scheduled { t, change };
        if self.at_origin() {
            // Part of the gesture as built: run again with it when re-timed.
            let at = self.origin.scheduled.partition_point(|s| s.t <= t);
            self.origin.scheduled.insert(at, change.clone());
        }
        let at = self.scheduled.partition_point(|s| s.t <= t);
        self.scheduled.insert(at, change);
    }

    /// Advances to time `until`, applying the changes scheduled on the way.
    pub(super) fn advance_to(&mut self, run: &mut Run, until: f64) -> Result<(), SynergyError> {
        while self.scheduled.first().is_some_and(|s| s.t <= until) {
            let next = self.scheduled.remove(0);
            if next.t > self.flow.t {
                self.advance_through_gates(run, next.t)?;
            }
            match next.change {
                Change::Goal { field, goal, timing } => self.retarget(field, goal, timing)?,
                Change::Carry { body, frame, carried } => {
                    self.carry(body, frame, carried)?;
                }
            }
        }
        self.advance_through_gates(run, until)
    }

    /// Advances to time `until` through the gate events.
    fn advance_through_gates(&mut self, run: &mut Run, until: f64) -> Result<(), SynergyError> {
        let flow = &mut self.flow;
        match &mut self.method {
            Method::Euler(euler) => {
                // Count the steps instead of accumulating t (1e4 additions of 1e-4 fall short
                // of 1 and would add a spurious tiny step).
                let (start, dt) = (flow.t, euler.dt);
                let steps = ((until - start) / dt * (1.0 - 1e-12)).ceil().max(0.0) as usize;
                // Tasks close only at gate events: look for them only on a step that crosses one
                // (the events do not change within this call: a retiming comes between calls).
                let next_event = |t: f64| self.events.iter().copied().find(|&e| e > t).unwrap_or(f64::INFINITY);
                let mut next = next_event(flow.t);
                for k in 0..steps {
                    let h = (start + (k + 1) as f64 * dt).min(until) - flow.t;
                    run.poll(flow.t)?;
                    euler.step(flow, run, h)?;
                    if flow.t >= next {
                        flow.note_closed()?;
                        next = next_event(flow.t);
                    }
                }
                Ok(())
            }
            Method::Adaptive(ros) => {
                while flow.t < until {
                    let t = flow.t;
                    let next = self.events.iter().copied().find(|&e| e > t).unwrap_or(f64::INFINITY);
                    let seg_end = next.min(until);
                    let scene = &flow.scene;
                    let clocked = |g: usize| Clocked { gate: &scene.gates[g], warp: &flow.warp };
                    let open = |gate: usize| {
                        let g = clocked(gate);
                        g.start() <= t && g.end().is_none_or(|e| e > t)
                    };
                    let moving =
                        scene.bindings.iter().any(|b| open(b.gate)) || scene.couplings.iter().any(|c| open(c.gate));
                    if !moving {
                        if seg_end == f64::INFINITY {
                            flow.t = until;
                            break;
                        }
                        flow.set_clock(Mode::Time, seg_end);
                        run.hold(flow, seg_end)?;
                        continue;
                    }
                    // The gate whose deadline ends this segment, if it may serve as the clock:
                    // Γ_g/Γ_g* must stay bounded on the segment.
                    let lead =
                        (0..scene.gates.len()).map(clocked).position(|g| g.end() == Some(next) && g.start() <= t);
                    let clock_ok = lead.is_some_and(|star| {
                        let gs = clocked(star);
                        gs.gamma(t) > 0.0
                            || (0..scene.gates.len()).map(clocked).all(|g| {
                                // A constant gate already open weighs Γ/Γ* → ∞ while Γ* rises
                                // from 0 (0/0 at the start itself).
                                let constant_open = g.end().is_none() && g.start() <= t;
                                !constant_open && (g.gamma(t) == 0.0 || g.start() >= gs.start())
                            })
                    });
                    match lead {
                        Some(star) if clock_ok => {
                            let gs = clocked(star);
                            let s0 = gs.sigma(t);
                            let deadline = seg_end >= next;
                            let s1 = if deadline {
                                let end = deadline_horizon(gs).unwrap_or(next);
                                gs.sigma(end).max(s0)
                            } else {
                                gs.sigma(seg_end)
                            };
                            let segment = Segment { mode: Mode::Gate(star), x0: s0, x1: s1, deadline };
                            ros.integrate_segment(flow, run, segment)?;
                            if deadline {
                                flow.set_clock(Mode::Time, next);
                                run.hold(flow, next)?;
                                flow.note_closed()?;
                            } else {
                                // t(σ(seg_end)) may round one ulp short of seg_end: pin it, or
                                // the loop would restart an empty segment forever.
                                flow.set_clock(Mode::Time, seg_end);
                            }
                        }
                        Some(_) => {
                            let mid = 0.5 * (t + next);
                            let segment = Segment { mode: Mode::Time, x0: t, x1: mid.min(until), deadline: false };
                            ros.integrate_segment(flow, run, segment)?;
                        }
                        None => {
                            let end = if seg_end.is_finite() { seg_end } else { until };
                            let segment = Segment { mode: Mode::Time, x0: t, x1: end, deadline: false };
                            ros.integrate_segment(flow, run, segment)?;
                        }
                    }
                }
                Ok(())
            }
        }
    }
}
