//! [`CentreOfMassField`]: the whole body's centre of mass pulled over a point of the ground, a
//! posture of balance (the paper's §6, ref. [45]).

use nalgebra::{DMatrix, Matrix3, Matrix6xX, Vector2, Vector3};
use pmp_chain::Model;

use crate::balance::Work;
use crate::{Clock, Field, FieldError, FieldWork, Gating, State, StiffnessForms};

/// A spring on the ground projection of the whole model's centre of mass c̄ = (c_x, c_y) toward
/// a point p* of the ground (the base frame's x–y plane, z up): F = k (p* − c̄), horizontal,
/// τ = J_comᵀ F (Eq. 5 for every body in proportion to its mass), the gradient of
/// U = ½ k |p* − c̄|². Beside a [`BalanceField`](crate::BalanceField), whose barrier only acts
/// near the support polygon's edge, it keeps the weight centred over the feet while a reach
/// leans the body (p* = the polygon's centroid): the knees and hips take a share of the lean
/// early, and the body keeps room for the unexpected. A preference, not a goal: paced by
/// default, like the posture field.
#[derive(Debug, Clone, PartialEq)]
pub struct CentreOfMassField {
    name: String,
    point: Vector2<f64>,
    k: f64,
}

impl CentreOfMassField {
    /// A pull of stiffness `k` (N/m, positive) toward ground point `point` (base frame x, y, m).
    pub fn new(point: [f64; 2], k: f64) -> Result<Self, FieldError> {
        if !(point.iter().all(|v| v.is_finite()) && k.is_finite() && k > 0.0) {
            return Err(FieldError::Invalid {
                field: "centre_of_mass".into(),
                reason: format!("the point {point:?} must be finite and the gain {k} finite and > 0"),
            });
        }
        Ok(Self { name: "centre_of_mass".into(), point: Vector2::new(point[0], point[1]), k })
    }

    /// The same field under another name (for records and messages).
    pub fn named(mut self, name: &str) -> Self {
        name.clone_into(&mut self.name);
        self
    }

    /// The ground point it pulls toward.
    pub fn point(&self) -> Vector2<f64> {
        self.point
    }

    /// K = −∂F/∂c: k on the ground plane's two axes, nothing along z.
    fn ground_stiffness(&self) -> Matrix3<f64> {
        Matrix3::from_diagonal(&Vector3::new(self.k, self.k, 0.0))
    }

    fn work<'w>(&self, state: &State, work: &'w mut FieldWork) -> Result<&'w mut Work, FieldError> {
        Work::at(&self.name, state, work)
    }
}

impl Field for CentreOfMassField {
    fn name(&self) -> &str {
        &self.name
    }

    fn gating(&self) -> Gating {
        Gating::Paced
    }

    fn stiffness_forms(&self) -> StiffnessForms {
        StiffnessForms::Products
    }

    fn make_work(&self, model: &Model) -> FieldWork {
        Work::made(model)
    }

    fn add_torques(&self, state: &State, _: &Clock, work: &mut FieldWork, tau: &mut [f64]) -> Result<(), FieldError> {
        let w = self.work(state, work)?;
        let c = w.com.position();
        let force = Vector3::new(self.point.x - c.x, self.point.y - c.y, 0.0) * self.k;
        w.com.add_force_torques(state.model, state.data, &force, tau);
        Ok(())
    }

    /// Gauss–Newton: J_comᵀ K J_com with K = k on the ground plane's two axes.
    fn add_stiffness(
        &self,
        state: &State,
        _: &Clock,
        work: &mut FieldWork,
        _: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        let Ok(w) = self.work(state, work) else { return };
        w.add_stiffness(state, &self.ground_stiffness(), h);
    }

    fn add_stiffness_product(&self, state: &State, _: &Clock, work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        let Ok(w) = self.work(state, work) else { return };
        w.add_stiffness_product(state, &self.ground_stiffness(), v, out);
    }
}

#[cfg(test)]
mod tests {
    use pmp_chain::{CenterOfMass, Data};

    use super::*;
    use crate::balance::tests::stander;

    fn at<'a>(model: &'a Model, data: &'a mut Data, q: &'a [f64]) -> State<'a> {
        data.update(model, q).unwrap();
        State { model, data, q }
    }

    /// The torques are −∂U/∂q of U = ½ k |p* − c̄|², by central differences (h = 1e-6: U is
    /// smooth, the truncation error ~h² of its third derivative, far below 1e-8 of the torque),
    /// and the stiffness product is the dense stiffness times a vector.
    #[test]
    fn the_torques_are_the_gradient_of_the_spring_and_the_product_its_stiffness() {
        let model = stander();
        let field = CentreOfMassField::new([0.04, -0.01], 30.0).unwrap();
        let q = [0.09, 0.03, -0.2, 0.4];
        let potential = |q: &[f64]| {
            let mut data = Data::new(&model);
            data.update(&model, q).unwrap();
            let c = CenterOfMass::new(&model).update(&model, &data).unwrap();
            0.5 * field.k * ((field.point.x - c.x).powi(2) + (field.point.y - c.y).powi(2))
        };
        let clock = Clock { t: 0.0, sigma: &[] };
        let mut data = Data::new(&model);
        let state = at(&model, &mut data, &q);
        let mut work = field.make_work(&model);
        let mut tau = [0.0; 4];
        field.add_torques(&state, &clock, &mut work, &mut tau).unwrap();
        assert!(tau.iter().any(|t| t.abs() > 1e-2), "{tau:?}");
        let h = 1e-6;
        for k in 0..4 {
            let (mut plus, mut minus) = (q, q);
            plus[k] += h;
            minus[k] -= h;
            let fd = -(potential(&plus) - potential(&minus)) / (2.0 * h);
            assert!((fd - tau[k]).abs() < 1e-7 * (1.0 + tau[k].abs()), "joint {k}: {fd} vs {}", tau[k]);
        }
        let mut dense = DMatrix::zeros(4, 4);
        field.add_stiffness(&state, &clock, &mut work, &mut Matrix6xX::zeros(4), &mut dense);
        let v = [0.3, -1.0, 0.5, 0.2];
        let mut out = [0.0; 4];
        field.add_stiffness_product(&state, &clock, &mut work, &v, &mut out);
        let hv = &dense * nalgebra::DVector::from_column_slice(&v);
        for k in 0..4 {
            assert!((hv[k] - out[k]).abs() < 1e-9 * (1.0 + hv[k].abs()), "{k}: {} vs {}", hv[k], out[k]);
        }
    }

    #[test]
    fn bad_values_are_typed_errors() {
        assert!(CentreOfMassField::new([f64::NAN, 0.0], 1.0).is_err());
        assert!(CentreOfMassField::new([0.0, 0.0], 0.0).is_err());
        assert!(CentreOfMassField::new([0.0, 0.0], f64::INFINITY).is_err());
    }
}
