//! The network both ways (Eqs. A18, A21, A23) against finite differences of its own forward
//! pass, the adjoint identity, files, and bad input.

use pmp_chain::{Model, OptionError};
use pmp_neural::{
    Activation, Babbling, FileProblem, ModelSource, Network, NeuralError, Output, Source, Training, uniform_postures,
};

/// A briefly trained network (its weights are generic, not special: a few iterations from a
/// random start), paper arm → hand position or rotation.
fn network(output: Output, hidden: Vec<usize>, activation: Activation) -> (Network, ModelSource) {
    let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", output).unwrap();
    let data = Babbling { samples: 400, ..Babbling::default() }.run(&mut arm).unwrap();
    let training = Training { hidden, activation, adam_epochs: 3, iterations: 20, ..Training::default() };
    (training.train(&data).unwrap(), arm)
}

#[test]
fn products_match_finite_differences_and_each_other() {
    for (output, hidden, g) in [
        (Output::Position, vec![16], Activation::Tanh),
        (Output::Position, vec![32, 16], Activation::Algebraic),
        (Output::Rotation, vec![24, 24, 8], Activation::Tanh),
    ] {
        let (net, arm) = network(output, hidden, g);
        let (n, m) = (net.inputs(), net.outputs());
        let mut ws = net.workspace();
        for (s, q) in uniform_postures(arm.ranges(), 20, 7).iter().enumerate() {
            let v: Vec<f64> = (0..n).map(|i| ((s * 7 + i) as f64 * 0.37).sin()).collect();
            let f: Vec<f64> = (0..m).map(|k| ((s * 3 + k) as f64 * 1.3).cos()).collect();
            net.forward(q, &mut ws);
            let mut jv = vec![0.0; m];
            net.jacobian_product(&mut ws, &v, &mut jv);
            let mut jtf = vec![0.0; n];
            net.add_transpose_product(&mut ws, &f, &mut jtf);
            // Central differences of the forward pass along v: error O(h²)·|x'''| ≈ 1e-10
            // relative at h = 1e-5 (the net's derivatives are O(1) in normalised units),
            // round-off ε|x|/h ≈ 1e-11; 1e-7 is the acceptance bound of the product.
            let h = 1e-5;
            let shifted = |sign: f64| {
                let qs: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a + sign * h * b).collect();
                net.predict(&qs)
            };
            let (plus, minus) = (shifted(1.0), shifted(-1.0));
            let fd: Vec<f64> = plus.iter().zip(&minus).map(|(a, b)| (a - b) / (2.0 * h)).collect();
            let scale = fd.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-3);
            for k in 0..m {
                assert!((jv[k] - fd[k]).abs() <= 1e-7 * scale, "J v[{k}] = {} vs {} (scale {scale})", jv[k], fd[k]);
            }
            // ⟨Jᵀ F, v⟩ = ⟨F, J v⟩: the same gains both ways, equal to round-off.
            let lhs: f64 = jtf.iter().zip(&v).map(|(a, b)| a * b).sum();
            let rhs: f64 = f.iter().zip(&jv).map(|(a, b)| a * b).sum();
            assert!((lhs - rhs).abs() <= 1e-13 * (lhs.abs() + rhs.abs()).max(1e-3), "{lhs} vs {rhs}");
            // And the dense Jacobian is the same operator.
            let j = net.jacobian(q);
            for k in 0..m {
                let row: f64 = (0..n).map(|i| j[(k, i)] * v[i]).sum();
                assert!((row - jv[k]).abs() <= 1e-12 * scale);
            }
        }
    }
}

#[test]
fn a_network_file_loads_back_bit_exactly_and_bad_files_are_typed_errors() {
    let (net, _) = network(Output::Position, vec![8, 8], Activation::Tanh);
    let dir = std::env::temp_dir().join(format!("pmp-neural-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("net.safetensors");
    net.save(&path).unwrap();
    let back = Network::load(&path).unwrap();
    assert_eq!(back, net, "weights, scaling, architecture and report round-trip exactly");
    let q = [0.1, 0.2, 0.3, 0.4, 0.5, 0.1, -0.2];
    assert_eq!(back.predict(&q), net.predict(&q));

    let bytes = std::fs::read(&path).unwrap();
    let bad = |data: &[u8]| {
        std::fs::write(&path, data).unwrap();
        match Network::load(&path) {
            Err(NeuralError::NetworkFile { problem, .. }) => problem,
            other => panic!("expected a network-file error, got {other:?}"),
        }
    };
    assert!(matches!(bad(&bytes[..bytes.len() / 2]), FileProblem::NotSafetensors(_)), "truncated");
    assert!(matches!(bad(b""), FileProblem::NotSafetensors(_)), "empty");
    // Another architecture: a file from an 8-8 network whose metadata claims 9-8 (same header length).
    let (from, to) = (br#"\"hidden\":[8,8]"#, br#"\"hidden\":[9,8]"#);
    let at = bytes.windows(from.len()).position(|w| w == from).expect("the architecture is in the metadata");
    let mut other = bytes.clone();
    other[at..at + to.len()].copy_from_slice(to);
    let problem = bad(&other);
    assert!(problem.to_string().contains("needs F64 [9, 7]"), "shape mismatch is reported: {problem}");
    assert!(matches!(Network::load(dir.join("missing")), Err(NeuralError::BadFile { .. })));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_training_input_is_a_typed_error() {
    let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", Output::Position).unwrap();
    assert!(matches!(Babbling { samples: 0, ..Babbling::default() }.run(&mut arm), Err(NeuralError::NoSamples(_))));
    assert!(matches!(
        Babbling { samples: 10, noise: f64::NAN, ..Babbling::default() }.run(&mut arm),
        Err(NeuralError::Option(OptionError { name: "noise", .. }))
    ));
    assert!(matches!(ModelSource::new(Model::paper_arm(), "nowhere", Output::Position), Err(NeuralError::Chain(_))));
    let nan = "q1,q2,x,y,z\n0.1,0.2,1,2,3\n0.1,NaN,1,2,3\n";
    assert!(matches!(pmp_neural::Dataset::read_csv(nan, "tip"), Err(NeuralError::BadData { line: 3, .. })));
    let empty = "q1,q2,x,y,z\n";
    assert!(matches!(pmp_neural::Dataset::read_csv(empty, "tip"), Err(NeuralError::NoSamples(_))));
    let one = pmp_neural::Dataset::read_csv("q1,x,y,z\n0.1,1,2,3\n", "tip").unwrap();
    assert!(matches!(Training::default().train(&one), Err(NeuralError::NoSamples(_))));
    let data = Babbling { samples: 50, ..Babbling::default() }.run(&mut arm).unwrap();
    let no_hidden = Training { hidden: vec![], ..Training::default() };
    assert!(matches!(no_hidden.train(&data), Err(NeuralError::HiddenLayers(_))));
    let slow = Training { learning_rate: -1.0, ..Training::default() };
    assert!(matches!(slow.train(&data), Err(NeuralError::Option(OptionError { name: "learning_rate", .. }))));
}

#[test]
fn training_is_reproducible_and_learns() {
    let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", Output::Position).unwrap();
    let data = Babbling { samples: 2000, ..Babbling::default() }.run(&mut arm).unwrap();
    let training = Training { hidden: vec![16, 16], adam_epochs: 5, iterations: 60, ..Training::default() };
    let a = training.train(&data).unwrap();
    let b = training.train(&data).unwrap();
    assert_eq!(a.predict(&[0.0; 7]), b.predict(&[0.0; 7]), "same seed, same weights");
    let mut a = a;
    let (rms, max) = pmp_neural::evaluate(&mut a, &mut arm, 2000, 5).unwrap();
    // The hand's positions spread over ±1.24 m (RMS distance from their mean ≈ 0.7 m); a
    // network that learnt nothing predicts the mean. Two-thirds less is learning, not luck.
    let spread = {
        let (n, ys) = (data.len(), (0..data.len()).map(|i| data.sample(i).1.to_vec()).collect::<Vec<_>>());
        let mean: Vec<f64> = (0..3).map(|k| ys.iter().map(|y| y[k]).sum::<f64>() / n as f64).collect();
        (ys.iter().map(|y| (0..3).map(|k| (y[k] - mean[k]).powi(2)).sum::<f64>()).sum::<f64>() / n as f64).sqrt()
    };
    assert!(rms < spread / 3.0, "test RMS {rms} m against a spread of {spread} m");
    assert!(max.is_finite() && max >= rms);
    assert_eq!(a.report().unwrap().test_rms, Some(rms));
}
