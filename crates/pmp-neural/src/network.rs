//! The network of Eq. (A18), generalised to one or more hidden layers, and the two products
//! the paper derives from it: ṗ = J q̇ (Eq. A21) and τ = Jᵀ F (Eq. A23).
//!
//! Both products reuse the hidden gains g′(ĥ) of the last forward pass, kept in a
//! [`Workspace`]: one forward pass per posture serves any number of products, exactly as the
//! block diagrams of Figs. A1–A2 show.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// The hidden units' input–output function g (Eq. A18): sigmoid-shaped, smooth, odd.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// g(h) = tanh h, g′ = 1 − g².
    Tanh,
    /// g(h) = h/√(1 + h²), g′ = (1 + h²)^(−3/2): the same shape as tanh, but one square root
    /// and one division instead of an exponential, so a layer's units are computed in SIMD.
    Algebraic,
}

impl Activation {
    /// (g(h), g′(h)).
    #[inline]
    pub fn eval(self, h: f64) -> (f64, f64) {
        match self {
            Self::Tanh => {
                let z = h.tanh();
                (z, 1.0 - z * z)
            }
            Self::Algebraic => {
                // Beyond |h| ≈ 1.3e154, h² overflows and g = h·0 = 0 instead of ±1 (∞: NaN). g
                // is ±1 within an ulp from |h| ≈ 1e8 on, so the clamp moves nothing else.
                let h = h.clamp(-1e150, 1e150);
                let r = 1.0 / (1.0 + h * h).sqrt();
                (h * r, r * r * r)
            }
        }
    }
}

/// What a network predicts of the body.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Output {
    /// The position of a frame (3 outputs, m).
    Position,
    /// The rotation matrix of a frame, row by row (9 outputs): every entry is a smooth,
    /// bounded function of q, so it learns as easily as a position. A pose field turns it into
    /// a Rodrigues vector with Eq. (A29) (see [`LearnedPoseField`](crate::LearnedPoseField)).
    Rotation,
}

impl Output {
    /// The number of outputs (never zero).
    #[allow(clippy::len_without_is_empty)]
    pub fn len(self) -> usize {
        match self {
            Self::Position => 3,
            Self::Rotation => 9,
        }
    }
}

/// The shape of a network: inputs (one per DoF), hidden widths, what it outputs.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Architecture {
    pub inputs: usize,
    pub hidden: Vec<usize>,
    pub output: Output,
    pub activation: Activation,
}

impl Architecture {
    /// Layer widths from the inputs to the outputs.
    pub fn widths(&self) -> Vec<usize> {
        let mut w = vec![self.inputs];
        w.extend(&self.hidden);
        w.push(self.output.len());
        w
    }

    /// "7-64-64-3 tanh".
    pub fn describe(&self) -> String {
        let widths: Vec<String> = self.widths().iter().map(|w| w.to_string()).collect();
        let g = match self.activation {
            Activation::Tanh => "tanh",
            Activation::Algebraic => "algebraic",
        };
        format!("{} {g}", widths.join("-"))
    }

    /// The number of trained parameters (weights and biases).
    pub fn parameters(&self) -> usize {
        self.widths().windows(2).map(|w| w[1] * (w[0] + 1)).sum()
    }
}

/// An affine map per coordinate: `value = offset + scale · normalised`.
///
/// Inputs are normalised by the joint ranges (offset the range's middle, scale its half-width),
/// outputs by the data's mean and spread, so that every unit trains on numbers of order one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scaling {
    pub offset: Vec<f64>,
    pub scale: Vec<f64>,
}

/// One affine layer y = W x + b, with W stored both by rows and by columns so that W x and
/// Wᵀ y are both sums of contiguous columns (vectorised without reordering any sum).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Layer {
    pub rows: usize,
    pub cols: usize,
    /// W row-major: row r is `by_row[r·cols..(r+1)·cols]` (a column of Wᵀ).
    pub by_row: Vec<f64>,
    /// W column-major: column c is `by_col[c·rows..(c+1)·rows]`.
    pub by_col: Vec<f64>,
    pub bias: Vec<f64>,
}

impl Layer {
    /// From W row-major.
    pub fn new(rows: usize, cols: usize, by_row: Vec<f64>, bias: Vec<f64>) -> Self {
        let mut by_col = vec![0.0; rows * cols];
        for r in 0..rows {
            for c in 0..cols {
                by_col[c * rows + r] = by_row[r * cols + c];
            }
        }
        Self { rows, cols, by_row, by_col, bias }
    }

    /// out = W x (+ b if `bias`).
    #[inline]
    fn apply(&self, x: &[f64], bias: bool, out: &mut [f64]) {
        gemv(&self.by_col, self.rows, self.cols, x, out);
        if bias {
            out.iter_mut().zip(&self.bias).for_each(|(o, b)| *o += b);
        }
    }

    /// out = Wᵀ y (W row-major is Wᵀ column-major).
    #[inline]
    fn apply_transpose(&self, y: &[f64], out: &mut [f64]) {
        gemv(&self.by_row, self.cols, self.rows, y, out);
    }
}

/// out = A x for A (m × n) column-major: eight outputs at a time held in registers while the
/// columns stream past, so each output is loaded and stored once (not once per column).
/// Compiled twice: with AVX2 + FMA, chosen at run time when the CPU has them (≈ 2× faster
/// here), and for the baseline target. The two round differently (fused multiply–adds).
#[inline]
fn gemv(a: &[f64], m: usize, n: usize, x: &[f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { gemv_avx2(a, m, n, x, out) };
    }
    gemv_body::<false>(a, m, n, x, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn gemv_avx2(a: &[f64], m: usize, n: usize, x: &[f64], out: &mut [f64]) {
    gemv_body::<true>(a, m, n, x, out)
}

#[inline(always)]
fn gemv_body<const FMA: bool>(a: &[f64], m: usize, n: usize, x: &[f64], out: &mut [f64]) {
    let (a, x, out) = (&a[..m * n], &x[..n], &mut out[..m]);
    // 32 rows at a time: eight independent vector accumulators hide the multiply–add latency
    // (one accumulator per 4 rows would wait on itself at every column).
    let mut rb = 0;
    while rb + 32 <= m {
        block::<FMA, 32>(a, m, x, rb, out);
        rb += 32;
    }
    while rb + 8 <= m {
        block::<FMA, 8>(a, m, x, rb, out);
        rb += 8;
    }
    if rb < m {
        // The last rows (< 8: a 3-output layer, a 7-joint input), still interleaved.
        let rem = m - rb;
        let mut acc = [0.0f64; 8];
        for (c, xc) in x.iter().enumerate() {
            let col = &a[c * m + rb..c * m + m];
            for k in 0..rem {
                acc[k] = madd::<FMA>(*xc, col[k], acc[k]);
            }
        }
        out[rb..].copy_from_slice(&acc[..rem]);
    }
}

#[inline(always)]
fn block<const FMA: bool, const B: usize>(a: &[f64], m: usize, x: &[f64], rb: usize, out: &mut [f64]) {
    let mut acc = [0.0f64; B];
    for (c, xc) in x.iter().enumerate() {
        let col: &[f64; B] = a[c * m + rb..c * m + rb + B].try_into().expect("B rows");
        for k in 0..B {
            acc[k] = madd::<FMA>(*xc, col[k], acc[k]);
        }
    }
    out[rb..rb + B].copy_from_slice(&acc);
}

/// x·y + z: fused where the CPU has FMA.
#[inline(always)]
fn madd<const FMA: bool>(x: f64, y: f64, z: f64) -> f64 {
    if FMA { x.mul_add(y, z) } else { z + x * y }
}

/// A trained forward model q ↦ x(q) of one frame of one body (Eq. A18).
///
/// Immutable once trained; evaluate it with a [`Workspace`] from
/// [`workspace`](Self::workspace), which holds the activations and hidden gains of the last
/// forward pass (the `Model`/`Data` split of pmp-chain).
#[derive(Debug, Clone, PartialEq)]
pub struct Network {
    pub(crate) architecture: Architecture,
    /// The body's joint (variable) names, in input order.
    pub(crate) joints: Vec<String>,
    /// The frame whose position or rotation the network predicts.
    pub(crate) frame: String,
    pub(crate) input: Scaling,
    pub(crate) output: Scaling,
    pub(crate) layers: Vec<Layer>,
    pub(crate) report: Option<TrainingReport>,
}

/// Scratch space for one [`Network`]: the normalised input, every hidden layer's outputs z and
/// gains g′(ĥ) (Eq. A19) from the last forward pass, the output, and two vectors for products.
/// Allocated once; no evaluation allocates.
#[derive(Debug, Clone)]
pub struct Workspace {
    x: Vec<f64>,
    /// Hidden outputs z, layer after layer (offsets in `starts`).
    z: Vec<f64>,
    gain: Vec<f64>,
    starts: Vec<usize>,
    y: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl Workspace {
    /// The output of the last forward pass.
    pub fn output(&self) -> &[f64] {
        &self.y
    }
}

impl Network {
    /// The shape.
    pub fn architecture(&self) -> &Architecture {
        &self.architecture
    }

    /// The joint names of the inputs, in order.
    pub fn joints(&self) -> &[String] {
        &self.joints
    }

    /// The frame the network models.
    pub fn frame(&self) -> &str {
        &self.frame
    }

    /// The number of inputs (the body's DoF).
    pub fn inputs(&self) -> usize {
        self.architecture.inputs
    }

    /// The number of outputs (3 or 9).
    pub fn outputs(&self) -> usize {
        self.architecture.output.len()
    }

    /// How it was trained, if it was.
    pub fn report(&self) -> Option<&TrainingReport> {
        self.report.as_ref()
    }

    /// Input normalisation (by the joint ranges) and output scaling.
    pub fn scaling(&self) -> (&Scaling, &Scaling) {
        (&self.input, &self.output)
    }

    /// A workspace sized for this network.
    pub fn workspace(&self) -> Workspace {
        let hidden = &self.architecture.hidden;
        let mut starts = Vec::with_capacity(hidden.len() + 1);
        let mut total = 0;
        for w in hidden {
            starts.push(total);
            total += w;
        }
        starts.push(total);
        let widest = self.architecture.widths().into_iter().max().unwrap_or(0);
        Workspace {
            x: vec![0.0; self.inputs()],
            z: vec![0.0; total],
            gain: vec![0.0; total],
            starts,
            y: vec![0.0; self.outputs()],
            a: vec![0.0; widest],
            b: vec![0.0; widest],
        }
    }

    /// Eq. (A18): the prediction x(q), kept in `ws` with the hidden gains g′(ĥ) that the
    /// products then reuse. Panics if `q` has another length than [`inputs`](Self::inputs)
    /// (a programming error; fields check the body's DoF once, when a gesture begins).
    pub fn forward<'w>(&self, q: &[f64], ws: &'w mut Workspace) -> &'w [f64] {
        assert_eq!(q.len(), self.inputs(), "network input length");
        for (i, x) in ws.x.iter_mut().enumerate() {
            *x = (q[i] - self.input.offset[i]) / self.input.scale[i];
        }
        let g = self.architecture.activation;
        let hidden = self.layers.len() - 1;
        for l in 0..hidden {
            let (done, rest) = ws.z.split_at_mut(ws.starts[l]);
            let input: &[f64] = if l == 0 { &ws.x } else { &done[ws.starts[l - 1]..] };
            let h = &mut rest[..self.layers[l].rows];
            self.layers[l].apply(input, true, h);
            let gain = &mut ws.gain[ws.starts[l]..ws.starts[l + 1]];
            // The match outside the loop: each loop is then one activation, vectorised.
            match g {
                Activation::Tanh => h.iter_mut().zip(gain).for_each(|(hj, gj)| (*hj, *gj) = Activation::Tanh.eval(*hj)),
                Activation::Algebraic => {
                    h.iter_mut().zip(gain).for_each(|(hj, gj)| (*hj, *gj) = Activation::Algebraic.eval(*hj))
                }
            }
        }
        let last = &self.layers[hidden];
        let z = &ws.z[ws.starts[hidden - 1]..ws.starts[hidden]];
        last.apply(z, true, &mut ws.y);
        for (k, y) in ws.y.iter_mut().enumerate() {
            *y = self.output.offset[k] + self.output.scale[k] * *y;
        }
        &ws.y
    }

    /// Eq. (A21): out = J q̇ at the posture of the last [`forward`](Self::forward), from the
    /// gains it left in `ws`: H = w q̇, Z = g′(ĥ)·H, ṗ = W Z, layer after layer.
    pub fn jacobian_product(&self, ws: &mut Workspace, qdot: &[f64], out: &mut [f64]) {
        assert_eq!(qdot.len(), self.inputs(), "network input length");
        assert_eq!(out.len(), self.outputs(), "network output length");
        let Workspace { gain, starts, a, b, .. } = ws;
        let n0 = self.inputs();
        for i in 0..n0 {
            a[i] = qdot[i] / self.input.scale[i];
        }
        let hidden = self.layers.len() - 1;
        let mut width = n0;
        for l in 0..hidden {
            let layer = &self.layers[l];
            layer.apply(&a[..width], false, &mut b[..layer.rows]);
            for (bj, gj) in b[..layer.rows].iter_mut().zip(&gain[starts[l]..starts[l + 1]]) {
                *bj *= gj;
            }
            std::mem::swap(a, b);
            width = layer.rows;
        }
        self.layers[hidden].apply(&a[..width], false, out);
        for (k, o) in out.iter_mut().enumerate() {
            *o *= self.output.scale[k];
        }
    }

    /// Eq. (A23): τ += Jᵀ F at the posture of the last [`forward`](Self::forward), from the same
    /// gains: Φ = Wᵀ F, Ψ = g′(ĥ)·Φ, τ = wᵀ Ψ, layer after layer back to the inputs.
    pub fn add_transpose_product(&self, ws: &mut Workspace, force: &[f64], tau: &mut [f64]) {
        assert_eq!(force.len(), self.outputs(), "network output length");
        assert_eq!(tau.len(), self.inputs(), "network input length");
        let Workspace { gain, starts, a, b, .. } = ws;
        let m = self.outputs();
        for k in 0..m {
            a[k] = force[k] * self.output.scale[k];
        }
        let mut width = m;
        for l in (1..self.layers.len()).rev() {
            let layer = &self.layers[l];
            layer.apply_transpose(&a[..width], &mut b[..layer.cols]);
            for (bj, gj) in b[..layer.cols].iter_mut().zip(&gain[starts[l - 1]..starts[l]]) {
                *bj *= gj;
            }
            std::mem::swap(a, b);
            width = layer.cols;
        }
        self.layers[0].apply_transpose(&a[..width], &mut b[..self.inputs()]);
        for (i, t) in tau.iter_mut().enumerate() {
            *t += b[i] / self.input.scale[i];
        }
    }

    /// The network's own Jacobian ∂x/∂q (outputs × inputs, Eq. A19) at `q`, for tests and
    /// dense stiffness: one forward pass and one product per output.
    pub fn jacobian(&self, q: &[f64]) -> DMatrix<f64> {
        let mut ws = self.workspace();
        let mut jt = DMatrix::zeros(self.inputs(), self.outputs());
        self.forward(q, &mut ws);
        self.jacobian_transpose_from_gains(&mut ws, &mut jt);
        jt.transpose()
    }

    /// Jᵀ (inputs × outputs) at the posture of the last forward pass, from its gains in `ws`,
    /// without allocating: column k is Eq. (A23) with F = e_k.
    pub(crate) fn jacobian_transpose_from_gains(&self, ws: &mut Workspace, jt: &mut DMatrix<f64>) {
        let mut unit = [0.0; 9];
        let m = self.outputs();
        for k in 0..m {
            unit[k] = 1.0;
            let mut column = jt.column_mut(k);
            let column = column.as_mut_slice();
            column.fill(0.0);
            self.add_transpose_product(ws, &unit[..m], column);
            unit[k] = 0.0;
        }
    }

    /// x(q) in a new vector (convenience; allocates).
    pub fn predict(&self, q: &[f64]) -> Vec<f64> {
        let mut ws = self.workspace();
        self.forward(q, &mut ws).to_vec()
    }
}

/// How a network was trained and how well it predicts (errors are Euclidean norms of the
/// output error, in the output's unit: m for positions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingReport {
    pub samples: usize,
    pub validation_samples: usize,
    pub epochs: usize,
    pub best_epoch: usize,
    pub train_rms: f64,
    pub validation_rms: f64,
    /// On postures drawn uniformly within the joint ranges, measured on a source (see
    /// [`evaluate`](crate::evaluate)); `None` until measured.
    pub test_rms: Option<f64>,
    pub max_test_error: Option<f64>,
    pub test_samples: Option<usize>,
    pub seconds: f64,
    pub seed: u64,
    /// σ of the measurement noise babbling added, if known.
    pub noise: Option<f64>,
}
