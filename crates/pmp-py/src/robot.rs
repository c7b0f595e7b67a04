//! `pmp.Robot` (a URDF robot or a built-in model) and `pmp.Chain` (a base-to-tip chain of it:
//! forward kinematics and Jacobians, one posture or a batch). Both pickle: a robot as its
//! URDF text (or built-in name), a chain as its robot and its base and tip, so that they
//! travel to multiprocessing, Ray or Dask workers and are rebuilt there identically.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pmp_chain::{CenterOfMass, Data, FrameId, Model};
use pmp_urdf::RobotSource;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::arrays::{rows, shaped};
use crate::errors::{input, io, urdf};

/// What a robot was made from: enough to make it again in another process.
#[derive(Clone)]
enum Source {
    /// `builtin:NAME`.
    Builtin(String),
    /// URDF text, the folder its relative mesh paths resolve in, and the file it came from.
    Urdf { text: String, dir: Option<PathBuf>, path: Option<PathBuf> },
}

/// A robot: a URDF file or a built-in model.
#[pyclass(module = "pmp", frozen)]
pub struct Robot {
    source: Source,
    loaded: RobotSource,
}

impl Robot {
    fn make(source: Source) -> PyResult<Self> {
        let loaded = match &source {
            Source::Builtin(name) => RobotSource::Builtin(RobotSource::builtin(name).map_err(urdf)?),
            Source::Urdf { text, dir: Some(dir), .. } => {
                RobotSource::Urdf(pmp_urdf::Robot::from_urdf_str_in(text, dir).map_err(urdf)?)
            }
            Source::Urdf { text, dir: None, .. } => {
                RobotSource::Urdf(pmp_urdf::Robot::from_urdf_str(text).map_err(urdf)?)
            }
        };
        Ok(Self { source, loaded })
    }

    /// The scenario format's name of this robot (`robot = "…"`), if it has one.
    pub fn scenario_name(&self) -> Option<String> {
        match &self.source {
            Source::Builtin(name) => Some(format!("builtin:{name}")),
            Source::Urdf { path, .. } => path.as_ref().map(|p| p.display().to_string()),
        }
    }
}

#[pymethods]
impl Robot {
    /// Loads a URDF file (relative mesh paths resolve in its folder).
    #[staticmethod]
    fn from_urdf(path: PathBuf) -> PyResult<Self> {
        // pmp-urdf reads the file (its checks and messages are `pmp`'s); the text is kept for
        // pickling.
        let robot = pmp_urdf::Robot::from_file(&path).map_err(urdf)?;
        let text =
            std::fs::read_to_string(&path).map_err(|e| io(&e, format!("cannot read `{}`: {e}", path.display())))?;
        // Absolute, so that a scene run elsewhere (`base_dir`) still finds the file.
        let path = std::path::absolute(&path).unwrap_or(path);
        let dir = Some(path.parent().map(PathBuf::from).unwrap_or_default());
        Ok(Self { source: Source::Urdf { text, dir, path: Some(path) }, loaded: RobotSource::Urdf(robot) })
    }

    /// Parses URDF text; relative mesh paths resolve in `base_dir` if given.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir=None))]
    fn from_urdf_str(text: String, base_dir: Option<PathBuf>) -> PyResult<Self> {
        Self::make(Source::Urdf { text, dir: base_dir, path: None })
    }

    /// The paper's 7-DoF arm (appendix A2), right arm; `left=True` for its mirror image.
    #[staticmethod]
    #[pyo3(signature = (left=false))]
    fn paper_arm(left: bool) -> PyResult<Self> {
        Self::make(Source::Builtin(if left { "paper-arm-left" } else { "paper-arm" }.to_owned()))
    }

    /// The robot's name (`<robot name>`, or the built-in model's).
    #[getter]
    fn name(&self) -> String {
        self.loaded.name().to_owned()
    }

    /// The root link (a built-in model: its base frame).
    #[getter]
    fn root(&self) -> String {
        self.loaded.root().to_owned()
    }

    /// Every link (a built-in model: every frame).
    #[getter]
    fn links(&self) -> Vec<String> {
        self.loaded.links().into_iter().map(str::to_owned).collect()
    }

    /// The leaf links: the usual chain tips.
    #[getter]
    fn tips(&self) -> Vec<String> {
        self.loaded.tips().into_iter().map(str::to_owned).collect()
    }

    /// What a scenario's `robot` key says for this robot: `builtin:NAME` or the URDF file's
    /// path (None for a robot parsed from text).
    #[getter]
    fn source(&self) -> Option<String> {
        self.scenario_name()
    }

    /// The file the robot was loaded from, if any.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        match &self.source {
            Source::Urdf { path, .. } => path.clone(),
            Source::Builtin(_) => None,
        }
    }

    /// What loading the URDF warned about: defects that were read past.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.loaded.warnings().iter().map(|w| w.to_string()).collect()
    }

    /// The chain from `base` (default: the root link) to `tip`, as a model whose base is
    /// `base`: positions, rotations and Jacobians are in `base`'s frame.
    #[pyo3(signature = (tip, base=None))]
    fn chain(slf: &Bound<'_, Self>, tip: &str, base: Option<&str>) -> PyResult<Chain> {
        let robot = slf.get();
        let chain = robot.loaded.chain(base, tip).map_err(urdf)?;
        let (model, warnings) = (chain.model, chain.warnings.iter().map(|w| w.to_string()).collect());
        let tip_id = model.frame_id(tip).map_err(input)?;
        Ok(Chain {
            robot: slf.clone().unbind(),
            base: base.map(str::to_owned),
            tip_name: tip.to_owned(),
            model: Arc::new(model),
            tip: tip_id,
            warnings,
        })
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py.import("pmp._pmp")?.getattr("_restore_robot")?;
        let args = match &self.source {
            Source::Builtin(name) => (name.clone(), None::<String>, None::<PathBuf>, None::<PathBuf>),
            Source::Urdf { text, dir, path } => (String::new(), Some(text.clone()), dir.clone(), path.clone()),
        };
        Ok((restore, args.into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        match &self.source {
            Source::Builtin(name) => format!("Robot(builtin:{name})"),
            Source::Urdf { path: Some(p), .. } => format!("Robot({:?} from {})", self.name(), p.display()),
            Source::Urdf { path: None, .. } => format!("Robot({:?} from URDF text)", self.name()),
        }
    }
}

/// Unpickles a [`Robot`].
#[pyfunction]
#[pyo3(name = "_restore_robot")]
pub fn restore_robot(
    builtin: String,
    text: Option<String>,
    dir: Option<PathBuf>,
    path: Option<PathBuf>,
) -> PyResult<Robot> {
    match text {
        None => Robot::make(Source::Builtin(builtin)),
        Some(text) => Robot::make(Source::Urdf { text, dir, path }),
    }
}

/// Unpickles a [`Chain`].
#[pyfunction]
#[pyo3(name = "_restore_chain")]
pub fn restore_chain(robot: &Bound<'_, Robot>, tip: &str, base: Option<&str>) -> PyResult<Chain> {
    Robot::chain(robot, tip, base)
}

/// A chain of a robot, from a base to a tip: forward kinematics and Jacobians.
#[pyclass(module = "pmp", frozen)]
pub struct Chain {
    robot: Py<Robot>,
    base: Option<String>,
    tip_name: String,
    model: Arc<Model>,
    tip: FrameId,
    warnings: Vec<String>,
}

impl Chain {
    pub fn model(&self) -> &Arc<Model> {
        &self.model
    }
    pub fn tip_name(&self) -> &str {
        &self.tip_name
    }

    /// The configurations of `q` (one row, or `(N, dof)`), checked.
    fn configurations(&self, q: &PyArrayLikeDyn<'_, f64, AllowTypeChange>) -> PyResult<(Vec<f64>, Option<usize>)> {
        let names: Vec<&str> = self.model.variables().iter().map(|v| v.name.as_str()).collect();
        rows(q, self.model.dof(), "q", &format!("one value per joint: {}", names.join(", ")))
    }

    /// RNEA over the rows of `q` (and of `v`, `a`; gravity torques without them).
    fn dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &[f64],
        motion: Option<(&[f64], &[f64])>,
        gravity: (f64, f64, f64),
        batch: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.model.dof();
        let gravity = nalgebra::Vector3::new(gravity.0, gravity.1, gravity.2);
        let mut data = Data::new(&self.model);
        let mut out = vec![0.0; q.len()];
        for (i, tau) in out.chunks_exact_mut(n.max(1)).enumerate().take(batch.unwrap_or(1)) {
            let rows = i * n..(i + 1) * n;
            match motion {
                Some((v, a)) => {
                    pmp_chain::rnea(&self.model, &mut data, &q[rows.clone()], &v[rows.clone()], &a[rows], &gravity, tau)
                }
                None => pmp_chain::gravity_torques(&self.model, &mut data, &q[rows], &gravity, tau),
            }
            .map_err(input)?;
        }
        match batch {
            Some(c) => shaped(py, out, &[c, n]),
            None => shaped(py, out, &[n]),
        }
    }

    /// Updates `data` at `q` and checks the tip pose is finite.
    fn update(&self, data: &mut Data, q: &[f64], index: usize) -> PyResult<()> {
        data.update(&self.model, q).map_err(input)?;
        let pose = data.frame_pose(self.tip);
        let finite = pose.translation.vector.iter().chain(pose.rotation.matrix().iter()).all(|x| x.is_finite());
        if finite { Ok(()) } else { Err(input(format!("configuration {index}: the result overflows (not finite)"))) }
    }
}

#[pymethods]
impl Chain {
    /// Degrees of freedom: the length of q.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The joints of q, in order.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.variables().iter().map(|v| v.name.clone()).collect()
    }

    /// Lower joint limits (rad or m; −inf for a continuous joint).
    #[getter]
    fn lower(&self) -> Vec<f64> {
        self.model.variables().iter().map(|v| v.limits.map_or(f64::NEG_INFINITY, |l| l.lower)).collect()
    }

    /// Upper joint limits (rad or m; +inf for a continuous joint).
    #[getter]
    fn upper(&self) -> Vec<f64> {
        self.model.variables().iter().map(|v| v.limits.map_or(f64::INFINITY, |l| l.upper)).collect()
    }

    /// Velocity limits (rad/s or m/s) in q's order, from the URDF's `<limit velocity>`; +inf
    /// where none is given (a URDF's 0 means "not given", as urdfdom reads it).
    #[getter]
    fn velocity_limits(&self) -> Vec<f64> {
        self.model.velocity_limits().into_iter().map(|l| l.unwrap_or(f64::INFINITY)).collect()
    }

    /// Effort limits (N·m or N) in q's order, from the URDF's `<limit effort>`; +inf where none
    /// is given (0 means "not given").
    #[getter]
    fn effort_limits(&self) -> Vec<f64> {
        self.model.effort_limits().into_iter().map(|l| l.unwrap_or(f64::INFINITY)).collect()
    }

    /// Whether the chain's moving bodies have mass properties (URDF `<inertial>`s): without
    /// them `rnea` gives zeros.
    #[getter]
    fn has_inertia(&self) -> bool {
        self.model.has_inertia()
    }

    /// Inverse dynamics (recursive Newton–Euler): the joint torques (dof,) that give q the
    /// velocity v and acceleration a under `gravity` (m/s², in the base's frame). Bodies are the
    /// URDF's links, those on fixed or locked joints lumped in, so the result is Pinocchio's
    /// `rnea` on the robot with the chain's other joints locked at 0. Batches: (N, dof) each.
    #[pyo3(signature = (q, v, a, gravity=(0.0, 0.0, -9.81)))]
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        v: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        a: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        gravity: (f64, f64, f64),
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, batch) = self.configurations(&q)?;
        let per = "one value per joint";
        let (v, vb) = rows(&v, self.model.dof(), "v", per)?;
        let (a, ab) = rows(&a, self.model.dof(), "a", per)?;
        if vb != batch || ab != batch {
            return Err(input(format!("q, v and a must have the same shape (batches {batch:?}, {vb:?}, {ab:?})")));
        }
        self.dynamics(py, &q, Some((&v, &a)), gravity, batch)
    }

    /// The gravity torques (dof,) that hold q at rest: `rnea(q, 0, 0, gravity)`; (N, dof) for
    /// a batch.
    #[pyo3(signature = (q, gravity=(0.0, 0.0, -9.81)))]
    fn gravity_torques<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        gravity: (f64, f64, f64),
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, batch) = self.configurations(&q)?;
        self.dynamics(py, &q, None, gravity, batch)
    }

    /// The mass of everything the chain's model carries (kg): its moving bodies and the links
    /// fixed to its base (for a chain from the robot's root, the whole robot; the chain's other
    /// joints locked at 0).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// The centre of mass (3,) at q in the base's frame: every body of the model, the links on
    /// fixed or locked joints and those fixed to the base included (Pinocchio's `centerOfMass`
    /// on the robot with the chain's other joints locked at 0); (N, 3) for a batch. A model
    /// without mass raises ValueError.
    fn center_of_mass<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, batch) = self.configurations(&q)?;
        let n = self.model.dof().max(1);
        let (mut data, mut com) = (Data::new(&self.model), CenterOfMass::new(&self.model));
        let mut out: Vec<f64> = Vec::with_capacity(3 * batch.unwrap_or(1));
        for (i, row) in q.chunks_exact(n).enumerate().take(batch.unwrap_or(1)) {
            self.update(&mut data, row, i)?;
            out.extend(com.update(&self.model, &data).map_err(input)?.coords.iter());
        }
        match batch {
            Some(c) => shaped(py, out, &[c, 3]),
            None => shaped(py, out, &[3]),
        }
    }

    /// The Jacobian of the centre of mass (3, dof) at one configuration q: ċ = J q̇.
    fn com_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (q, batch) = self.configurations(&q)?;
        if batch.is_some() {
            return Err(input("com_jacobian takes one configuration (dof,), not a batch"));
        }
        let (mut data, mut com) = (Data::new(&self.model), CenterOfMass::new(&self.model));
        self.update(&mut data, &q, 0)?;
        com.update(&self.model, &data).map_err(input)?;
        let mut j = nalgebra::Matrix3xX::zeros(self.model.dof());
        com.jacobian_into(&self.model, &data, &mut j);
        let n = self.model.dof();
        let rows = (0..3).flat_map(|row| (0..n).map(move |col| (row, col))).map(|rc| j[rc]).collect();
        shaped(py, rows, &[3, n])
    }

    /// The middle of every joint range (0 for a continuous joint): the default start.
    #[getter]
    fn mid(&self) -> Vec<f64> {
        self.model.mid_configuration()
    }

    /// The base link (`None`: the robot's root).
    #[getter]
    fn base(&self) -> Option<String> {
        self.base.clone()
    }

    /// The tip link or frame.
    #[getter]
    fn tip(&self) -> String {
        self.tip_name.clone()
    }

    /// The robot this chain was cut from.
    #[getter]
    fn robot(&self, py: Python<'_>) -> Py<Robot> {
        self.robot.clone_ref(py)
    }

    /// What loading the chain's joints warned about.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The tip's position (3,) and rotation (3, 3) at q (dof,), in the base's frame; for a
    /// batch q (N, dof), positions (N, 3) and rotations (N, 3, 3).
    fn fk<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let (values, batch) = self.configurations(&q)?;
        let n = self.model.dof();
        let count = batch.unwrap_or(1);
        let mut data = Data::new(&self.model);
        let (mut positions, mut rotations): (Vec<f64>, Vec<f64>) =
            (Vec::with_capacity(3 * count), Vec::with_capacity(9 * count));
        for i in 0..count {
            self.update(&mut data, &values[i * n..(i + 1) * n], i)?;
            let pose = data.frame_pose(self.tip);
            positions.extend(pose.translation.vector.iter());
            let r = pose.rotation.matrix();
            rotations.extend((0..3).flat_map(|row| (0..3).map(move |col| r[(row, col)])));
        }
        match batch {
            Some(c) => Ok((shaped(py, positions, &[c, 3])?, shaped(py, rotations, &[c, 3, 3])?)),
            None => Ok((shaped(py, positions, &[3])?, shaped(py, rotations, &[3, 3])?)),
        }
    }

    /// The tip's geometric Jacobian (6, dof) at q: rows vx vy vz wx wy wz (linear rows first),
    /// axes of the base's frame, the linear rows at the tip's origin (as `pmp fk`); for a batch
    /// q (N, dof), (N, 6, dof).
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (values, batch) = self.configurations(&q)?;
        let n = self.model.dof();
        let count = batch.unwrap_or(1);
        let mut data = Data::new(&self.model);
        let mut j = nalgebra::Matrix6xX::zeros(n);
        let mut out = Vec::with_capacity(6 * n * count);
        for i in 0..count {
            self.update(&mut data, &values[i * n..(i + 1) * n], i)?;
            let p = data.frame_position(self.tip);
            data.jacobian_into(&self.model, self.tip, &p, &mut j);
            out.extend((0..6).flat_map(|row| (0..n).map(move |col| (row, col))).map(|rc| j[rc]));
        }
        match batch {
            Some(c) => shaped(py, out, &[c, 6, n]),
            None => shaped(py, out, &[6, n]),
        }
    }

    /// `count` random reachable pose targets: the tip's pose at postures drawn uniformly inside
    /// the limits (the targets of `pmp reach --random COUNT --seed SEED`). Returns positions
    /// (count, 3) and rotations (count, 3, 3).
    #[pyo3(signature = (count, seed=1))]
    fn random_targets<'py>(
        &self,
        py: Python<'py>,
        count: usize,
        seed: u64,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let targets = pmp_reach::random_reachable_targets(&self.model, self.tip, count, seed).map_err(input)?;
        let mut positions: Vec<f64> = Vec::with_capacity(3 * count);
        let mut rotations: Vec<f64> = Vec::with_capacity(9 * count);
        for t in &targets {
            positions.extend(t.target_position().iter());
            let r = t.target_rotation().expect("random targets are poses");
            rotations.extend((0..3).flat_map(|row| (0..3).map(move |col| r[(row, col)])));
        }
        Ok((shaped(py, positions, &[count, 3])?, shaped(py, rotations, &[count, 3, 3])?))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let restore = py.import("pmp._pmp")?.getattr("_restore_chain")?;
        Ok((restore, (self.robot.clone_ref(py), self.tip_name.clone(), self.base.clone()).into_pyobject(py)?))
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let robot = self.robot.get().name();
        let base = self.base.clone().unwrap_or_else(|| self.robot.bind(py).get().root());
        format!("Chain({robot}: {base} → {}, {} DoF)", self.tip_name, self.model.dof())
    }
}
