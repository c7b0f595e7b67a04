//! The network file format refuses every malformed file with its typed [`FileProblem`]: the
//! format tag, metadata, missing, extra and misshapen tensors, values that are not finite, scales
//! that are not positive; and no byte mutation of a file panics the loader.

use std::collections::HashMap;

use pmp_chain::Model;
use pmp_neural::{Activation, Babbling, FileProblem, ModelSource, Network, NeuralError, Output, Training};
use safetensors::tensor::{Dtype, SafeTensors, TensorView};

/// A file's parts, to be changed and written back: tensors (name, dtype, shape, bytes) and the
/// metadata.
struct Parts {
    tensors: Vec<(String, Dtype, Vec<usize>, Vec<u8>)>,
    meta: Option<HashMap<String, String>>,
}

impl Parts {
    fn of(net: &Network) -> Self {
        let bytes = net.to_bytes();
        let file = SafeTensors::deserialize(&bytes).unwrap();
        let tensors = file
            .tensors()
            .into_iter()
            .map(|(name, t)| (name, t.dtype(), t.shape().to_vec(), t.data().to_vec()))
            .collect();
        let (_, header) = SafeTensors::read_metadata(&bytes).unwrap();
        Self { tensors, meta: header.metadata().clone() }
    }

    fn bytes(&self) -> Vec<u8> {
        let views = self.tensors.iter().map(|(n, d, s, b)| (n.clone(), TensorView::new(*d, s.clone(), b).unwrap()));
        safetensors::serialize(views, self.meta.clone()).unwrap()
    }

    fn load(&self) -> Result<Network, FileProblem> {
        Network::from_bytes(&self.bytes())
    }

    fn tensor(&mut self, name: &str) -> &mut (String, Dtype, Vec<usize>, Vec<u8>) {
        self.tensors.iter_mut().find(|t| t.0 == name).unwrap()
    }

    /// Sets entry `index` of tensor `name` (f64 little-endian).
    fn set(&mut self, name: &str, index: usize, value: f64) {
        self.tensor(name).3[8 * index..8 * index + 8].copy_from_slice(&value.to_le_bytes());
    }

    fn meta(&mut self) -> &mut HashMap<String, String> {
        self.meta.as_mut().unwrap()
    }
}

fn network() -> Network {
    let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", Output::Position).unwrap();
    let data = Babbling { samples: 200, ..Babbling::default() }.run(&mut arm).unwrap();
    let training = Training {
        hidden: vec![5, 4],
        activation: Activation::Algebraic,
        adam_epochs: 2,
        iterations: 5,
        ..Training::default()
    };
    training.train(&data).unwrap()
}

#[test]
fn the_format_tag_and_the_metadata_are_checked() {
    let net = network();
    let parts = || Parts::of(&net);
    assert_eq!(parts().load().unwrap(), net, "the parts rebuild the file");

    let mut p = parts();
    p.meta().remove("format");
    assert_eq!(p.load(), Err(FileProblem::Format { found: None, expected: "pmp-neural/1" }));
    let mut p = parts();
    p.meta().insert("format".into(), "pmp-neural/2".into());
    assert_eq!(p.load(), Err(FileProblem::Format { found: Some("pmp-neural/2".into()), expected: "pmp-neural/1" }));
    // A safetensors file of someone else's: tensors and no metadata at all.
    let mut p = parts();
    p.meta = None;
    assert!(matches!(p.load(), Err(FileProblem::Format { found: None, .. })));

    for key in ["architecture", "joints", "frame"] {
        let mut p = parts();
        p.meta().remove(key);
        assert!(matches!(p.load(), Err(FileProblem::Metadata { key: k, .. }) if k == key), "missing {key}");
    }
    for (key, text) in [("architecture", "{\"inputs\": 7}"), ("joints", "[1, 2]"), ("report", "[]")] {
        let mut p = parts();
        p.meta().insert(key.into(), text.into());
        assert!(matches!(p.load(), Err(FileProblem::Metadata { key: k, .. }) if k == key), "malformed {key}");
    }
    let mut p = parts();
    p.meta().insert("joints".into(), "[\"a\", \"b\"]".into());
    assert!(matches!(p.load(), Err(FileProblem::Metadata { key: "joints", .. })), "2 names for 7 inputs");
    let mut p = parts();
    let arch = p.meta()["architecture"].replace("\"hidden\":[5,4]", "\"hidden\":[5,0]");
    p.meta().insert("architecture".into(), arch);
    assert!(matches!(p.load(), Err(FileProblem::Metadata { key: "architecture", .. })), "an empty layer");
}

#[test]
fn missing_extra_misshapen_and_non_finite_tensors_are_refused() {
    let net = network();
    let parts = || Parts::of(&net);

    let mut p = parts();
    p.tensors.retain(|t| t.0 != "layer1.bias");
    assert_eq!(p.load(), Err(FileProblem::MissingTensor("layer1.bias".into())));
    let mut p = parts();
    p.tensors.retain(|t| t.0 != "output.scale");
    assert_eq!(p.load(), Err(FileProblem::MissingTensor("output.scale".into())));

    // An extra layer's tensors (as a deeper network would have), or any other name.
    let mut p = parts();
    p.tensors.push(("layer3.weight".into(), Dtype::F64, vec![1], 1f64.to_le_bytes().to_vec()));
    p.tensors.push(("comment".into(), Dtype::U8, vec![2], vec![1, 2]));
    assert_eq!(p.load(), Err(FileProblem::ExtraTensors(vec!["comment".into(), "layer3.weight".into()])));

    // W of layer 0 is 5 × 7: stored as 7 × 5 (the same bytes), or as f32.
    let mut p = parts();
    p.tensor("layer0.weight").2 = vec![7, 5];
    assert!(
        matches!(p.load(), Err(FileProblem::Shape { name, expected, .. }) if name == "layer0.weight" && expected == [5, 7])
    );
    let mut p = parts();
    let t = p.tensor("layer2.bias");
    (t.1, t.2) = (Dtype::F32, vec![6]); // 3 f64 = 6 f32
    assert!(matches!(p.load(), Err(FileProblem::Shape { name, .. }) if name == "layer2.bias"));

    for (name, index, value) in [
        ("layer0.weight", 11, f64::NAN),
        ("layer1.bias", 3, f64::INFINITY),
        ("layer2.weight", 0, f64::NEG_INFINITY),
        ("input.offset", 6, f64::NAN),
        ("output.offset", 2, f64::INFINITY),
        ("input.scale", 1, f64::NAN),
    ] {
        let mut p = parts();
        p.set(name, index, value);
        match p.load() {
            Err(FileProblem::NotFinite { name: n, index: i, value: v }) => {
                assert_eq!((n.as_str(), i), (name, index));
                assert!(!v.is_finite());
            }
            other => panic!("{name}[{index}] = {value}: {other:?}"),
        }
    }
}

#[test]
fn scales_that_are_not_positive_and_normal_are_refused() {
    let net = network();
    for (name, index, value) in [
        ("input.scale", 0, 0.0),
        ("input.scale", 4, -0.0),
        ("input.scale", 6, -1.5),
        ("input.scale", 2, 1e-310), // subnormal: 1/s overflows
        ("output.scale", 0, 0.0),
        ("output.scale", 2, -2.0),
    ] {
        let mut p = Parts::of(&net);
        p.set(name, index, value);
        match p.load() {
            Err(FileProblem::Scale { name: n, index: i, value: v }) => {
                assert_eq!((n.as_str(), i), (name, index));
                assert_eq!(v.to_bits(), value.to_bits());
            }
            other => panic!("{name}[{index}] = {value}: {other:?}"),
        }
    }
}

#[test]
fn a_file_on_disk_names_its_path_and_no_byte_mutation_panics() {
    let net = network();
    let dir = std::env::temp_dir().join(format!("pmp-neural-format-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("other.safetensors");
    let mut p = Parts::of(&net);
    p.meta().insert("format".into(), "pmp-neural/0".into());
    std::fs::write(&path, p.bytes()).unwrap();
    match Network::load(&path) {
        Err(e @ NeuralError::NetworkFile { .. }) => {
            let text = e.to_string();
            assert!(text.contains("other.safetensors") && text.contains("pmp-neural/0"), "{text}");
        }
        other => panic!("{other:?}"),
    }
    std::fs::remove_dir_all(&dir).ok();

    // Every byte of the file, set to three values: each parse is a network or a typed problem
    // (a panic fails the test). The header is where a mutation can reach the parser's checks.
    let bytes = net.to_bytes();
    let (mut ok, mut refused) = (0, 0);
    for at in 0..bytes.len() {
        for value in [0u8, 0x7f, 0xff] {
            let mut mutant = bytes.clone();
            mutant[at] = value;
            match Network::from_bytes(&mutant) {
                Ok(_) => ok += 1,
                Err(_) => refused += 1,
            }
        }
    }
    assert_eq!(ok + refused, 3 * bytes.len());
    assert!(refused > 0 && ok > 0, "{ok} loaded, {refused} refused");
}
