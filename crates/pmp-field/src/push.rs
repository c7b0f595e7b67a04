//! [`Push`]: what the goals add on one body beyond the constraints' pace, as a constraint near
//! its limit takes its share out of it ([`Field::yield_push`](crate::Field::yield_push)).

/// The goals' push on one body: Σ (Γ − ξ̇) τ over its goals, the part of their torques that
/// Γ adds beyond the pace ξ̇ of the paced constraints, before the compliance C spreads it.
///
/// A paced constraint near its limit cannot resist it as Γ diverges at the deadline (its own
/// torques are paced, Γ grows without bound). So each such constraint removes from the push
/// the component that would close its clearance, in proportion to its hold: the push then
/// slides along the constraint (a reach goes round an obstacle, a whole body keeps reaching
/// along its balance boundary) and presses into it only at the constraints' pace, where Eq. 11's
/// balance between them holds.
pub struct Push<'a> {
    torque: &'a mut [f64],
    compliance: &'a dyn Fn(&[f64], &mut [f64]),
    /// C·g for the direction being yielded along, and a unit vector for a joint's.
    cg: &'a mut [f64],
    unit: &'a mut [f64],
    taken: f64,
}

impl<'a> Push<'a> {
    /// A push of `torque` on a body whose compliance applies as `compliance(v, out)`: out = C·v
    /// (C symmetric positive definite). `cg` and `unit` are scratch of the body's DoF, `unit`
    /// all zeros (it is left so).
    pub fn new(
        torque: &'a mut [f64],
        compliance: &'a dyn Fn(&[f64], &mut [f64]),
        cg: &'a mut [f64],
        unit: &'a mut [f64],
    ) -> Self {
        Self { torque, compliance, cg, unit, taken: 0.0 }
    }

    /// The squared size of what the yields took out of this push: Σ |removed|².
    pub fn taken(&self) -> f64 {
        self.taken
    }

    /// Yields to a constraint whose clearance grows along the joint-space gradient `g` (the
    /// direction its own torques push): where the push's flow C·p closes the clearance
    /// (gᵀ C p < 0), p −= hold · (gᵀ C p / gᵀ C g) · g, which at `hold` = 1 leaves the flow
    /// tangent to the constraint (gᵀ C p = 0). A push that opens the clearance is left whole.
    pub fn yield_along(&mut self, g: &[f64], hold: f64) {
        if hold <= 0.0 {
            return;
        }
        (self.compliance)(g, self.cg);
        let rate: f64 = self.cg.iter().zip(self.torque.iter()).map(|(c, p)| c * p).sum();
        let norm: f64 = self.cg.iter().zip(g).map(|(c, g)| c * g).sum();
        if rate < 0.0 && norm > 0.0 && norm.is_finite() {
            let a = hold.min(1.0) * rate / norm;
            self.taken += a * a * g.iter().map(|g| g * g).sum::<f64>();
            self.torque.iter_mut().zip(g).for_each(|(p, g)| *p -= a * g);
        }
    }

    /// Yields to a limit of joint variable `i`: its clearance grows with qᵢ (a lower limit) if
    /// `grows_with_q`, else as qᵢ falls (an upper one). [`yield_along`](Self::yield_along) with
    /// g = ±eᵢ.
    pub fn yield_joint(&mut self, i: usize, grows_with_q: bool, hold: f64) {
        if hold <= 0.0 || i >= self.unit.len() {
            return;
        }
        self.unit[i] = if grows_with_q { 1.0 } else { -1.0 };
        let unit = std::mem::take(&mut self.unit);
        self.yield_along(unit, hold);
        unit[i] = 0.0;
        self.unit = unit;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity(v: &[f64], out: &mut [f64]) {
        out.copy_from_slice(v);
    }

    /// C = diag(1, 4): the push's flow along g after yielding in full is tangent in C's metric.
    #[test]
    fn a_full_yield_leaves_the_flow_tangent_to_the_constraint() {
        let c = |v: &[f64], out: &mut [f64]| {
            out[0] = v[0];
            out[1] = 4.0 * v[1];
        };
        let (mut torque, mut cg, mut unit) = ([-1.0, -0.5], [0.0; 2], [0.0; 2]);
        let g = [1.0, 1.0];
        Push::new(&mut torque, &c, &mut cg, &mut unit).yield_along(&g, 1.0);
        let mut flow = [0.0; 2];
        c(&torque, &mut flow);
        assert!((flow[0] * g[0] + flow[1] * g[1]).abs() < 1e-15, "{flow:?}");
        // Half a hold takes half the closing component: gᵀ C p halves.
        let mut half = [-1.0, -0.5];
        Push::new(&mut half, &c, &mut cg, &mut unit).yield_along(&g, 0.5);
        c(&half, &mut flow);
        assert!((flow[0] + flow[1] - 0.5 * (-1.0 - 2.0)).abs() < 1e-15, "{flow:?}");
    }

    #[test]
    fn a_push_that_opens_the_clearance_is_kept_whole() {
        let (mut torque, mut cg, mut unit) = ([0.3, -0.2, 1.0], [0.0; 3], [0.0; 3]);
        Push::new(&mut torque, &identity, &mut cg, &mut unit).yield_along(&[1.0, 0.0, 0.0], 1.0);
        assert_eq!(torque, [0.3, -0.2, 1.0]);
        // An upper limit on joint 1 (its clearance grows as q₁ falls): the push −0.2 opens it.
        let mut push = Push::new(&mut torque, &identity, &mut cg, &mut unit);
        push.yield_joint(1, false, 1.0);
        push.yield_joint(2, false, 1.0);
        assert_eq!(torque, [0.3, -0.2, 0.0], "the push on joint 2 closed its upper limit");
        assert_eq!(unit, [0.0; 3], "the scratch unit vector is left zero");
    }
}
