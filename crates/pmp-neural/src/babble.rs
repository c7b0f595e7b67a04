//! Babbling (appendix A3): pseudo-random motion within the joint ranges, and the (q, x) pairs
//! it records from a source of measurements.

use nalgebra::Rotation3;
use pmp_chain::{Data, FrameId, Model, OptionError};
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

use crate::{NeuralError, Output};

/// What babbling measures: the body itself (its sensors), a model of it, or anything else
/// that answers "where is the frame at posture q".
pub trait Source {
    /// The joint names, in input order.
    fn joints(&self) -> &[String];
    /// The range [lower, upper] of each joint (finite).
    fn ranges(&self) -> &[(f64, f64)];
    /// The frame measured.
    fn frame(&self) -> &str;
    /// What is measured of it.
    fn output(&self) -> Output;
    /// y = the measurement at posture `q` (`output().len()` values).
    fn measure(&mut self, q: &[f64], y: &mut [f64]) -> Result<(), NeuralError>;
}

/// A kinematic model's forward kinematics as a source: the nominal model, or a "true" robot
/// that differs from it (another `Model` with other link lengths or joint offsets).
#[derive(Debug, Clone)]
pub struct ModelSource {
    model: Model,
    data: Data,
    frame: FrameId,
    frame_name: String,
    output: Output,
    joints: Vec<String>,
    ranges: Vec<(f64, f64)>,
}

impl ModelSource {
    /// Measures `output` of `frame` on `model`. Unbounded (continuous) joints babble over
    /// one turn, [−π, π].
    pub fn new(model: Model, frame: &str, output: Output) -> Result<Self, NeuralError> {
        let id = model.frame_id(frame)?;
        let joints = model.variables().iter().map(|v| v.name.clone()).collect();
        let ranges = model
            .variables()
            .iter()
            .map(|v| v.limits.map_or((-std::f64::consts::PI, std::f64::consts::PI), |l| (l.lower, l.upper)))
            .collect();
        Ok(Self { data: Data::new(&model), model, frame: id, frame_name: frame.to_owned(), output, joints, ranges })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }
}

impl Source for ModelSource {
    fn joints(&self) -> &[String] {
        &self.joints
    }
    fn ranges(&self) -> &[(f64, f64)] {
        &self.ranges
    }
    fn frame(&self) -> &str {
        &self.frame_name
    }
    fn output(&self) -> Output {
        self.output
    }
    fn measure(&mut self, q: &[f64], y: &mut [f64]) -> Result<(), NeuralError> {
        self.data.update(&self.model, q)?;
        let pose = self.data.frame_pose(self.frame);
        match self.output {
            Output::Position => y.copy_from_slice(pose.translation.vector.as_slice()),
            Output::Rotation => write_rotation(&pose.rotation, y),
        }
        Ok(())
    }
}

/// The rotation matrix row by row (the layout of [`Output::Rotation`]).
pub(crate) fn write_rotation(r: &Rotation3<f64>, y: &mut [f64]) {
    let m = r.matrix();
    for i in 0..3 {
        for j in 0..3 {
            y[3 * i + j] = m[(i, j)];
        }
    }
}

/// Recorded (q, x) pairs: the babbling's memory, or a user's own recordings.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    pub(crate) joints: Vec<String>,
    pub(crate) ranges: Vec<(f64, f64)>,
    pub(crate) frame: String,
    pub(crate) output: Output,
    /// Postures, sample after sample (`joints.len()` values each).
    pub(crate) q: Vec<f64>,
    /// Measurements, sample after sample (`output.len()` values each).
    pub(crate) y: Vec<f64>,
    /// σ of the noise babbling added (`None` for recorded data).
    pub(crate) noise: Option<f64>,
}

impl Dataset {
    /// The number of samples.
    pub fn len(&self) -> usize {
        self.q.len() / self.joints.len().max(1)
    }

    /// No samples.
    pub fn is_empty(&self) -> bool {
        self.q.is_empty()
    }

    /// Joint names, in input order.
    pub fn joints(&self) -> &[String] {
        &self.joints
    }

    /// What was measured.
    pub fn output(&self) -> Output {
        self.output
    }

    /// Sample i: (q, y).
    pub fn sample(&self, i: usize) -> (&[f64], &[f64]) {
        let (n, m) = (self.joints.len(), self.output.len());
        (&self.q[i * n..(i + 1) * n], &self.y[i * m..(i + 1) * m])
    }

    /// Reads recorded positions: a CSV whose header names the joints, then `x,y,z`
    /// (`q1,…,qn,x,y,z`), one sample per line, angles in rad and positions in m. The input
    /// ranges are those the data covers. `frame` names what was measured (for messages).
    pub fn read_csv(text: &str, frame: &str) -> Result<Self, NeuralError> {
        let bad = |line: usize, reason: String| NeuralError::BadData { line, reason };
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or_else(|| NeuralError::NoSamples("the recorded data is empty".into()))?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_owned()).collect();
        if names.len() < 4 || names[names.len() - 3..] != ["x", "y", "z"] {
            return Err(bad(1, format!("the header must name the joints, then x,y,z; it is `{header}`")));
        }
        let n = names.len() - 3;
        let mut data = Self {
            joints: names[..n].to_vec(),
            ranges: vec![(f64::INFINITY, f64::NEG_INFINITY); n],
            frame: frame.to_owned(),
            output: Output::Position,
            q: Vec::new(),
            y: Vec::new(),
            noise: None,
        };
        for (i, line) in lines {
            let values: Vec<&str> = line.split(',').map(str::trim).collect();
            if values.len() != n + 3 {
                return Err(bad(i + 1, format!("{} values for {} columns", values.len(), n + 3)));
            }
            for (c, v) in values.iter().enumerate() {
                let x: f64 = v.parse().map_err(|_| bad(i + 1, format!("`{v}` is not a number")))?;
                if !x.is_finite() {
                    return Err(bad(i + 1, format!("`{v}` is not finite")));
                }
                if c < n {
                    data.q.push(x);
                    let r = &mut data.ranges[c];
                    *r = (r.0.min(x), r.1.max(x));
                } else {
                    data.y.push(x);
                }
            }
        }
        if data.is_empty() {
            return Err(NeuralError::NoSamples("the recorded data has a header but no samples".into()));
        }
        Ok(data)
    }

    /// Checks every value is finite (recorded data may not be).
    pub fn check(&self) -> Result<(), NeuralError> {
        if self.is_empty() {
            return Err(NeuralError::NoSamples("the dataset is empty".into()));
        }
        for i in 0..self.len() {
            let (q, y) = self.sample(i);
            if !q.iter().all(|x| x.is_finite()) {
                return Err(NeuralError::NonFinite { index: i, what: "the posture".into() });
            }
            if !y.iter().all(|x| x.is_finite()) {
                return Err(NeuralError::NonFinite { index: i, what: "the measurement".into() });
            }
        }
        Ok(())
    }
}

/// Seeded random numbers: ChaCha8, portable and reproducible, with Gaussian draws.
pub(crate) struct Random(ChaCha8Rng);

impl Random {
    pub fn new(seed: u64) -> Self {
        Self(ChaCha8Rng::seed_from_u64(seed))
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform(); // (0, 1]
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }

    /// A uniform index below `n`.
    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n - 1)
    }
}

/// How to babble: a smooth random walk of every joint within its range.
///
/// Each joint's velocity is an Ornstein–Uhlenbeck process (correlation time
/// `correlation_time`, stationary spread `speed` × the joint's range per second), its angle the
/// integral, reflected at the limits: slow, smooth, pseudo-random movements that sweep the
/// whole range, as the paper's babbling. One sample is recorded every `interval`.
#[derive(Debug, Clone, PartialEq)]
pub struct Babbling {
    pub samples: usize,
    pub seed: u64,
    /// Gaussian noise added to every measured coordinate (σ, in the measurement's unit: m for
    /// positions): sensory inaccuracy.
    pub noise: f64,
    /// Time between recorded samples (s).
    pub interval: f64,
    /// Correlation time of the joint velocities (s).
    pub correlation_time: f64,
    /// Stationary speed spread, in joint ranges per second.
    pub speed: f64,
    /// Babble within these ranges (one per joint) instead of the source's full ranges: a
    /// region of the workspace, learnt more precisely than the whole of it.
    pub ranges: Option<Vec<(f64, f64)>>,
}

impl Default for Babbling {
    fn default() -> Self {
        Self { samples: 20_000, seed: 1, noise: 0.0, interval: 0.05, correlation_time: 0.3, speed: 1.0, ranges: None }
    }
}

impl Babbling {
    /// Checks every option for a source with `joints` joints: the one place where a bad one is
    /// named.
    pub fn validate(&self, joints: usize) -> Result<(), NeuralError> {
        OptionError::positive("interval", self.interval)?;
        OptionError::positive("correlation_time", self.correlation_time)?;
        OptionError::positive("speed", self.speed)?;
        OptionError::non_negative("noise", self.noise)?;
        if let Some(r) = &self.ranges {
            if r.len() != joints {
                return Err(NeuralError::RangeCount { got: r.len(), joints });
            }
            if let Some(&(lo, hi)) = r.iter().find(|(lo, hi)| !(lo.is_finite() && hi.is_finite() && lo <= hi)) {
                return Err(NeuralError::BadRange { lo, hi });
            }
        }
        Ok(())
    }

    /// Babbles on `source` and records `samples` (q, x) pairs.
    pub fn run(&self, source: &mut dyn Source) -> Result<Dataset, NeuralError> {
        if self.samples == 0 {
            return Err(NeuralError::NoSamples("babbling was asked for zero samples".into()));
        }
        self.validate(source.ranges().len())?;
        let ranges = self.ranges.clone().unwrap_or_else(|| source.ranges().to_vec());
        let (n, m) = (ranges.len(), source.output().len());
        let mut rng = Random::new(self.seed);
        // Start anywhere, moving at a random speed.
        let mut q: Vec<f64> = ranges.iter().map(|(lo, hi)| lo + (hi - lo) * rng.uniform()).collect();
        let spread: Vec<f64> = ranges.iter().map(|(lo, hi)| self.speed * (hi - lo)).collect();
        let mut v: Vec<f64> = spread.iter().map(|s| s * rng.normal()).collect();
        // Exact OU update over one interval: v ← a v + s √(1 − a²) ξ.
        let a = (-self.interval / self.correlation_time).exp();
        let kick = (1.0 - a * a).sqrt();
        let mut data = Dataset {
            joints: source.joints().to_vec(),
            ranges: ranges.clone(),
            frame: source.frame().to_owned(),
            output: source.output(),
            q: Vec::with_capacity(self.samples * n),
            y: Vec::with_capacity(self.samples * m),
            noise: Some(self.noise),
        };
        let mut y = vec![0.0; m];
        for _ in 0..self.samples {
            source.measure(&q, &mut y)?;
            data.q.extend_from_slice(&q);
            data.y.extend(y.iter().map(|yk| yk + self.noise * if self.noise > 0.0 { rng.normal() } else { 0.0 }));
            for j in 0..n {
                v[j] = a * v[j] + spread[j] * kick * rng.normal();
                q[j] += v[j] * self.interval;
                let (lo, hi) = ranges[j];
                if hi <= lo {
                    q[j] = lo; // a joint without travel stays put
                    continue;
                }
                // Reflect at the limits (several times if a step overshoots the whole range).
                while q[j] < lo || q[j] > hi {
                    if q[j] < lo {
                        q[j] = 2.0 * lo - q[j];
                    } else {
                        q[j] = 2.0 * hi - q[j];
                    }
                    v[j] = -v[j];
                }
            }
        }
        Ok(data)
    }
}

/// `count` postures drawn uniformly within `ranges`: a test set for the whole workspace,
/// not the babbling path.
pub fn uniform_postures(ranges: &[(f64, f64)], count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Random::new(seed);
    (0..count).map(|_| ranges.iter().map(|(lo, hi)| lo + (hi - lo) * rng.uniform()).collect()).collect()
}
