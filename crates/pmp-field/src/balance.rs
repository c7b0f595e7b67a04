//! [`BalanceField`]: the ground projection of the whole body's centre of mass kept inside the
//! support polygon (the paper's §6 "whole-body reaching while standing", ref. [45]).

use nalgebra::{DMatrix, Matrix3, Matrix3xX, Matrix6xX, Vector2, Vector3};
use pmp_chain::{CenterOfMass, Model};

use crate::builtin::add_quadratic;
use crate::{Clock, Field, FieldError, FieldWork, Gating, State, StiffnessForms, barrier_force, barrier_hold};

/// Quasi-static balance: a barrier that keeps the ground projection of the whole model's centre
/// of mass inside a convex support polygon, at least `margin` from its edges, Jᵀ_com-mapped.
///
/// The ground is the base frame's x–y plane and gravity its −z (root the model at a sole, z up).
/// The polygon is the convex hull of the given contact points (the feet in support). For each
/// edge i with inward unit normal nᵢ, the clearance of the projection c̄ = (c_x, c_y) is
/// hᵢ = nᵢ·(c̄ − aᵢ) − margin, and the field pulls inward with F = Σᵢ f(hᵢ) nᵢ, f the shared
/// barrier law k (d₀/h − 1)² within the influence d₀ ([`barrier_force`]): C¹, zero while the
/// projection is more than d₀ inside every edge, unbounded at the margin. For a convex polygon
/// the projection is inside (by the margin) exactly when every hᵢ > 0, so summing the edges'
/// barriers keeps it in. τ = J_comᵀ F (Eq. 5 applied to every body in proportion to its mass).
/// Paced, like every constraint field: as the projection nears the margin
/// ([`hold`](Field::hold)), the goals' push toward the edge yields its Γ
/// ([`yield_push`](Field::yield_push), along the field's own torque J_comᵀ F), so that a reach
/// does not push the balance through, and slides along it instead.
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceField {
    name: String,
    /// Hull vertices, counter-clockwise, and each edge's inward unit normal and offset
    /// (hᵢ = nᵢ·p − offsetᵢ − margin).
    vertices: Vec<Vector2<f64>>,
    normals: Vec<Vector2<f64>>,
    offsets: Vec<f64>,
    margin: f64,
    influence: f64,
    gain: f64,
}

/// The workspace of a field on the centre of mass (balance, [`CentreOfMassField`](crate::CentreOfMassField)):
/// the centre-of-mass pass and the posture it was made at, its Jacobian, the balance's last
/// clearance.
#[derive(Debug)]
pub(crate) struct Work {
    pub com: CenterOfMass,
    /// The posture of the last centre-of-mass pass (NaN before the first: equal to none).
    com_at: Vec<f64>,
    pub jacobian: Matrix3xX<f64>,
    nearest: f64,
}

impl Work {
    /// A fresh workspace for a field on a body of `model`.
    pub(crate) fn made(model: &Model) -> FieldWork {
        FieldWork::new(Work {
            com: CenterOfMass::new(model),
            com_at: vec![f64::NAN; model.dof()],
            jacobian: Matrix3xX::zeros(model.dof()),
            nearest: f64::INFINITY,
        })
    }

    /// Field `field`'s workspace, its centre of mass brought to `state`. The pass runs once per
    /// posture: the stiffness products a step asks for at one state reuse it.
    pub(crate) fn at<'w>(field: &str, state: &State, work: &'w mut FieldWork) -> Result<&'w mut Work, FieldError> {
        let w = work.get_mut::<Work>().ok_or_else(|| FieldError::Invalid {
            field: field.to_owned(),
            reason: "its workspace was not made for this model".into(),
        })?;
        if w.com_at.as_slice() != state.q {
            w.com.update(state.model, state.data)?;
            // Sized by `made` for the model: no allocation once the lengths agree.
            w.com_at.clear();
            w.com_at.extend_from_slice(state.q);
        }
        Ok(w)
    }

    /// H += J_comᵀ K J_com, the Gauss–Newton stiffness of a pull on the centre of mass with
    /// K = −∂F/∂c (centre of mass current), without allocating.
    pub(crate) fn add_stiffness(&mut self, state: &State, k: &Matrix3<f64>, h: &mut DMatrix<f64>) {
        self.com.jacobian_into(state.model, state.data, &mut self.jacobian);
        let j = &self.jacobian;
        add_quadratic(j.ncols(), |c| j.column(c).into_owned(), k, h);
    }

    /// out += J_comᵀ K J_com v, in two O(n) passes (J_com never formed).
    pub(crate) fn add_stiffness_product(&self, state: &State, k: &Matrix3<f64>, v: &[f64], out: &mut [f64]) {
        let jv = self.com.velocity(state.model, state.data, v);
        self.com.add_force_torques(state.model, state.data, &(k * jv), out);
    }
}

/// Polygons thinner than this area (m²) are degenerate: a line of contact holds no balance.
const LEAST_AREA: f64 = 1e-6;

impl BalanceField {
    /// The support polygon of `contacts` (x, y in the base frame, m; their convex hull), the
    /// `margin` (m, ≥ 0) the projection must keep from its edges, the barrier's influence d₀ (m,
    /// positive) and gain k (N, positive). Errors: fewer than three points, a non-finite value, a
    /// degenerate hull (all points on a line), a margin that leaves no room inside.
    pub fn new(contacts: &[[f64; 2]], margin: f64, influence: f64, gain: f64) -> Result<Self, FieldError> {
        let bad = |reason: String| FieldError::Invalid { field: "balance".into(), reason };
        if contacts.iter().flatten().any(|v| !v.is_finite()) {
            return Err(bad("a contact point is not finite".into()));
        }
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(bad(format!("the margin {margin} must be finite and ≥ 0")));
        }
        if !(influence.is_finite() && influence > 0.0 && gain.is_finite() && gain > 0.0) {
            return Err(bad(format!("the influence {influence} and gain {gain} must be finite and > 0")));
        }
        let vertices = convex_hull_2d(contacts.iter().map(|p| Vector2::new(p[0], p[1])).collect());
        let area = polygon_area(&vertices);
        if vertices.len() < 3 || area < LEAST_AREA {
            return Err(bad(format!(
                "the support polygon of {} contact points is degenerate (area {area:.2e} m²): give at least three points not on a line",
                contacts.len()
            )));
        }
        let (mut normals, mut offsets) = (Vec::new(), Vec::new());
        for (i, a) in vertices.iter().enumerate() {
            let b = vertices[(i + 1) % vertices.len()];
            let e = (b - a).normalize();
            // Counter-clockwise: the inside is on the left of each edge.
            let n = Vector2::new(-e.y, e.x);
            normals.push(n);
            offsets.push(n.dot(a));
        }
        let field = Self { name: "balance".into(), vertices, normals, offsets, margin, influence, gain };
        let centre = field.vertices.iter().sum::<Vector2<f64>>() / field.vertices.len() as f64;
        if field.clearance(&centre) <= 0.0 {
            return Err(bad(format!("a margin of {margin} m leaves no room inside the support polygon")));
        }
        Ok(field)
    }

    /// The same field under another name (for records and messages; default `balance`).
    pub fn named(mut self, name: &str) -> Self {
        name.clone_into(&mut self.name);
        self
    }

    /// The hull's vertices, counter-clockwise (base frame x, y).
    pub fn polygon(&self) -> &[Vector2<f64>] {
        &self.vertices
    }

    /// The polygon's area centroid (base frame x, y): the middle of the support, where a
    /// [`CentreOfMassField`](crate::CentreOfMassField) may hold the weight.
    pub fn centroid(&self) -> Vector2<f64> {
        let v = &self.vertices;
        let (mut sum, mut area) = (Vector2::zeros(), 0.0);
        for i in 0..v.len() {
            let (a, b) = (v[i], v[(i + 1) % v.len()]);
            let cross = a.perp(&b);
            sum += (a + b) * cross;
            area += cross;
        }
        sum / (3.0 * area)
    }

    /// Where the projection may go: the polygon shrunk by the margin (its vertices,
    /// counter-clockwise), every hᵢ ≥ 0. The hull clipped by each edge moved in by the margin
    /// (an edge the margin swallows drops out).
    pub fn kept_polygon(&self) -> Vec<Vector2<f64>> {
        let mut kept = self.vertices.clone();
        for (n, o) in self.normals.iter().zip(&self.offsets) {
            let h = |p: &Vector2<f64>| n.dot(p) - o - self.margin;
            let mut clipped = Vec::with_capacity(kept.len() + 1);
            for (i, a) in kept.iter().enumerate() {
                let b = &kept[(i + 1) % kept.len()];
                let (ha, hb) = (h(a), h(b));
                if ha >= 0.0 {
                    clipped.push(*a);
                }
                if (ha >= 0.0) != (hb >= 0.0) {
                    clipped.push(a + (b - a) * (ha / (ha - hb)));
                }
            }
            kept = clipped;
        }
        kept
    }

    /// The margin (m).
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// How far the ground point `p` is inside the polygon shrunk by the margin (m; negative
    /// outside): minᵢ hᵢ, exact inside a convex polygon, a lower bound on the distance outside.
    pub fn clearance(&self, p: &Vector2<f64>) -> f64 {
        self.edges(p).map(|(_, h)| h).fold(f64::INFINITY, f64::min)
    }

    /// Each edge's inward unit normal nᵢ and the clearance hᵢ = nᵢ·p − offsetᵢ − margin of the
    /// ground point `p` (the polygon shrunk by the margin: add the margin for the polygon's own).
    pub fn edges<'a>(&'a self, p: &'a Vector2<f64>) -> impl Iterator<Item = (&'a Vector2<f64>, f64)> + 'a {
        self.normals.iter().zip(&self.offsets).map(move |(n, o)| (n, n.dot(p) - o - self.margin))
    }

    /// The pull F on the centre of mass at ground point `p`, and K = −∂F/∂c̄ (both in the
    /// ground plane, as 3-vectors and 3 × 3 with zero z), and the smallest edge clearance.
    fn pull(&self, p: &Vector2<f64>) -> (Vector3<f64>, Matrix3<f64>, f64) {
        let (mut force, mut stiffness, mut nearest) = (Vector3::zeros(), Matrix3::zeros(), f64::INFINITY);
        for (n, h) in self.edges(p) {
            nearest = nearest.min(h);
            let (f, k) = barrier_force(h, self.influence, self.gain);
            let n3 = Vector3::new(n.x, n.y, 0.0);
            force += n3 * f;
            stiffness += n3 * n3.transpose() * k;
        }
        (force, stiffness, nearest)
    }

    fn work<'w>(&self, state: &State, work: &'w mut FieldWork) -> Result<&'w mut Work, FieldError> {
        Work::at(&self.name, state, work)
    }
}

impl Field for BalanceField {
    fn name(&self) -> &str {
        &self.name
    }

    fn gating(&self) -> Gating {
        Gating::Paced
    }

    fn hold(&self, _state: &State, work: &FieldWork) -> f64 {
        work.get::<Work>().map_or(0.0, |w| barrier_hold(w.nearest, self.influence))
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
        let (force, _, nearest) = self.pull(&Vector2::new(c.x, c.y));
        w.nearest = nearest;
        w.com.add_force_torques(state.model, state.data, &force, tau);
        Ok(())
    }

    fn add_stiffness(
        &self,
        state: &State,
        _: &Clock,
        work: &mut FieldWork,
        _: &mut Matrix6xX<f64>,
        h: &mut DMatrix<f64>,
    ) {
        let Ok(w) = self.work(state, work) else { return };
        let c = w.com.position();
        let (_, k, _) = self.pull(&Vector2::new(c.x, c.y));
        // Gauss–Newton: J_comᵀ K J_com, K = Σ −f′(hᵢ) nᵢ nᵢᵀ ⪰ 0.
        w.add_stiffness(state, &k, h);
    }

    fn add_stiffness_product(&self, state: &State, _: &Clock, work: &mut FieldWork, v: &[f64], out: &mut [f64]) {
        let Ok(w) = self.work(state, work) else { return };
        let c = w.com.position();
        let (_, k, _) = self.pull(&Vector2::new(c.x, c.y));
        w.add_stiffness_product(state, &k, v, out);
    }
}

/// The convex hull of points in a plane, counter-clockwise from the lowest-x point (Andrew's
/// monotone chain), collinear and repeated points dropped; fewer than three points come back
/// as they are (deduplicated). The support polygon of [`BalanceField`], and the outlines the
/// command line draws.
pub fn convex_hull_2d(mut points: Vec<Vector2<f64>>) -> Vec<Vector2<f64>> {
    points.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    points.dedup();
    if points.len() < 3 {
        return points;
    }
    let cross = |o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>| (a - o).perp(&(b - o));
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * points.len());
    for pass in [false, true] {
        let start = hull.len();
        let ordered: Box<dyn Iterator<Item = &Vector2<f64>>> =
            if pass { Box::new(points.iter().rev()) } else { Box::new(points.iter()) };
        for p in ordered {
            while hull.len() >= start + 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(*p);
        }
        // The last point of each half is the first of the other.
        hull.pop();
    }
    hull
}

/// The area of a counter-clockwise polygon (shoelace).
fn polygon_area(v: &[Vector2<f64>]) -> f64 {
    (0..v.len()).map(|i| v[i].perp(&v[(i + 1) % v.len()])).sum::<f64>() * 0.5
}

#[cfg(test)]
pub(crate) mod tests {
    use nalgebra::Vector3;
    use pmp_chain::{Data, Inertial, JointSpec, ModelBuilder};

    use super::*;
    use crate::barrier_potential;

    /// A standing body on a foot fixed to the ground: ankle pitch and roll, a leg, a hip, a
    /// trunk with an arm; masses everywhere (the foot's too).
    pub(crate) fn stander() -> Model {
        let mut b = ModelBuilder::new("stander", "foot");
        b.add_joint(JointSpec::revolute("ankle_pitch", "foot", "ankle").at(0.0, 0.0, 0.08).axis(Vector3::y())).unwrap();
        b.add_joint(JointSpec::revolute("ankle_roll", "ankle", "leg").axis(Vector3::x())).unwrap();
        b.add_joint(JointSpec::revolute("hip", "leg", "trunk").at(0.0, 0.0, 0.9).axis(Vector3::y())).unwrap();
        b.add_joint(JointSpec::revolute("shoulder", "trunk", "arm").at(0.0, 0.2, 0.5).axis(Vector3::y())).unwrap();
        for (link, m, z) in [("foot", 1.5, 0.03), ("leg", 20.0, 0.45), ("trunk", 35.0, 0.3), ("arm", 4.0, -0.3)] {
            b.set_inertial(link, Inertial::point_mass(m, Vector3::new(0.02, 0.0, z)).unwrap()).unwrap();
        }
        b.build().unwrap()
    }

    fn field() -> BalanceField {
        // A foot 24 × 12 cm (its corners, an inner point and one on an edge, which the hull drops).
        let contacts = [[-0.08, -0.06], [0.16, -0.06], [0.16, 0.06], [-0.08, 0.06], [0.0, 0.0], [0.04, 0.06]];
        BalanceField::new(&contacts, 0.01, 0.05, 20.0).unwrap()
    }

    fn torques(model: &Model, field: &BalanceField, q: &[f64]) -> Vec<f64> {
        let mut data = Data::new(model);
        data.update(model, q).unwrap();
        let mut work = field.make_work(model);
        let mut tau = vec![0.0; model.dof()];
        let state = State { model, data: &data, q };
        field.add_torques(&state, &Clock { t: 0.0, sigma: &[] }, &mut work, &mut tau).unwrap();
        tau
    }

    fn potential(model: &Model, field: &BalanceField, q: &[f64]) -> f64 {
        let mut data = Data::new(model);
        data.update(model, q).unwrap();
        let c = CenterOfMass::new(model).update(model, &data).unwrap();
        let p = Vector2::new(c.x, c.y);
        field.edges(&p).map(|(_, h)| barrier_potential(h, field.influence, field.gain)).sum()
    }

    #[test]
    fn the_hull_is_the_feet_outline() {
        let f = field();
        assert_eq!(f.polygon().len(), 4, "{:?}", f.polygon());
        assert!((polygon_area(f.polygon()) - 0.24 * 0.12).abs() < 1e-15);
        // Inside by the margin: the centre is 6 cm from the long edges, less the 1 cm margin.
        assert!((f.clearance(&Vector2::new(0.04, 0.0)) - 0.05).abs() < 1e-15);
        assert!(f.clearance(&Vector2::new(0.2, 0.0)) < 0.0);
        // The rectangle's centroid is its middle (the inner point and the edge point are not
        // vertices, so they do not weigh).
        assert!((f.centroid() - Vector2::new(0.04, 0.0)).norm() < 1e-15, "{}", f.centroid());
        // Shrunk by the 1 cm margin: the 22 × 10 cm rectangle inside.
        let kept = f.kept_polygon();
        let corners = [[-0.07, -0.05], [0.15, -0.05], [0.15, 0.05], [-0.07, 0.05]];
        assert_eq!(kept.len(), 4, "{kept:?}");
        for c in corners {
            assert!(kept.iter().any(|k| (k - Vector2::new(c[0], c[1])).norm() < 1e-15), "{c:?} not in {kept:?}");
        }
        // A triangle's is its vertices' mean.
        let t = BalanceField::new(&[[0.0, 0.0], [0.3, 0.0], [0.0, 0.15]], 0.0, 0.05, 1.0).unwrap();
        assert!((t.centroid() - Vector2::new(0.1, 0.05)).norm() < 1e-15, "{}", t.centroid());
    }

    /// The torques are −∂U/∂q of the potential U = Σᵢ U(hᵢ) of the centre of mass's ground
    /// projection (central differences, h = 1e-7: the potential's curvature near the margin
    /// bounds the truncation error at ~1e-9 of the torque), with the projection near an edge
    /// (leaning forward) and deep inside (no torque at all).
    #[test]
    fn the_torques_are_the_gradient_of_the_balance_potential() {
        let (model, f) = (stander(), field());
        let q = [0.09, 0.03, -0.2, 0.4];
        let tau = torques(&model, &f, &q);
        assert!(tau.iter().any(|t| t.abs() > 1e-3), "the test posture must be within d₀ of an edge: {tau:?}");
        let h = 1e-7;
        for k in 0..q.len() {
            let (mut plus, mut minus) = (q, q);
            plus[k] += h;
            minus[k] -= h;
            let fd = -(potential(&model, &f, &plus) - potential(&model, &f, &minus)) / (2.0 * h);
            assert!((fd - tau[k]).abs() < 1e-6 * (1.0 + tau[k].abs()), "joint {k}: {fd} vs {}", tau[k]);
        }
        // Upright, the projection (2 cm forward, 1.3 cm toward the arm) is more than 2 cm inside
        // every edge less the margin: beyond a 2 cm influence, no torque at all.
        let contacts = f.polygon().iter().map(|v| [v.x, v.y]).collect::<Vec<_>>();
        let short = BalanceField::new(&contacts, 0.01, 0.02, 20.0).unwrap();
        assert!(torques(&model, &short, &[0.0; 4]).iter().all(|t| *t == 0.0));
    }

    /// The stiffness product is the dense Gauss–Newton stiffness times a vector.
    #[test]
    fn the_stiffness_product_is_the_dense_stiffness() {
        let (model, f) = (stander(), field());
        let q = [0.09, 0.03, -0.2, 0.4];
        let mut data = Data::new(&model);
        data.update(&model, &q).unwrap();
        let state = State { model: &model, data: &data, q: &q };
        let clock = Clock { t: 0.0, sigma: &[] };
        let mut work = f.make_work(&model);
        let mut h = DMatrix::zeros(4, 4);
        f.add_stiffness(&state, &clock, &mut work, &mut Matrix6xX::zeros(4), &mut h);
        let v = [0.3, -1.0, 0.5, 0.2];
        let mut out = [0.0; 4];
        f.add_stiffness_product(&state, &clock, &mut work, &v, &mut out);
        let dense = &h * nalgebra::DVector::from_column_slice(&v);
        for k in 0..4 {
            assert!((dense[k] - out[k]).abs() < 1e-9 * (1.0 + dense[k].abs()), "{k}: {} vs {}", dense[k], out[k]);
        }
        assert!(h.symmetric_eigenvalues().iter().all(|e| *e > -1e-9), "J_comᵀ K J_com is positive semi-definite");
    }

    #[test]
    fn bad_polygons_are_typed_errors() {
        let line = [[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]];
        let err = |c: &[[f64; 2]], margin: f64| BalanceField::new(c, margin, 0.05, 1.0).unwrap_err().to_string();
        assert!(err(&line, 0.0).contains("degenerate"), "{}", err(&line, 0.0));
        assert!(err(&[[0.0, 0.0], [0.1, 0.0]], 0.0).contains("degenerate"));
        assert!(err(&[[0.0, 0.0], [0.1, f64::NAN], [0.0, 0.1]], 0.0).contains("not finite"));
        let square = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]];
        assert!(err(&square, 0.06).contains("no room"));
        assert!(err(&square, -0.01).contains("margin"));
    }
}
