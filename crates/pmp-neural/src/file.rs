//! Trained networks on disk: safetensors (the tensors, f64 little-endian, readable from numpy
//! and PyTorch) with the architecture, joint names, frame and training report as JSON metadata.
//! A network loads back bit-exactly.

use std::collections::HashMap;
use std::path::Path;

use safetensors::tensor::{Dtype, SafeTensors, TensorView};

use crate::network::Layer;
use crate::{Architecture, FileProblem, Network, NeuralError, Scaling, TrainingReport};

/// The format tag in the metadata; a file without it is not a pmp network.
const FORMAT: &str = "pmp-neural/1";

fn bytes(v: &[f64]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

impl Network {
    /// The network as safetensors bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut tensors: Vec<(String, Vec<usize>, Vec<u8>)> = Vec::new();
        for (l, layer) in self.layers.iter().enumerate() {
            let (weight, bias) = layer.trained();
            tensors.push((format!("layer{l}.weight"), vec![layer.rows, layer.cols], bytes(weight)));
            tensors.push((format!("layer{l}.bias"), vec![layer.rows], bytes(bias)));
        }
        for (name, s) in [("input", &self.input), ("output", &self.output)] {
            tensors.push((format!("{name}.offset"), vec![s.offset.len()], bytes(&s.offset)));
            tensors.push((format!("{name}.scale"), vec![s.scale.len()], bytes(&s.scale)));
        }
        let json = |v: &dyn erased::Json| v.json();
        let mut meta = HashMap::from([
            ("format".to_owned(), FORMAT.to_owned()),
            ("architecture".to_owned(), json(&self.architecture)),
            ("joints".to_owned(), json(&self.joints)),
            ("frame".to_owned(), self.frame.clone()),
        ]);
        if let Some(r) = &self.report {
            meta.insert("report".to_owned(), json(r));
        }
        let views = tensors.iter().map(|(name, shape, data)| {
            (name.clone(), TensorView::new(Dtype::F64, shape.clone(), data).expect("shape matches data"))
        });
        safetensors::serialize(views, Some(meta)).expect("f64 tensors always serialise")
    }

    /// Writes the network to `path`, atomically (pmp-io): an interrupted or failed save leaves
    /// the old file (or none), never a truncated one that [`load`](Self::load) would refuse.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), NeuralError> {
        Ok(pmp_io::write(path, self.to_bytes())?)
    }

    /// Reads a network written by [`save`](Self::save): an I/O failure is
    /// [`NeuralError::BadFile`], contents that are not a valid network
    /// [`NeuralError::NetworkFile`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self, NeuralError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let data =
            std::fs::read(path).map_err(|e| NeuralError::BadFile { path: name.clone(), reason: e.to_string() })?;
        Self::from_bytes(&data).map_err(|problem| NeuralError::NetworkFile { path: name, problem })
    }

    /// Parses safetensors bytes. Refused, each with its [`FileProblem`]: another format tag or
    /// none, missing or malformed metadata, a missing, extra or misshapen tensor, a value that is
    /// not finite, a scale that is not positive and normal. Never panics on any input.
    pub fn from_bytes(data: &[u8]) -> Result<Self, FileProblem> {
        let not_safetensors = |e: safetensors::SafeTensorError| FileProblem::NotSafetensors(e.to_string());
        let (_, header) = SafeTensors::read_metadata(data).map_err(not_safetensors)?;
        let tensors = SafeTensors::deserialize(data).map_err(not_safetensors)?;
        let meta = header.metadata().clone().unwrap_or_default();
        match meta.get("format") {
            Some(tag) if tag == FORMAT => {}
            found => return Err(FileProblem::Format { found: found.cloned(), expected: FORMAT }),
        }
        let field =
            |key: &'static str| meta.get(key).ok_or_else(|| FileProblem::Metadata { key, reason: "missing".into() });
        fn parse<T: serde::de::DeserializeOwned>(key: &'static str, text: &str) -> Result<T, FileProblem> {
            serde_json::from_str(text).map_err(|e| FileProblem::Metadata { key, reason: e.to_string() })
        }
        let architecture: Architecture = parse("architecture", field("architecture")?)?;
        let joints: Vec<String> = parse("joints", field("joints")?)?;
        let frame = field("frame")?.clone();
        let report: Option<TrainingReport> = meta.get("report").map(|r| parse("report", r)).transpose()?;
        if architecture.hidden.is_empty() || architecture.hidden.contains(&0) || architecture.inputs == 0 {
            let reason = format!("{} has an empty layer", architecture.describe());
            return Err(FileProblem::Metadata { key: "architecture", reason });
        }
        if joints.len() != architecture.inputs {
            let reason = format!("{} joint names for {} inputs", joints.len(), architecture.inputs);
            return Err(FileProblem::Metadata { key: "joints", reason });
        }
        let read = |name: &str, shape: &[usize]| -> Result<Vec<f64>, FileProblem> {
            let t = tensors.tensor(name).map_err(|_| FileProblem::MissingTensor(name.to_owned()))?;
            if t.dtype() != Dtype::F64 || t.shape() != shape {
                return Err(FileProblem::Shape {
                    name: name.to_owned(),
                    found: format!("{:?} {:?}", t.dtype(), t.shape()),
                    expected: shape.to_vec(),
                    architecture: architecture.describe(),
                });
            }
            let v: Vec<f64> =
                t.data().chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))).collect();
            match v.iter().position(|x| !x.is_finite()) {
                Some(index) => Err(FileProblem::NotFinite { name: name.to_owned(), index, value: v[index] }),
                None => Ok(v),
            }
        };
        let widths = architecture.widths();
        let mut expected = Vec::new();
        let mut layers = Vec::new();
        for (l, w) in widths.windows(2).enumerate() {
            let (rows, cols) = (w[1], w[0]);
            let (weight, bias) = (format!("layer{l}.weight"), format!("layer{l}.bias"));
            layers.push(Layer::new(rows, cols, read(&weight, &[rows, cols])?, read(&bias, &[rows])?));
            expected.extend([weight, bias]);
        }
        let scaling = |name: &str, n: usize| -> Result<Scaling, FileProblem> {
            let scale_name = format!("{name}.scale");
            let s = Scaling { offset: read(&format!("{name}.offset"), &[n])?, scale: read(&scale_name, &[n])? };
            // Inputs are divided by their scales (Eq. A18's normalisation) and Jᵀ F divides by
            // them too: zero or subnormal gives infinities, negative would mirror a joint.
            match s.scale.iter().position(|x| !(x.is_normal() && *x > 0.0)) {
                Some(index) => Err(FileProblem::Scale { name: scale_name, index, value: s.scale[index] }),
                None => Ok(s),
            }
        };
        let input = scaling("input", architecture.inputs)?;
        let output = scaling("output", architecture.output.len())?;
        for name in ["input", "output"] {
            expected.extend([format!("{name}.offset"), format!("{name}.scale")]);
        }
        let mut extra: Vec<String> =
            tensors.names().into_iter().filter(|n| !expected.iter().any(|e| e == n)).map(str::to_owned).collect();
        if !extra.is_empty() {
            extra.sort();
            return Err(FileProblem::ExtraTensors(extra));
        }
        Ok(Self { architecture, joints, frame, input, output, layers, report })
    }
}

/// JSON text of the metadata values (they are plain data: serialisation cannot fail).
mod erased {
    pub trait Json {
        fn json(&self) -> String;
    }
    impl<T: serde::Serialize> Json for T {
        fn json(&self) -> String {
            serde_json::to_string(self).expect("plain data serialises")
        }
    }
}
