//! Training is deterministic across thread counts: Gauss–Newton's full batch is summed over a
//! fixed number of parts, and its curvature subsample over fixed chunks, in order, whatever the
//! number of threads (issue 25, item 6).

use std::time::Instant;

use pmp_chain::Model;
use pmp_neural::{Babbling, Dataset, ModelSource, Network, Output, Training};
use safetensors::SafeTensors;

/// Every tensor of a network file, by name, as raw bytes (the weights bit for bit).
fn tensors(net: &Network) -> Vec<(String, Vec<u8>)> {
    let bytes = net.to_bytes();
    let file = SafeTensors::deserialize(&bytes).unwrap();
    let mut all: Vec<_> = file.tensors().into_iter().map(|(name, t)| (name, t.data().to_vec())).collect();
    all.sort();
    all
}

fn train_on(threads: usize, training: &Training, data: &Dataset) -> Network {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| training.train(data)).unwrap()
}

#[test]
fn the_same_weights_on_one_two_and_three_threads() {
    let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", Output::Position).unwrap();
    // 3 000 samples: 2 700 to train on, three parts of the full batch (parts of ≤ 1 024), so
    // that two and three threads really split it (and one thread holds two parts at 2).
    let data = Babbling { samples: 3000, ..Babbling::default() }.run(&mut arm).unwrap();
    // An iteration budget and no time limit: the only case where weights can be reproducible.
    let training = Training {
        hidden: vec![12, 10],
        adam_epochs: 2,
        iterations: 25,
        max_seconds: f64::INFINITY,
        ..Training::default()
    };
    let one = train_on(1, &training, &data);
    let reference = tensors(&one);
    for threads in [2, 3] {
        let other = train_on(threads, &training, &data);
        assert_eq!(other.report().unwrap().epochs, one.report().unwrap().epochs, "{threads} threads: iterations");
        assert!(tensors(&other) == reference, "{threads} threads: the weights differ from one thread's");
    }
}

/// The cost of one training run (not a criterion benchmark): `cargo test -p pmp-neural --test
/// determinism -- --ignored --nocapture training_time` (the test profile builds pmp-neural at
/// opt-level 3, its dependencies at 2). 20 000 samples, 7-64-64-3, fixed iterations.
#[test]
#[ignore]
fn training_time() {
    let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", Output::Position).unwrap();
    let data = Babbling { samples: 20_000, ..Babbling::default() }.run(&mut arm).unwrap();
    let training = Training { adam_epochs: 3, iterations: 30, max_seconds: f64::INFINITY, ..Training::default() };
    for run in 0..3 {
        let started = Instant::now();
        let net = training.train(&data).unwrap();
        let r = net.report().unwrap();
        println!(
            "run {run}: {:.3} s ({} epochs+iterations, validation RMS {:.4e} m)",
            started.elapsed().as_secs_f64(),
            r.epochs,
            r.validation_rms
        );
    }
}
