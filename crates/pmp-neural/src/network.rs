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
        self.eval_in(h)
    }

    /// (g(h), g′(h)) in either precision.
    #[inline(always)]
    fn eval_in<S: Real>(self, h: S) -> (S, S) {
        match self {
            Self::Tanh => {
                let z = h.tanh();
                (z, S::ONE - z * z)
            }
            Self::Algebraic => {
                // Beyond |h| ≈ 1.3e154 (f32: 1.8e19), h² overflows and g = h·0 = 0 instead of
                // ±1 (∞: NaN). g is ±1 within an ulp from |h| ≈ 1e8 (f32: 1e4) on, so the clamp
                // moves nothing else.
                let h = h.clamp(-S::HUGE, S::HUGE);
                let r = S::ONE / (S::ONE + h * h).sqrt();
                (h * r, r * r * r)
            }
        }
    }
}

/// The precision a network's products run in ([`Workspace`]): `f64` (training, tests, the
/// default) or `f32` (the fields' kernel, half the memory traffic and twice the SIMD lanes).
/// Sealed: only these two.
pub trait Real:
    Copy
    + Default
    + std::fmt::Debug
    + Send
    + Sync
    + 'static
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::Neg<Output = Self>
    + std::ops::MulAssign
    + std::ops::AddAssign
    + private::Sealed
{
    /// 1.
    const ONE: Self;
    /// Where the algebraic sigmoid's h² is still finite (see [`Activation`]).
    const HUGE: Self;
    /// Whether a 64-row register block fits the vector registers (8 AVX2 accumulators of
    /// 8 lanes); `f64` keeps 32.
    const WIDE: bool;
    /// From f64 (rounded).
    fn of(x: f64) -> Self;
    /// To f64 (exact).
    fn to_f64(self) -> f64;
    /// x·y + z, fused.
    fn mul_add(self, y: Self, z: Self) -> Self;
    /// √x.
    fn sqrt(self) -> Self;
    /// tanh x.
    fn tanh(self) -> Self;
    /// x clamped to [lo, hi].
    fn clamp(self, lo: Self, hi: Self) -> Self;
    /// The layer's weights in this precision.
    #[doc(hidden)]
    fn weights(layer: &Layer) -> &Weights<Self>;
}

mod private {
    pub trait Sealed {}
    impl Sealed for f64 {}
    impl Sealed for f32 {}
}

macro_rules! real {
    ($t:ty, $huge:expr, $wide:expr, $field:ident) => {
        impl Real for $t {
            const ONE: Self = 1.0;
            const HUGE: Self = $huge;
            const WIDE: bool = $wide;
            #[inline(always)]
            fn of(x: f64) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn mul_add(self, y: Self, z: Self) -> Self {
                <$t>::mul_add(self, y, z)
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline(always)]
            fn tanh(self) -> Self {
                <$t>::tanh(self)
            }
            #[inline(always)]
            fn clamp(self, lo: Self, hi: Self) -> Self {
                <$t>::clamp(self, lo, hi)
            }
            #[inline(always)]
            fn weights(layer: &Layer) -> &Weights<Self> {
                &layer.$field
            }
        }
    };
}
real!(f64, 1e150, false, f64);
real!(f32, 1e18, true, f32);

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

/// One affine layer y = W x + b, in f64 (as trained and stored) and rounded to f32 (for the
/// fields' kernel).
#[derive(Debug, Clone, PartialEq)]
#[doc(hidden)]
pub struct Layer {
    pub(crate) rows: usize,
    pub(crate) cols: usize,
    pub(crate) f64: Weights<f64>,
    pub(crate) f32: Weights<f32>,
}

/// A layer's W and b in one precision, W stored both by rows and by columns so that W x and
/// Wᵀ y are both sums of contiguous columns (vectorised without reordering any sum).
#[derive(Debug, Clone, PartialEq)]
#[doc(hidden)]
pub struct Weights<S> {
    /// W row-major: row r is `by_row[r·cols..(r+1)·cols]` (a column of Wᵀ).
    pub(crate) by_row: Vec<S>,
    /// W column-major: column c is `by_col[c·rows..(c+1)·rows]`.
    pub(crate) by_col: Vec<S>,
    pub(crate) bias: Vec<S>,
}

impl Layer {
    /// From W row-major.
    pub(crate) fn new(rows: usize, cols: usize, by_row: Vec<f64>, bias: Vec<f64>) -> Self {
        let mut by_col = vec![0.0; rows * cols];
        for r in 0..rows {
            for c in 0..cols {
                by_col[c * rows + r] = by_row[r * cols + c];
            }
        }
        let round = |v: &[f64]| v.iter().map(|&x| x as f32).collect();
        let f32 = Weights { by_row: round(&by_row), by_col: round(&by_col), bias: round(&bias) };
        Self { rows, cols, f64: Weights { by_row, by_col, bias }, f32 }
    }

    /// W row-major and b, as trained.
    pub(crate) fn trained(&self) -> (&[f64], &[f64]) {
        (&self.f64.by_row, &self.f64.bias)
    }

    /// out = W x (+ b if `bias`).
    #[inline]
    fn apply<S: Real>(&self, x: &[S], bias: bool, out: &mut [S]) {
        let w = S::weights(self);
        gemv(&w.by_col, self.rows, self.cols, x, out);
        if bias {
            out.iter_mut().zip(&w.bias).for_each(|(o, b)| *o += *b);
        }
    }

    /// out = Wᵀ y (W row-major is Wᵀ column-major).
    #[inline]
    fn apply_transpose<S: Real>(&self, y: &[S], out: &mut [S]) {
        gemv(&S::weights(self).by_row, self.cols, self.rows, y, out);
    }
}

/// out = A x for A (m × n) column-major: 32 (f32: 64) outputs at a time held in registers
/// while the columns stream past, so each output is loaded and stored once (not once per
/// column). Compiled twice: with AVX2 + FMA, chosen at run time when the CPU has them (≈ 2×
/// faster here), and for the baseline target. The two round differently (fused
/// multiply–adds).
#[inline]
fn gemv<S: Real>(a: &[S], m: usize, n: usize, x: &[S], out: &mut [S]) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        // SAFETY: the CPU has the features the function is compiled for.
        return unsafe { gemv_avx2(a, m, n, x, out) };
    }
    gemv_body::<S, false>(a, m, n, x, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn gemv_avx2<S: Real>(a: &[S], m: usize, n: usize, x: &[S], out: &mut [S]) {
    gemv_body::<S, true>(a, m, n, x, out)
}

#[inline(always)]
fn gemv_body<S: Real, const FMA: bool>(a: &[S], m: usize, n: usize, x: &[S], out: &mut [S]) {
    let (a, x, out) = (&a[..m * n], &x[..n], &mut out[..m]);
    // Eight independent vector accumulators hide the multiply–add latency (one accumulator
    // per vector of rows would wait on itself at every column): 32 rows of f64, 64 of f32.
    let mut rb = 0;
    if S::WIDE {
        while rb + 64 <= m {
            block::<S, FMA, 64>(a, m, x, rb, out);
            rb += 64;
        }
    }
    while rb + 32 <= m {
        block::<S, FMA, 32>(a, m, x, rb, out);
        rb += 32;
    }
    while rb + 8 <= m {
        block::<S, FMA, 8>(a, m, x, rb, out);
        rb += 8;
    }
    if rb < m {
        // The last rows (< 8: a 3-output layer, a 7-joint input), still interleaved.
        let rem = m - rb;
        let mut acc = [S::default(); 8];
        for (c, xc) in x.iter().enumerate() {
            let col = &a[c * m + rb..c * m + m];
            for k in 0..rem {
                acc[k] = madd::<S, FMA>(*xc, col[k], acc[k]);
            }
        }
        out[rb..].copy_from_slice(&acc[..rem]);
    }
}

#[inline(always)]
fn block<S: Real, const FMA: bool, const B: usize>(a: &[S], m: usize, x: &[S], rb: usize, out: &mut [S]) {
    let mut acc = [S::default(); B];
    for (c, xc) in x.iter().enumerate() {
        let col: &[S; B] = a[c * m + rb..c * m + rb + B].try_into().expect("B rows");
        for k in 0..B {
            acc[k] = madd::<S, FMA>(*xc, col[k], acc[k]);
        }
    }
    out[rb..rb + B].copy_from_slice(&acc);
}

/// x·y + z: fused where the CPU has FMA.
#[inline(always)]
fn madd<S: Real, const FMA: bool>(x: S, y: S, z: S) -> S {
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
///
/// `S` is the precision the layers run in ([`Network::workspace`]: f64,
/// [`Network::workspace_f32`]: f32). Inputs, outputs and the products' results are f64 either
/// way: only the hidden layers round to f32.
#[derive(Debug, Clone)]
pub struct Workspace<S: Real = f64> {
    x: Vec<S>,
    /// Hidden outputs z, layer after layer (offsets in `starts`).
    z: Vec<S>,
    gain: Vec<S>,
    starts: Vec<usize>,
    y: Vec<f64>,
    /// The output layer's result before its scaling (f32: rounded once, then scaled in f64).
    raw: Vec<S>,
    a: Vec<S>,
    b: Vec<S>,
}

impl<S: Real> Workspace<S> {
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

    /// A workspace sized for this network, in f64.
    pub fn workspace(&self) -> Workspace {
        self.workspace_in()
    }

    /// A workspace whose hidden layers run in f32 (the fields' kernel: see BENCHMARKS.md for
    /// what it costs in accuracy, and saves in time).
    pub fn workspace_f32(&self) -> Workspace<f32> {
        self.workspace_in()
    }

    fn workspace_in<S: Real>(&self) -> Workspace<S> {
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
            x: vec![S::default(); self.inputs()],
            z: vec![S::default(); total],
            gain: vec![S::default(); total],
            starts,
            y: vec![0.0; self.outputs()],
            raw: vec![S::default(); self.outputs()],
            a: vec![S::default(); widest],
            b: vec![S::default(); widest],
        }
    }

    /// Eq. (A18): the prediction x(q), kept in `ws` with the hidden gains g′(ĥ) that the
    /// products then reuse. Panics if `q` has another length than [`inputs`](Self::inputs)
    /// (a programming error; fields check the body's DoF once, when a gesture begins).
    pub fn forward<'w, S: Real>(&self, q: &[f64], ws: &'w mut Workspace<S>) -> &'w [f64] {
        assert_eq!(q.len(), self.inputs(), "network input length");
        for (i, x) in ws.x.iter_mut().enumerate() {
            *x = S::of((q[i] - self.input.offset[i]) / self.input.scale[i]);
        }
        let g = self.architecture.activation;
        let hidden = self.layers.len() - 1;
        for l in 0..hidden {
            let (done, rest) = ws.z.split_at_mut(ws.starts[l]);
            let input: &[S] = if l == 0 { &ws.x } else { &done[ws.starts[l - 1]..] };
            let h = &mut rest[..self.layers[l].rows];
            self.layers[l].apply(input, true, h);
            let gain = &mut ws.gain[ws.starts[l]..ws.starts[l + 1]];
            // The match outside the loop: each loop is then one activation, vectorised.
            match g {
                Activation::Tanh => {
                    h.iter_mut().zip(gain).for_each(|(hj, gj)| (*hj, *gj) = Activation::Tanh.eval_in(*hj))
                }
                Activation::Algebraic => {
                    h.iter_mut().zip(gain).for_each(|(hj, gj)| (*hj, *gj) = Activation::Algebraic.eval_in(*hj))
                }
            }
        }
        let last = &self.layers[hidden];
        let z = &ws.z[ws.starts[hidden - 1]..ws.starts[hidden]];
        last.apply(z, true, &mut ws.raw);
        for (k, y) in ws.y.iter_mut().enumerate() {
            *y = self.output.offset[k] + self.output.scale[k] * ws.raw[k].to_f64();
        }
        &ws.y
    }

    /// Eq. (A21): out = J q̇ at the posture of the last [`forward`](Self::forward), from the
    /// gains it left in `ws`: H = w q̇, Z = g′(ĥ)·H, ṗ = W Z, layer after layer.
    pub fn jacobian_product<S: Real>(&self, ws: &mut Workspace<S>, qdot: &[f64], out: &mut [f64]) {
        assert_eq!(qdot.len(), self.inputs(), "network input length");
        assert_eq!(out.len(), self.outputs(), "network output length");
        let Workspace { gain, starts, raw, a, b, .. } = ws;
        let n0 = self.inputs();
        for i in 0..n0 {
            a[i] = S::of(qdot[i] / self.input.scale[i]);
        }
        let hidden = self.layers.len() - 1;
        let mut width = n0;
        for l in 0..hidden {
            let layer = &self.layers[l];
            layer.apply(&a[..width], false, &mut b[..layer.rows]);
            for (bj, gj) in b[..layer.rows].iter_mut().zip(&gain[starts[l]..starts[l + 1]]) {
                *bj *= *gj;
            }
            std::mem::swap(a, b);
            width = layer.rows;
        }
        self.layers[hidden].apply(&a[..width], false, raw);
        for (k, o) in out.iter_mut().enumerate() {
            *o = raw[k].to_f64() * self.output.scale[k];
        }
    }

    /// Eq. (A23): τ += Jᵀ F at the posture of the last [`forward`](Self::forward), from the same
    /// gains: Φ = Wᵀ F, Ψ = g′(ĥ)·Φ, τ = wᵀ Ψ, layer after layer back to the inputs.
    pub fn add_transpose_product<S: Real>(&self, ws: &mut Workspace<S>, force: &[f64], tau: &mut [f64]) {
        assert_eq!(force.len(), self.outputs(), "network output length");
        assert_eq!(tau.len(), self.inputs(), "network input length");
        let Workspace { gain, starts, a, b, .. } = ws;
        let m = self.outputs();
        for k in 0..m {
            a[k] = S::of(force[k] * self.output.scale[k]);
        }
        let mut width = m;
        for l in (1..self.layers.len()).rev() {
            let layer = &self.layers[l];
            layer.apply_transpose(&a[..width], &mut b[..layer.cols]);
            for (bj, gj) in b[..layer.cols].iter_mut().zip(&gain[starts[l - 1]..starts[l]]) {
                *bj *= *gj;
            }
            std::mem::swap(a, b);
            width = layer.cols;
        }
        self.layers[0].apply_transpose(&a[..width], &mut b[..self.inputs()]);
        for (i, t) in tau.iter_mut().enumerate() {
            *t += b[i].to_f64() / self.input.scale[i];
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
    pub(crate) fn jacobian_transpose_from_gains<S: Real>(&self, ws: &mut Workspace<S>, jt: &mut DMatrix<f64>) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A 7-64-64-3 algebraic network with weights of the scale training leaves (uniform in
    /// ±2/√fan-in, biases ±0.5), inputs scaled as by a joint range, outputs as by a workspace.
    fn network(seed: u64) -> Network {
        let mut state = seed;
        let mut uniform = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let widths = [7, 64, 64, 3];
        let layers = widths
            .windows(2)
            .map(|w| {
                let (cols, rows) = (w[0], w[1]);
                let spread = 2.0 / (cols as f64).sqrt();
                let weights = (0..rows * cols).map(|_| spread * uniform()).collect();
                Layer::new(rows, cols, weights, (0..rows).map(|_| 0.5 * uniform()).collect())
            })
            .collect();
        Network {
            architecture: Architecture {
                inputs: 7,
                hidden: vec![64, 64],
                output: Output::Position,
                activation: Activation::Algebraic,
            },
            joints: (0..7).map(|i| format!("j{i}")).collect(),
            frame: "tip".into(),
            input: Scaling { offset: vec![0.1; 7], scale: vec![1.7; 7] },
            output: Scaling { offset: vec![0.2, -0.1, 0.5], scale: vec![0.4, 0.3, 0.35] },
            layers,
            report: None,
        }
    }

    /// |A||v| for A row-major (rows × cols), or |A|ᵀ|v| with `transpose`.
    fn abs_product(a: &[f64], rows: usize, cols: usize, v: &[f64], transpose: bool) -> Vec<f64> {
        let (n, m) = if transpose { (cols, rows) } else { (rows, cols) };
        (0..n)
            .map(|i| {
                (0..m)
                    .map(|k| if transpose { a[k * cols + i] } else { a[i * cols + k] })
                    .zip(v)
                    .map(|(w, x)| (w * x).abs())
                    .sum()
            })
            .collect()
    }

    /// The f32 kernel against a first-order running error bound computed alongside the f64
    /// pass (Higham, *Accuracy and Stability of Numerical Algorithms*, §3.1): a sum of n
    /// products with f32 weights (each rounded once, u = 2⁻²⁴) errs by at most
    /// γ_{n+2}·(|W||z| + |b|), γ_k = ku/(1 − ku), plus |W| times the error already in z. The
    /// algebraic sigmoid g = h/√(1 + h²) is 1-Lipschitz and costs 5 roundings (h², 1 + ·, √,
    /// 1/·, h·r); g′ = r³ has |g″| ≤ 0.86 and costs 7. No tolerance is chosen: the bound is
    /// computed, and the f32 result must lie inside it at every posture and force tried. (A
    /// worst-case bound: the errors measured are at most 7e-4 of it, as rounding errors
    /// mostly cancel; a wrong weight or gain in the kernel would exceed it by orders.)
    #[test]
    fn the_f32_kernel_errs_within_its_rounding_bound() {
        let u = f64::from(f32::EPSILON) / 2.0;
        let gamma = |n: usize| n as f64 * u / (1.0 - n as f64 * u);
        for seed in 1..=4 {
            let net = network(seed);
            let (mut ws, mut ws32) = (net.workspace(), net.workspace_f32());
            for trial in 0..20 {
                let t = (seed * 20 + trial) as f64;
                let q: Vec<f64> = (0..7).map(|i| 2.5 * (0.7 * t + 1.3 * i as f64).sin()).collect();
                let force = [(0.9 * t).cos(), (1.7 * t).sin(), 0.5 + (0.3 * t).sin()];
                let y64 = net.forward(&q, &mut ws).to_vec();
                let y32 = net.forward(&q, &mut ws32).to_vec();
                let (mut tau64, mut tau32) = (vec![0.0; 7], vec![0.0; 7]);
                net.add_transpose_product(&mut ws, &force, &mut tau64);
                net.add_transpose_product(&mut ws32, &force, &mut tau32);

                // Forward: (value, error bound) of z and of g′ layer by layer.
                let mut z: Vec<f64> = ws.x.clone();
                let mut ez: Vec<f64> = z.iter().map(|x| u * x.abs()).collect();
                let (mut gains, mut egains) = (Vec::new(), Vec::new());
                for l in 0..net.layers.len() {
                    let layer = &net.layers[l];
                    let w = &layer.f64;
                    let wz = abs_product(&w.by_row, layer.rows, layer.cols, &z, false);
                    let we = abs_product(&w.by_row, layer.rows, layer.cols, &ez, false);
                    let h: Vec<f64> = (0..layer.rows)
                        .map(|r| (0..layer.cols).map(|c| w.by_row[r * layer.cols + c] * z[c]).sum::<f64>() + w.bias[r])
                        .collect();
                    let eh: Vec<f64> =
                        (0..layer.rows).map(|r| we[r] + gamma(layer.cols + 2) * (wz[r] + w.bias[r].abs())).collect();
                    if l + 1 == net.layers.len() {
                        for k in 0..3 {
                            let bound = net.output.scale[k] * eh[k] + 4.0 * f64::EPSILON * y64[k].abs();
                            assert!((y32[k] - y64[k]).abs() <= bound, "y[{k}]: {} > {bound}", (y32[k] - y64[k]).abs());
                        }
                        break;
                    }
                    let (g, gp): (Vec<f64>, Vec<f64>) = h.iter().map(|&h| Activation::Algebraic.eval(h)).unzip();
                    ez = (0..layer.rows).map(|r| eh[r] + 5.0 * u * g[r].abs()).collect();
                    egains.push((0..layer.rows).map(|r| 0.86 * eh[r] + 7.0 * u * gp[r]).collect::<Vec<f64>>());
                    gains.push(gp);
                    z = g;
                }

                // Backward, Eq. (A23): a ← g′ ⊙ (Wᵀ a), from a = scale·F.
                let mut a: Vec<f64> = (0..3).map(|k| force[k] * net.output.scale[k]).collect();
                let mut ea: Vec<f64> = a.iter().map(|x| u * x.abs()).collect();
                for l in (0..net.layers.len()).rev() {
                    let layer = &net.layers[l];
                    let w = &layer.f64.by_row;
                    let b: Vec<f64> =
                        (0..layer.cols).map(|c| (0..layer.rows).map(|r| w[r * layer.cols + c] * a[r]).sum()).collect();
                    let wa = abs_product(w, layer.rows, layer.cols, &a, true);
                    let we = abs_product(w, layer.rows, layer.cols, &ea, true);
                    let eb: Vec<f64> = (0..layer.cols).map(|c| we[c] + gamma(layer.rows + 1) * wa[c]).collect();
                    if l == 0 {
                        for i in 0..7 {
                            let bound = eb[i] / net.input.scale[i] + 4.0 * f64::EPSILON * tau64[i].abs();
                            let err = (tau32[i] - tau64[i]).abs();
                            assert!(err <= bound, "τ[{i}]: {err} > {bound}");
                        }
                        break;
                    }
                    let (g, eg) = (&gains[l - 1], &egains[l - 1]);
                    ea = (0..layer.cols).map(|c| g[c] * eb[c] + b[c].abs() * eg[c] + u * (g[c] * b[c]).abs()).collect();
                    a = (0..layer.cols).map(|c| g[c] * b[c]).collect();
                }
            }
        }
    }
}
