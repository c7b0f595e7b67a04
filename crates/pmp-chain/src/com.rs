//! The whole model's centre of mass and its Jacobian products ([`CenterOfMass`]).

use nalgebra::{Matrix3xX, Point3, Vector3};

use crate::{ChainError, Data, JointKind, Model};

/// The whole model's centre of mass at one posture, and its Jacobian products: a workspace of
/// its own beside [`Data`], made once per model (a field that sees `Data` read-only keeps one).
///
/// [`update`](Self::update), after [`Data::update`], makes one backward pass over the joints that
/// sums each joint's subtree: its mass mⱼ and first moment sⱼ = Σ m_b c_b (the world centres of
/// mass of the bodies it carries). The centre of mass is then c = (s_base + Σ_roots sⱼ)/M, and
/// the column of its Jacobian for joint j is zⱼ × (sⱼ − mⱼ oⱼ)/M (revolute: the subtree turns
/// about the axis through oⱼ) or zⱼ mⱼ/M (prismatic). J_comᵀ F and J_com q̇ read the sums
/// without forming J: O(n), allocation-free. Every body counts, the links fixed to the base
/// too ([`Model::base_inertial`]).
///
/// ```
/// use nalgebra::Vector3;
/// use pmp_chain::{CenterOfMass, Data, Inertial, JointSpec, ModelBuilder};
/// // A 2 kg point mass 0.5 m out on an arm turning about z: c = 0.5 (cos q, sin q, 0).
/// let mut b = ModelBuilder::new("arm", "base");
/// b.add_joint(JointSpec::continuous("turn", "base", "rod").axis(Vector3::z())).unwrap();
/// b.set_inertial("rod", Inertial::point_mass(2.0, Vector3::new(0.5, 0.0, 0.0)).unwrap()).unwrap();
/// let model = b.build().unwrap();
/// let (mut data, mut com) = (Data::new(&model), CenterOfMass::new(&model));
/// data.update(&model, &[0.3]).unwrap();
/// let c = com.update(&model, &data).unwrap();
/// assert!((c.x - 0.5 * 0.3f64.cos()).abs() < 1e-15 && (c.y - 0.5 * 0.3f64.sin()).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub struct CenterOfMass {
    /// Per joint: the mass of its subtree, and its first moment Σ m_b c_b (world).
    subtree: Vec<(f64, Vector3<f64>)>,
    /// Total mass M and the centre of mass, after the last pass.
    mass: f64,
    com: Point3<f64>,
}

impl CenterOfMass {
    /// A workspace sized for `model`. Call [`update`](Self::update) before reading it.
    pub fn new(model: &Model) -> Self {
        Self { subtree: vec![(0.0, Vector3::zeros()); model.nodes.len()], mass: 0.0, com: Point3::origin() }
    }

    /// The centre of mass (world, m) at the posture of `data`'s last [`Data::update`]. The
    /// products below read this pass. A model without mass has no centre of mass:
    /// [`ChainError::NoMass`].
    pub fn update(&mut self, model: &Model, data: &Data) -> Result<Point3<f64>, ChainError> {
        for (i, n) in model.nodes.iter().enumerate() {
            self.subtree[i] = match n.body {
                Some(b) => (b.mass, (data.node_pose[i] * Point3::from(b.com)).coords * b.mass),
                None => (0.0, Vector3::zeros()),
            };
        }
        let (mut mass, mut moment) = match model.base_body {
            Some(b) => (b.mass, b.com * b.mass),
            None => (0.0, Vector3::zeros()),
        };
        // Children come after their parents: a backward pass adds each subtree into its parent.
        for i in (0..model.nodes.len()).rev() {
            let (m, s) = self.subtree[i];
            match model.nodes[i].parent {
                Some(p) => {
                    self.subtree[p].0 += m;
                    self.subtree[p].1 += s;
                }
                None => {
                    mass += m;
                    moment += s;
                }
            }
        }
        // Masses are checked ≥ 0 and finite: a sum that is not positive is no mass at all.
        if mass <= 0.0 {
            return Err(ChainError::NoMass { model: model.name.clone() });
        }
        self.mass = mass;
        self.com = Point3::from(moment / mass);
        Ok(self.com)
    }

    /// The centre of mass of the last [`update`](Self::update) (world, m).
    pub fn position(&self) -> Point3<f64> {
        self.com
    }

    /// The total mass of the last [`update`](Self::update) (kg).
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The column of J_com for joint `i` (before its mimic multiplier).
    fn column(&self, model: &Model, data: &Data, i: usize) -> Vector3<f64> {
        let (m, s) = self.subtree[i];
        let z = data.node_axis[i];
        let column = match model.nodes[i].kind {
            JointKind::Revolute => z.cross(&(s - data.node_pose[i].translation.vector * m)),
            JointKind::Prismatic => z * m,
        };
        column / self.mass
    }

    /// Every joint's J_com column, its mimic multiplier applied, with the variable it adds to
    /// (mimic joints add to their master's).
    fn columns<'a>(&'a self, model: &'a Model, data: &'a Data) -> impl Iterator<Item = (usize, Vector3<f64>)> + 'a {
        model.nodes.iter().enumerate().map(move |(i, n)| (n.variable, self.column(model, data, i) * n.multiplier))
    }

    /// τ += J_comᵀ F: the torques of a force `force` (world) pulling on the centre of mass, as
    /// if applied to every body in proportion to its mass (Eq. 5 summed over the bodies, m_b/M
    /// each).
    pub fn add_force_torques(&self, model: &Model, data: &Data, force: &Vector3<f64>, tau: &mut [f64]) {
        assert_eq!(tau.len(), model.dof(), "tau has the wrong length");
        for (variable, column) in self.columns(model, data) {
            tau[variable] += column.dot(force);
        }
    }

    /// ċ = J_com q̇: the velocity of the centre of mass (world).
    pub fn velocity(&self, model: &Model, data: &Data, qdot: &[f64]) -> Vector3<f64> {
        assert_eq!(qdot.len(), model.dof(), "qdot has the wrong length");
        self.columns(model, data).map(|(variable, column)| column * qdot[variable]).sum()
    }

    /// Writes the 3×n Jacobian of the centre of mass into `out` (one column per configuration
    /// variable).
    pub fn jacobian_into(&self, model: &Model, data: &Data, out: &mut Matrix3xX<f64>) {
        assert_eq!(out.ncols(), model.dof(), "the Jacobian must have one column per DoF");
        out.fill(0.0);
        for (variable, column) in self.columns(model, data) {
            let mut col = out.column_mut(variable);
            col += column;
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix3, Rotation3};

    use super::*;
    use crate::{FrameId, Inertial, JointSpec, ModelBuilder};

    /// A small tree: a trunk (revolute) with two branches, one ending in a prismatic slide, one
    /// with a mimic joint, links fixed to the base and to the trunk, masses everywhere.
    fn tree() -> Model {
        let mut b = ModelBuilder::new("tree", "base");
        let body = |m: f64, x: f64, y: f64, z: f64| {
            let i = Matrix3::new(0.02, 0.001, 0.0, 0.001, 0.03, 0.002, 0.0, 0.002, 0.01) * m;
            Inertial::new(m, Vector3::new(x, y, z), i).unwrap()
        };
        b.add_joint(JointSpec::fixed("plate", "base", "plate_link").at(0.1, 0.0, -0.05)).unwrap();
        b.add_joint(JointSpec::revolute("trunk", "base", "torso").at(0.0, 0.0, 0.3).axis(Vector3::z())).unwrap();
        b.add_joint(JointSpec::fixed("head_mount", "torso", "head").at(0.0, 0.0, 0.4)).unwrap();
        b.add_joint(
            JointSpec::revolute("left", "torso", "left_arm").at(0.0, 0.2, 0.3).axis(Vector3::new(1.0, 0.5, 0.0)),
        )
        .unwrap();
        b.add_joint(JointSpec::prismatic("slide", "left_arm", "left_hand").at(0.0, 0.3, 0.0).axis(Vector3::y()))
            .unwrap();
        b.add_joint(JointSpec::revolute("right", "torso", "right_arm").at(0.0, -0.2, 0.3).axis(Vector3::x())).unwrap();
        b.add_joint(
            JointSpec::revolute("right_twin", "right_arm", "right_hand").at(0.0, -0.3, 0.0).mimic("right", -0.5, 0.1),
        )
        .unwrap();
        for (link, inertial) in [
            ("base", body(3.0, 0.0, 0.0, 0.05)),
            ("plate_link", body(0.7, 0.02, 0.01, 0.0)),
            ("torso", body(8.0, 0.0, 0.01, 0.15)),
            ("head", body(2.0, 0.0, 0.0, 0.08)),
            ("left_arm", body(1.5, 0.0, 0.15, 0.0)),
            ("left_hand", body(0.4, 0.0, 0.05, 0.01)),
            ("right_arm", body(1.5, 0.0, -0.15, 0.0)),
            ("right_hand", body(0.4, 0.01, -0.05, 0.0)),
        ] {
            b.set_inertial(link, inertial).unwrap();
        }
        b.build().unwrap()
    }

    fn centre(model: &Model, q: &[f64]) -> Point3<f64> {
        let mut data = Data::new(model);
        data.update(model, q).unwrap();
        CenterOfMass::new(model).update(model, &data).unwrap()
    }

    /// Against the definition, link by link: Σ m_l (pose_l · c_l) / Σ m_l over every link's own
    /// `<inertial>` at its world pose (no lumping, no subtree sums).
    #[test]
    fn the_centre_of_mass_is_the_mass_weighted_mean_of_every_link() {
        let model = tree();
        let q = [0.4, -0.7, 0.12, 0.9];
        let mut data = Data::new(&model);
        data.update(&model, &q).unwrap();
        let (mut mass, mut moment) = (0.0, Vector3::zeros());
        for k in 0..model.frames.len() {
            if let Some(i) = model.link_inertial(FrameId(k)) {
                mass += i.mass;
                moment += (data.frame_pose(FrameId(k)) * Point3::from(i.com)).coords * i.mass;
            }
        }
        let c = CenterOfMass::new(&model).update(&model, &data).unwrap();
        assert!((mass - model.total_mass()).abs() < 1e-12 && (mass - 17.5).abs() < 1e-12);
        assert!((c.coords - moment / mass).norm() < 1e-12, "{c} vs {}", moment / mass);
    }

    /// J_com against central differences of the centre of mass (h = 1e-6: the truncation error
    /// h²·c''' ~ 1e-12 m, the rounding 1e-16/h ~ 1e-10), mimic and prismatic columns included;
    /// J_comᵀ F and J_com q̇ are the same matrix (⟨J_comᵀ F, q̇⟩ = ⟨F, J_com q̇⟩).
    #[test]
    fn the_com_jacobian_matches_finite_differences_and_its_transpose() {
        let model = tree();
        let q = [0.4, -0.7, 0.12, 0.9];
        let mut data = Data::new(&model);
        data.update(&model, &q).unwrap();
        let mut com = CenterOfMass::new(&model);
        com.update(&model, &data).unwrap();
        let mut j = Matrix3xX::zeros(model.dof());
        com.jacobian_into(&model, &data, &mut j);
        let h = 1e-6;
        for k in 0..model.dof() {
            let (mut plus, mut minus) = (q, q);
            plus[k] += h;
            minus[k] -= h;
            let fd = (centre(&model, &plus) - centre(&model, &minus)) / (2.0 * h);
            assert!((fd - j.column(k)).norm() < 1e-8, "column {k}: {fd} vs {}", j.column(k));
        }
        let (force, qdot) = (Vector3::new(1.5, -2.0, 0.7), [0.3, -1.1, 0.6, 0.25]);
        let mut tau = [0.0; 4];
        com.add_force_torques(&model, &data, &force, &mut tau);
        let v = com.velocity(&model, &data, &qdot);
        let lhs: f64 = tau.iter().zip(&qdot).map(|(a, b)| a * b).sum();
        assert!((lhs - force.dot(&v)).abs() < 1e-12);
        assert!((j * nalgebra::DVector::from_column_slice(&qdot) - v).norm() < 1e-12);
    }

    /// Turning the trunk, the root joint, about its axis (z through the origin) turns the centre
    /// of mass of every moving body with it and leaves the links fixed to the base where they
    /// are.
    #[test]
    fn the_root_joint_turns_the_moving_mass_only() {
        let model = tree();
        let (a, b) = (centre(&model, &[0.0, 0.2, 0.1, 0.3]), centre(&model, &[1.0, 0.2, 0.1, 0.3]));
        let fixed = model.base_inertial().unwrap();
        let (m, total) = (model.moving_mass(), model.total_mass());
        // c = (m_fixed c_fixed + m_moving c_moving)/M, and c_moving turns about z through 0.
        let moving = |c: Point3<f64>| (c.coords * total - fixed.com * fixed.mass) / m;
        let turned = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.0) * moving(a);
        assert!((turned - moving(b)).norm() < 1e-12);
    }

    #[test]
    fn a_model_without_mass_has_no_centre_of_mass() {
        let model = Model::paper_arm();
        let mut data = Data::new(&model);
        data.update(&model, &[0.0; 7]).unwrap();
        assert!(matches!(CenterOfMass::new(&model).update(&model, &data), Err(ChainError::NoMass { .. })));
    }
}
