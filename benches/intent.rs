//! Intention reading (pmp-intent): one ranking of 6 candidate goals from 50 observed samples of
//! a reach by the evaluation's PMP generator (other gains; the observer infers its own start
//! posture), on all cores and on one thread; and its parts: the 6 covert gestures, the fits;
//! and one streaming update at the 100th sample (a refit of both families of every candidate).

use std::hint::black_box;
use std::sync::Arc;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use pmp::chain::Model;
use pmp_intent::evaluation::{Generator, Random, reach, trial};
use pmp_intent::{IntentOptions, Observer};

fn bench(c: &mut Criterion) {
    let model = Arc::new(Model::paper_arm());
    let tip = model.frame_id("hand_tip").unwrap();
    let mut rng = Random::new(1);
    let trial = trial(&model, tip, &mut rng);
    let observed = reach(&model, tip, &trial, Generator::Pmp, 0.002, &mut rng).unwrap().observation.prefix(50);
    assert_eq!((observed.len(), trial.candidates.len()), (50, 6));
    for (name, parallel) in [("parallel", true), ("1-thread", false)] {
        let observer =
            Observer::new(model.clone(), "hand_tip", IntentOptions { parallel, ..Default::default() }).unwrap();
        c.bench_function(&format!("intent/rank/6x50/{name}"), |b| {
            b.iter(|| black_box(observer.rank(black_box(&observed), &trial.candidates, None).unwrap()))
        });
        let first = observed.positions()[0];
        c.bench_function(&format!("intent/start+gestures/6/{name}"), |b| {
            b.iter(|| black_box(observer.prepare(black_box(first), &trial.candidates, None).unwrap()))
        });
        let prepared = observer.prepare(first, &trial.candidates, None).unwrap();
        c.bench_function(&format!("intent/fits/6x50/{name}"), |b| {
            b.iter(|| black_box(observer.rank_prepared(&prepared, black_box(&observed)).unwrap()))
        });
        // A stream with 99 samples of a long reach; each iteration pushes the 100th.
        let long = (2..)
            .map(|seed| {
                let mut rng = Random::new(seed);
                let long_trial = pmp_intent::evaluation::trial(&model, tip, &mut rng);
                let r = reach(&model, tip, &long_trial, Generator::Pmp, 0.002, &mut rng).unwrap().observation;
                (long_trial, r)
            })
            .find(|(_, r)| r.len() >= 100)
            .unwrap();
        let (t, x) = (long.1.times(), long.1.positions());
        let mut stream = observer.stream(&long.0.candidates, None).unwrap();
        for i in 0..99 {
            stream.push(t[i], x[i]).unwrap();
        }
        c.bench_function(&format!("intent/stream/push@100/{name}"), |b| {
            b.iter_batched(
                || stream.clone(),
                |mut s| black_box(s.push(t[99], x[99]).unwrap().map(|r| r.best)),
                BatchSize::SmallInput,
            )
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
