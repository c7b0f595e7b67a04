//! Overt execution with feedback: each control tick takes the robot's measured joints and
//! returns the commanded q, q̇, q̈ for the end of the tick, with the rate limits kept.
//!
//! The internal model (the simulation) runs the gesture timed to the bodies' limits
//! ([`Simulation::fit`]). Where the measured posture departs from the model by more than
//! `follow_tolerance`, the model is pulled toward it by `pull` of the excess per tick: the
//! gesture then re-forms from where the robot really is, and the terminal attractor still lands
//! it on the goal at the deadline. The pull moves the model by at most
//! `pull·(|e| − follow_tolerance)` per tick and joint, and the command's rates are then clamped
//! to the velocity and acceleration limits (counted in [`Controller::clamped`]), so a robot that
//! lags or is pushed never makes the command jump.

use pmp_chain::OptionError;

use crate::{RunOptions, Simulation, SynergyError};

/// Options of a [`Controller`].
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerOptions {
    /// The control period (s).
    pub dt: f64,
    /// A measured joint farther than this from the model (rad, m) pulls the model toward it.
    pub follow_tolerance: f64,
    /// The fraction of the excess departure the model moves toward the measurement per tick,
    /// in (0, 1].
    pub pull: f64,
    /// How the gesture is timed to the limits ([`Simulation::fit`]).
    pub run: RunOptions,
}

impl Default for ControllerOptions {
    fn default() -> Self {
        Self { dt: 1e-3, follow_tolerance: 0.01, pull: 0.1, run: RunOptions::default() }
    }
}

impl ControllerOptions {
    /// Checks the period, the tolerance and the pull.
    pub fn validate(&self) -> Result<(), OptionError> {
        OptionError::positive("dt", self.dt)?;
        OptionError::non_negative("follow_tolerance", self.follow_tolerance)?;
        OptionError::require("pull", self.pull, self.pull > 0.0 && self.pull <= 1.0, "must be in (0, 1]")?;
        self.run.validate()
    }
}

/// A command for the end of a tick: every body's joints, in scene order.
#[derive(Debug, Clone, Copy)]
pub struct Command<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub qdd: &'a [f64],
}

/// A control loop around a gesture: see the module docs. Allocation-free per tick.
pub struct Controller {
    sim: Simulation,
    options: ControllerOptions,
    /// Per joint of the scene: velocity and acceleration limits (∞: none).
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    /// The model's posture (scratch), and the last command.
    model: Vec<f64>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    duration: f64,
    clamped: usize,
    pulled: usize,
}

impl Controller {
    /// A controller for `sim` (at its start), which is timed to its bodies' rate limits first.
    pub fn new(mut sim: Simulation, options: ControllerOptions) -> Result<Self, SynergyError> {
        options.validate()?;
        let timing = sim.fit(&options.run)?;
        let start = sim.time();
        let duration = match timing {
            Some(t) => t.duration_s,
            None => sim.default_end()? - start,
        };
        let (mut velocity, mut acceleration, mut q) = (Vec::new(), Vec::new(), Vec::new());
        for (i, b) in sim.scene().bodies().iter().enumerate() {
            let n = b.model.dof();
            let free = |l: Option<&Vec<f64>>| l.cloned().unwrap_or_else(|| vec![f64::INFINITY; n]);
            velocity.extend(free(b.limits.velocity.as_ref()));
            acceleration.extend(free(b.limits.acceleration.as_ref()));
            q.extend_from_slice(sim.q(i));
        }
        let m = q.len();
        Ok(Self {
            sim,
            options,
            velocity,
            acceleration,
            model: q.clone(),
            q,
            qd: vec![0.0; m],
            qdd: vec![0.0; m],
            duration,
            clamped: 0,
            pulled: 0,
        })
    }

    /// One tick: `measured` joints (every body's, in scene order; `measured_qd` is accepted for
    /// symmetry with a robot's state and not needed). Returns the command for the end of the
    /// tick. Errors: a measurement of the wrong length or not finite, a failed step.
    pub fn tick(&mut self, measured: &[f64], measured_qd: Option<&[f64]>) -> Result<Command<'_>, SynergyError> {
        let m = self.q.len();
        for values in std::iter::once(measured).chain(measured_qd) {
            if values.len() != m {
                return Err(OptionError {
                    name: "measured",
                    value: values.len() as f64,
                    reason: "needs one value per joint of the scene",
                }
                .into());
            }
            if let Some(x) = values.iter().find(|x| !x.is_finite()) {
                return Err(OptionError { name: "measured", value: *x, reason: "must be finite" }.into());
            }
        }
        let (tolerance, pull, dt) = (self.options.follow_tolerance, self.options.pull, self.options.dt);
        let mut pulled = false;
        let mut offset = 0;
        for b in 0..self.sim.scene().bodies().len() {
            let q = self.sim.q(b);
            let n = q.len();
            let model = &mut self.model[offset..offset + n];
            model.copy_from_slice(q);
            for (x, &y) in model.iter_mut().zip(&measured[offset..offset + n]) {
                let e = y - *x;
                if e.abs() > tolerance {
                    *x += pull * (e - tolerance.copysign(e));
                    pulled = true;
                }
            }
            if pulled {
                self.sim.set_q(b, &self.model[offset..offset + n])?;
            }
            offset += n;
        }
        self.pulled += usize::from(pulled);
        self.sim.step(dt)?;
        let mut offset = 0;
        for b in 0..self.sim.scene().bodies().len() {
            let q = self.sim.q(b);
            self.model[offset..offset + q.len()].copy_from_slice(q);
            offset += q.len();
        }
        let mut clamped = false;
        for j in 0..m {
            let (v_max, a_max) = (self.velocity[j], self.acceleration[j]);
            let mut v = (self.model[j] - self.q[j]) / dt;
            let v_kept = v.clamp(-v_max, v_max);
            let a = ((v_kept - self.qd[j]) / dt).clamp(-a_max, a_max);
            v = self.qd[j] + a * dt;
            if v != (self.model[j] - self.q[j]) / dt {
                clamped = true;
            }
            self.q[j] += v * dt;
            self.qdd[j] = a;
            self.qd[j] = v;
        }
        self.clamped += usize::from(clamped);
        Ok(Command { q: &self.q, qd: &self.qd, qdd: &self.qdd })
    }

    /// The gesture's time (s).
    pub fn time(&self) -> f64 {
        self.sim.time()
    }

    /// The gesture's span as timed to the limits (s): ticking past it holds the posture.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Ticks whose command had its rates clamped to the limits (the model had been pulled, or
    /// moved faster than the plan).
    pub fn clamped(&self) -> usize {
        self.clamped
    }

    /// Ticks on which the measurement pulled the model.
    pub fn pulled(&self) -> usize {
        self.pulled
    }

    /// The internal model.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }
}
