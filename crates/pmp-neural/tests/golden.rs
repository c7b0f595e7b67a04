//! Golden network files: two small networks written once (`tests/golden/*.safetensors`) and
//! their outputs at fixed postures (`tests/golden/*.json`): the forward model x(q) (Eq. A18),
//! J q̇ (Eq. A21) and Jᵀ F (Eq. A23). Every release must load them and predict the same, to the
//! rounding bound derived below. A network written today is thereby read the same way later.
//!
//! Regenerate (a format change: only when the file format or these networks change on
//! purpose, with the tag in `src/file.rs` raised if old files no longer load):
//!
//! ```text
//! cargo test -p pmp-neural --test golden -- --ignored write_golden_files
//! ```
//!
//! The networks use the algebraic activation g(h) = h/√(1 + h²): it takes only +, ×, / and √,
//! which IEEE 754 rounds correctly on every CPU, whereas tanh comes from the platform's libm.

use std::path::PathBuf;

use pmp_chain::Model;
use pmp_neural::{Activation, Babbling, ModelSource, Network, Output, Source, Training, uniform_postures};
use safetensors::SafeTensors;
use serde_json::{Value, json};

/// The golden networks: (name, output, hidden widths).
const GOLDEN: [(&str, Output, [usize; 2]); 2] =
    [("paper_arm_position", Output::Position, [8, 6]), ("paper_arm_rotation", Output::Rotation, [8, 7])];

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// The velocity and force probed at posture `s` (any fixed numbers do).
fn probes(s: usize, n: usize, m: usize) -> (Vec<f64>, Vec<f64>) {
    let qdot = (0..n).map(|i| ((s * 7 + i) as f64 * 0.37).sin()).collect();
    let force = (0..m).map(|k| ((s * 3 + k) as f64 * 1.3).cos()).collect();
    (qdot, force)
}

/// (x(q), J q̇, Jᵀ F) through the network's own API.
fn outputs(net: &Network, q: &[f64], qdot: &[f64], force: &[f64]) -> [Vec<f64>; 3] {
    let mut ws = net.workspace();
    let x = net.forward(q, &mut ws).to_vec();
    let mut jv = vec![0.0; net.outputs()];
    net.jacobian_product(&mut ws, qdot, &mut jv);
    let mut jtf = vec![0.0; net.inputs()];
    net.add_transpose_product(&mut ws, force, &mut jtf);
    [x, jv, jtf]
}

/// Writes the golden files (see the module's documentation). Not a test: `#[ignore]`d.
#[test]
#[ignore]
fn write_golden_files() {
    std::fs::create_dir_all(golden_dir()).unwrap();
    for (name, output, hidden) in GOLDEN {
        let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", output).unwrap();
        let data = Babbling { samples: 400, seed: 25, ..Babbling::default() }.run(&mut arm).unwrap();
        let training = Training {
            hidden: hidden.to_vec(),
            activation: Activation::Algebraic,
            adam_epochs: 5,
            iterations: 40,
            max_seconds: f64::INFINITY,
            seed: 25,
            ..Training::default()
        };
        let net = training.train(&data).unwrap();
        net.save(golden_dir().join(format!("{name}.safetensors"))).unwrap();
        let samples: Vec<Value> = uniform_postures(arm.ranges(), 6, 25)
            .iter()
            .enumerate()
            .map(|(s, q)| {
                let (qdot, force) = probes(s, net.inputs(), net.outputs());
                let [x, jv, jtf] = outputs(&net, q, &qdot, &force);
                json!({ "q": q, "qdot": qdot, "force": force, "x": x, "j_qdot": jv, "jt_force": jtf })
            })
            .collect();
        let record = json!({
            "regenerate": "cargo test -p pmp-neural --test golden -- --ignored write_golden_files",
            "architecture": net.architecture().describe(),
            "joints": net.joints(),
            "frame": net.frame(),
            "samples": samples,
        });
        let text = serde_json::to_string_pretty(&record).unwrap() + "\n";
        std::fs::write(golden_dir().join(format!("{name}.json")), text).unwrap();
    }
}

/// Unit round-off u = ε/2 and γ_n = n u/(1 − n u) (Higham, *Accuracy and Stability of Numerical
/// Algorithms*, §3.1).
const U: f64 = f64::EPSILON / 2.0;
fn gamma(n: usize) -> f64 {
    n as f64 * U / (1.0 - n as f64 * U)
}

/// A computed value v and a bound e on its distance to the exact value: |v − exact| ≤ e.
type Bounded = Vec<(f64, f64)>;

/// The network as its file stores it, evaluated here a second time with a first-order error
/// bound carried along (a priori, so it holds for any summation order, fused or not).
struct Reference {
    /// (rows, cols, W row-major, b) per layer.
    layers: Vec<(usize, usize, Vec<f64>, Vec<f64>)>,
    input: (Vec<f64>, Vec<f64>),
    output: (Vec<f64>, Vec<f64>),
}

/// max |g″| of g(h) = h/√(1 + h²): g″ = −3h(1 + h²)^(−5/2), largest at h = ½, 1.5·1.25^(−2.5)
/// = 0.8587.
const MAX_G2: f64 = 0.8587;

impl Reference {
    fn read(bytes: &[u8], layers: usize) -> Self {
        let file = SafeTensors::deserialize(bytes).unwrap();
        let tensor = |name: &str| -> (Vec<usize>, Vec<f64>) {
            let t = file.tensor(name).unwrap();
            let v = t.data().chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect();
            (t.shape().to_vec(), v)
        };
        let layers = (0..layers)
            .map(|l| {
                let (shape, w) = tensor(&format!("layer{l}.weight"));
                (shape[0], shape[1], w, tensor(&format!("layer{l}.bias")).1)
            })
            .collect();
        let pair = |n: &str| (tensor(&format!("{n}.offset")).1, tensor(&format!("{n}.scale")).1);
        Self { layers, input: pair("input"), output: pair("output") }
    }

    /// y = W x (+ b), with W transposed if `transpose`. A dot product of n terms, in any order
    /// and with or without FMA, is within γ_n Σ|wᵢ xᵢ| of its exact value (Higham Eq. 3.5); the
    /// bias is one more term. The input's own error propagates as |W| e_x.
    fn affine(&self, l: usize, x: &[(f64, f64)], bias: bool, transpose: bool) -> Bounded {
        let (rows, cols, w, b) = &self.layers[l];
        let (outs, ins) = if transpose { (*cols, *rows) } else { (*rows, *cols) };
        let at = |o: usize, i: usize| if transpose { w[i * cols + o] } else { w[o * cols + i] };
        (0..outs)
            .map(|o| {
                let (mut v, mut magnitude, mut propagated) = (0.0, 0.0, 0.0);
                for (i, &(xi, ei)) in x.iter().enumerate().take(ins) {
                    v += at(o, i) * xi;
                    magnitude += (at(o, i) * xi).abs();
                    propagated += at(o, i).abs() * ei;
                }
                let terms = if bias { ins + 1 } else { ins };
                if bias {
                    v += b[o];
                    magnitude += b[o].abs();
                }
                (v, propagated + gamma(terms) * magnitude)
            })
            .collect()
    }

    /// g(h) and g′(h) of Eq. (A19), computed as the network does (r = 1/√(1 + h²), g = h r,
    /// g′ = r r r). Rounding: 1 + h² carries ≤ 2u, its square root ≤ 2u, r ≤ 3u, so g ≤ 4u
    /// relative and g′ ≤ 11u. Propagation: |g′| ≤ 1 and |g″| ≤ MAX_G2.
    fn activate(h: &[(f64, f64)]) -> (Bounded, Bounded) {
        h.iter()
            .map(|&(h, e)| {
                let r = 1.0 / (1.0 + h * h).sqrt();
                let (z, gain) = (h * r, r * r * r);
                ((z, e + gamma(4) * z.abs()), (gain, MAX_G2 * e + gamma(11) * gain))
            })
            .unzip()
    }

    /// c = a ⊙ g: |a||e_g| + |g||e_a| + u|c| (first order).
    fn times(a: &[(f64, f64)], g: &[(f64, f64)]) -> Bounded {
        a.iter().zip(g).map(|(&(a, ea), &(g, eg))| (a * g, a.abs() * eg + g.abs() * ea + U * (a * g).abs())).collect()
    }

    /// (x(q), J q̇, Jᵀ F), each value with its bound.
    fn evaluate(&self, q: &[f64], qdot: &[f64], force: &[f64]) -> [Bounded; 3] {
        let (offset, scale) = &self.input;
        // (q − o)/s: two roundings.
        let mut x: Bounded =
            q.iter().zip(offset).zip(scale).map(|((q, o), s)| (q - o) / s).map(|v| (v, gamma(2) * v.abs())).collect();
        let hidden = self.layers.len() - 1;
        let mut gains = Vec::new();
        for l in 0..hidden {
            let (z, gain) = Self::activate(&self.affine(l, &x, true, false));
            x = z;
            gains.push(gain);
        }
        let (offset, scale) = &self.output;
        // o + s y: two roundings, on |o| + |s y|.
        let y = self.affine(hidden, &x, true, false);
        let y = y
            .iter()
            .zip(offset)
            .zip(scale)
            .map(|((&(y, e), o), s)| (o + s * y, s.abs() * e + gamma(2) * (o.abs() + (s * y).abs())))
            .collect();
        // J q̇ (Eq. A21): q̇/s, then W, ⊙ g′ layer by layer, then W and × s.
        let mut a: Bounded = qdot.iter().zip(&self.input.1).map(|(v, s)| (v / s, U * (v / s).abs())).collect();
        for (l, gain) in gains.iter().enumerate().take(hidden) {
            a = Self::times(&self.affine(l, &a, false, false), gain);
        }
        let jv = self
            .affine(hidden, &a, false, false)
            .iter()
            .zip(scale)
            .map(|(&(v, e), s)| (v * s, s.abs() * e + U * (v * s).abs()))
            .collect();
        // Jᵀ F (Eq. A23): F × s, then Wᵀ, ⊙ g′ back to the inputs, then / s.
        let mut a: Bounded = force.iter().zip(scale).map(|(f, s)| (f * s, U * (f * s).abs())).collect();
        for l in (1..=hidden).rev() {
            a = Self::times(&self.affine(l, &a, false, true), &gains[l - 1]);
        }
        let jtf = self
            .affine(0, &a, false, true)
            .iter()
            .zip(&self.input.1)
            .map(|(&(v, e), s)| (v / s, e / s.abs() + U * (v / s).abs()))
            .collect();
        [y, jv, jtf]
    }
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// The golden files load and predict as stored. Bound: the stored values were computed on some
/// CPU, today's on another (AVX2 + FMA GEMV or the plain one, any summation order): each is
/// within e of the exact value, e the first-order bound [`Reference`] carries, so they differ
/// by ≤ 2e. Second-order terms are ~n u ≈ 1e-15 of e: 2.01 e covers them. e is ~10 u relative
/// for these fan-ins (≤ 9), so a wrong tensor, transposition or scaling fails by many orders.
/// The reference evaluation written here must meet the same bound against the network.
#[test]
fn golden_networks_load_and_predict_as_stored() {
    for (name, output, hidden) in GOLDEN {
        let bytes = std::fs::read(golden_dir().join(format!("{name}.safetensors"))).unwrap();
        assert!(bytes.len() < 8192, "{name}: a few kB, {} bytes", bytes.len());
        let net = Network::from_bytes(&bytes).unwrap();
        let text = std::fs::read_to_string(golden_dir().join(format!("{name}.json"))).unwrap();
        let record: Value = serde_json::from_str(&text).unwrap();
        assert_eq!(net.architecture().output, output);
        assert_eq!(net.architecture().hidden, hidden);
        assert_eq!(record["architecture"], net.architecture().describe());
        assert_eq!(record["frame"], net.frame());
        assert_eq!(record["joints"], json!(net.joints()));
        let reference = Reference::read(&bytes, hidden.len() + 1);
        let samples = record["samples"].as_array().unwrap();
        assert_eq!(samples.len(), 6);
        let mut worst = 0.0f64;
        for (s, sample) in samples.iter().enumerate() {
            let (q, qdot, force) = (numbers(&sample["q"]), numbers(&sample["qdot"]), numbers(&sample["force"]));
            let now = outputs(&net, &q, &qdot, &force);
            let bounded = reference.evaluate(&q, &qdot, &force);
            for (what, (now, bounded)) in ["x", "j_qdot", "jt_force"].into_iter().zip(now.iter().zip(&bounded)) {
                let stored = numbers(&sample[what]);
                assert_eq!(stored.len(), now.len(), "{name} sample {s} {what}");
                for k in 0..now.len() {
                    let (v, e) = bounded[k];
                    let bound = 2.01 * e;
                    assert!(
                        (now[k] - stored[k]).abs() <= bound,
                        "{name} sample {s} {what}[{k}]: {} now, {} stored, bound {bound:e}",
                        now[k],
                        stored[k]
                    );
                    assert!(
                        (v - now[k]).abs() <= bound,
                        "{name} sample {s} {what}[{k}]: reference {v}, network {}",
                        now[k]
                    );
                    if e > 0.0 {
                        worst = worst.max((now[k] - stored[k]).abs() / e);
                    }
                }
            }
        }
        println!("{name}: largest |now − stored| / e = {worst:.3}");
    }
}
