//! A DLS step allocates nothing once its workspace exists: a counting global allocator (per
//! thread) sees zero allocations over many steps, in both forms, for pose and position tasks.

use pmp_baseline::scaling::{DlsScaling, Stepper};
use pmp_baseline::{DlsOptions, DlsStep, Form, Mode};
use pmp_chain::{Data, Model, synthetic};
use pmp_testkit::allocations_in as count;

#[global_allocator]
static GLOBAL: pmp_testkit::Counting = pmp_testkit::Counting;

#[test]
fn dls_steps_do_not_allocate() {
    let models = [Model::paper_arm(), synthetic::spatial_snake(200, 2.0).unwrap()];
    for model in models {
        let tip = model.frame_id(if model.dof() == 7 { "hand_tip" } else { "tip" }).unwrap();
        let mut q = vec![0.2; model.dof()];
        let mut data = Data::new(&model);
        data.update(&model, &vec![-0.1; model.dof()]).unwrap();
        let goal = *data.frame_pose(tip);
        for task in [Mode::Pose, Mode::Position] {
            for form in [Form::TaskSpace, Form::JointSpace] {
                let options = DlsOptions { mode: task, form, ..Default::default() };
                let mut step = DlsStep::new(model.clone(), tip, options).unwrap();
                // First step outside the count (faer's kernels may set up thread-local state).
                step.step(&mut q, &goal).unwrap();
                let n = count(|| {
                    for _ in 0..200 {
                        step.step(&mut q, &goal).unwrap();
                    }
                });
                assert_eq!(n, 0, "{} {task:?} {form:?}: {n} allocations in 200 steps", model.name());
            }
        }
    }
    // The scaling subject too (what the benches time).
    let mut dls = DlsScaling::new(512, Form::Auto).unwrap();
    dls.time_steps(1).unwrap();
    assert_eq!(count(|| assert!(dls.time_steps(100).unwrap() > std::time::Duration::ZERO)), 0);
    assert!(count(|| drop(std::hint::black_box(vec![0u8; 8]))) > 0, "the counter counts");
}
