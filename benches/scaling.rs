//! Step cost against DoF: one PMP step (`Simulation::step` of the paper's Euler, a
//! position field on the snake's tip) and one damped least-squares step on the same task, for
//! spatial snakes of 7…4096 joints. Throughput is in joints, so criterion's elements/s read
//! as joints per second: flat for an O(n) step.
//!
//! The subjects and their timing (`Stepper::time_steps`, which leaves PMP's gesture restarts
//! out) come from `pmp_baseline::scaling`, exactly as `pmp bench scaling` uses them.
//!
//! `scaling/dls_form/*` times both closed forms of DLS at a few sizes, to show why the baseline
//! uses the m×m task-space form Jᵀ(JJᵀ + λ²I)⁻¹e (m = 3): the n×n form grows like n³.
//!
//! `scaling/solve/*` times whole solves instead of steps: a covert PMP position reach (the
//! `pmp-reach` defaults) and DLS iterated to the same 1e-4 m, on 1 m snakes of 16…1024 joints,
//! cycling through the same random reachable targets (`pmp_baseline::solve`, as
//! `pmp bench scaling --solve`).

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use pmp_baseline::Form;
use pmp_baseline::scaling::{DlsScaling, PmpScaling, SCALING_DOFS, Stepper};
use pmp_baseline::solve::{SOLVE_DOFS, SolveTask};

/// Targets per size: solves differ by target (evaluations 30–80), so each sample cycles them.
const SOLVE_TARGETS: usize = 25;

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("scaling/step");
    // Up to ~0.7 ms per step at 4096 joints: 30 samples keep each size near 3 s.
    group.sample_size(30).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    for n in SCALING_DOFS {
        group.throughput(Throughput::Elements(n as u64));
        let mut pmp = PmpScaling::new(n).unwrap();
        group.bench_with_input(BenchmarkId::new("pmp", n), &n, |b, _| {
            b.iter_custom(|iters| pmp.time_steps(iters).unwrap())
        });
        drop(pmp);
        let mut dls = DlsScaling::new(n, Form::Auto).unwrap();
        group.bench_with_input(BenchmarkId::new(format!("dls_{}", dls.form().name()), n), &n, |b, _| {
            b.iter_custom(|iters| dls.time_steps(iters).unwrap())
        });
    }
    group.finish();

    let mut group = c.benchmark_group("scaling/dls_form");
    // The joint-space form takes ~ms at 256 joints: few samples suffice to show the gap.
    group.sample_size(20).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(1));
    for n in [7, 16, 64, 256] {
        group.throughput(Throughput::Elements(n as u64));
        for form in [Form::TaskSpace, Form::JointSpace] {
            let mut dls = DlsScaling::new(n, form).unwrap();
            group.bench_with_input(BenchmarkId::new(form.name(), n), &n, |b, _| {
                b.iter_custom(|iters| dls.time_steps(iters).unwrap())
            });
        }
    }
    group.finish();

    let mut group = c.benchmark_group("scaling/solve");
    // Up to ~10 ms per PMP solve at 1024 joints: 10 samples, ~3 s per subject.
    group.sample_size(10).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2));
    for n in SOLVE_DOFS {
        group.throughput(Throughput::Elements(n as u64));
        let mut task = SolveTask::new(n, SOLVE_TARGETS).unwrap();
        let mut next = 0;
        group.bench_with_input(BenchmarkId::new("pmp", n), &n, |b, _| {
            b.iter(|| {
                next += 1;
                task.pmp(next).unwrap()
            })
        });
        group.bench_with_input(BenchmarkId::new("dls", n), &n, |b, _| {
            b.iter(|| {
                next += 1;
                task.dls(next).unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
