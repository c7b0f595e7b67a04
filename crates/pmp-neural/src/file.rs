//! Trained networks on disk: safetensors (the tensors, f64 little-endian, readable from numpy
//! and PyTorch) with the architecture, joint names, frame and training report as JSON metadata.
//! A network loads back bit-exactly.

use std::collections::HashMap;
use std::path::Path;

use safetensors::tensor::{Dtype, SafeTensors, TensorView};

use crate::network::Layer;
use crate::{Architecture, Network, NeuralError, Scaling, TrainingReport};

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
            tensors.push((format!("layer{l}.weight"), vec![layer.rows, layer.cols], bytes(&layer.by_row)));
            tensors.push((format!("layer{l}.bias"), vec![layer.rows], bytes(&layer.bias)));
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

    /// Reads a network written by [`save`](Self::save).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, NeuralError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let data =
            std::fs::read(path).map_err(|e| NeuralError::BadFile { path: name.clone(), reason: e.to_string() })?;
        Self::from_bytes(&data).map_err(|reason| NeuralError::BadFile { path: name, reason })
    }

    /// Parses safetensors bytes, checking that every tensor has the shape the architecture
    /// says and every value is finite. The error is a reason for [`NeuralError::BadFile`].
    pub fn from_bytes(data: &[u8]) -> Result<Self, String> {
        let (_, header) = SafeTensors::read_metadata(data).map_err(|e| format!("not a safetensors file ({e})"))?;
        let tensors = SafeTensors::deserialize(data).map_err(|e| format!("not a safetensors file ({e})"))?;
        let meta = header.metadata().clone().unwrap_or_default();
        let field = |key: &str| meta.get(key).ok_or_else(|| format!("no `{key}` in the metadata"));
        if field("format")? != FORMAT {
            return Err(format!("format `{}`, expected `{FORMAT}`", field("format")?));
        }
        let parse = |key: &str| -> Result<serde_json::Value, String> {
            serde_json::from_str(field(key)?).map_err(|e| format!("metadata `{key}`: {e}"))
        };
        let architecture: Architecture =
            serde_json::from_value(parse("architecture")?).map_err(|e| format!("metadata `architecture`: {e}"))?;
        let joints: Vec<String> =
            serde_json::from_value(parse("joints")?).map_err(|e| format!("metadata `joints`: {e}"))?;
        let frame = field("frame")?.clone();
        let report: Option<TrainingReport> = match meta.get("report") {
            None => None,
            Some(_) => Some(serde_json::from_value(parse("report")?).map_err(|e| format!("metadata `report`: {e}"))?),
        };
        if architecture.hidden.is_empty() || architecture.hidden.contains(&0) || architecture.inputs == 0 {
            return Err(format!("architecture {} has an empty layer", architecture.describe()));
        }
        if joints.len() != architecture.inputs {
            return Err(format!("{} joint names for {} inputs", joints.len(), architecture.inputs));
        }
        let read = |name: &str, shape: &[usize]| -> Result<Vec<f64>, String> {
            let t = tensors.tensor(name).map_err(|_| format!("no tensor `{name}`"))?;
            if t.dtype() != Dtype::F64 || t.shape() != shape {
                return Err(format!(
                    "tensor `{name}` is {:?} {:?}, architecture {} needs F64 {shape:?}",
                    t.dtype(),
                    t.shape(),
                    architecture.describe()
                ));
            }
            let v: Vec<f64> =
                t.data().chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))).collect();
            if !v.iter().all(|x| x.is_finite()) {
                return Err(format!("tensor `{name}` has a value that is not finite"));
            }
            Ok(v)
        };
        let widths = architecture.widths();
        let mut layers = Vec::new();
        for (l, w) in widths.windows(2).enumerate() {
            let (rows, cols) = (w[1], w[0]);
            layers.push(Layer::new(
                rows,
                cols,
                read(&format!("layer{l}.weight"), &[rows, cols])?,
                read(&format!("layer{l}.bias"), &[rows])?,
            ));
        }
        if tensors.names().len() != 2 * layers.len() + 4 {
            return Err(format!(
                "{} tensors, architecture {} has {}",
                tensors.names().len(),
                architecture.describe(),
                2 * layers.len() + 4
            ));
        }
        let scaling = |name: &str, n: usize| -> Result<Scaling, String> {
            let s = Scaling {
                offset: read(&format!("{name}.offset"), &[n])?,
                scale: read(&format!("{name}.scale"), &[n])?,
            };
            if s.scale.contains(&0.0) {
                return Err(format!("`{name}.scale` has a zero"));
            }
            Ok(s)
        };
        let input = scaling("input", architecture.inputs)?;
        let output = scaling("output", architecture.output.len())?;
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
