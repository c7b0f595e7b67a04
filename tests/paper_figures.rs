//! The paper's Figs. 2–9, reproduced through the public API (`pmp::figures`), with the numbers
//! asked. Each bound says where it comes from.

use pmp::figures::*;
use pmp::synergy::Integrator;
use pmp::synergy::analysis;

const EULER: Integrator = Integrator::Euler { dt: 1e-4 };

#[test]
fn fig2_straight_and_curved_fields() {
    let f = fig2().unwrap();
    // Isotropic field: the solution p(t) = P + (p0 − P)(1 − ξ) never leaves the chord; any
    // deviation is round-off on 0.3 m (≈ 1e-16 relative).
    assert!(f.straight_max_dev_over_chord <= 1e-9, "{}", f.straight_max_dev_over_chord);
    // Rotated field: a logarithmic spiral with deviation/chord = e^(−α cot α) sin|α| (= 0.0974
    // at −15°). Samples every 2 ms fall at most 1 ms from the true maximum, where the sampled
    // deviation is short by ≤ ½·a·(1 ms)², a ≤ the minimum-jerk peak acceleration 5.77·D/T²
    // = 1.73 m/s² (D = 0.3 m): ≤ 8.7e-7 m, 2.9e-6 of the chord. The integrator adds ~6e-8
    // (tests/integrator_accuracy.rs). Measured: −5.8e-8.
    assert!((f.curved_max_dev_over_chord - f.curved_closed_form).abs() <= 3e-6);
    assert!((f.curved_closed_form - 0.0974).abs() < 1e-4);
    // The side: at p = p₀ the field pulls along K(P − p₀) = k(cos α, −sin α)·D, so α < 0 bends
    // the path toward +y. (Near P the spiral keeps turning, but its radius is then e^(−σ cos α)
    // of D: the −y excursion after half a turn is < 1e-5 of the +y one.)
    let y: Vec<f64> = f.curved.task_values(0).iter().map(|p| p.y).collect();
    let (low, high) = y.iter().fold((0.0f64, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    // (The chord ends within 1e-9 m of P: its direction tilts by ≤ 3e-9, so the measures agree
    // to ~1e-9.)
    assert!((high / 0.3 - f.curved_max_dev_over_chord).abs() <= 1e-8, "the deepest point is on the +y side");
    assert!(-low < 1e-5 * high, "{low} vs {high}");
    // Minimum-jerk speed peaks at T/2; the parabolic refinement of 2 ms samples errs by ≪ 1 ms.
    assert!((f.peak_speed_time_s - 0.5).abs() <= 1e-3, "{}", f.peak_speed_time_s);
    // σ → ∞ at the deadline: the adaptive integrator stops when |dq/dσ| < 1e-11, i.e. within
    // ~1e-11 m of the goal; 1e-9 is the bound asked.
    assert!(f.final_error_m <= 1e-9, "{}", f.final_error_m);
}

#[test]
fn fig3_stroke_superposition_misses_target_one_without_speed_jumps() {
    let f = fig3().unwrap();
    // Superposition: the second stroke starts at mid-course, so the path cuts the corner.
    assert!(f.target1_miss_m > 0.01, "{}", f.target1_miss_m);
    // Speed changes smoothly: between 1 ms samples by at most |a|·dt ≈ 6·v_max/T·1e-3 ≈ 0.6 %
    // of the peak. The summed-attractor alternative jumps by the whole stroke-1 contribution.
    assert!(f.max_speed_jump_rel <= 0.01, "{}", f.max_speed_jump_rel);
    assert!(f.summed_max_speed_jump_rel >= 0.5, "{}", f.summed_max_speed_jump_rel);
    // The alternative is a terminal attractor on target 1 at its deadline: it hits it.
    assert!(f.summed_target1_miss_m <= 1e-6, "{}", f.summed_target1_miss_m);
    assert!(f.final_error_m <= 1e-9, "{}", f.final_error_m);
}

#[test]
fn fig4_power_law_from_overlapping_strokes() {
    let f = fig4().unwrap();
    assert!((-0.36..=-0.28).contains(&f.fit.slope), "slope {}", f.fit.slope);
    assert!(f.fit.r <= -0.9, "r {}", f.fit.r);
    assert!(f.fit.samples > 1000);
    // Curvature peaks where speed dips: c and v are anti-correlated too.
    assert!(f.r_c_v < -0.3, "{}", f.r_c_v);
}

#[test]
fn fig6_arm_reach_is_bell_shaped_and_on_time() {
    for (integrator, bound) in [(EULER, 1e-4), (Integrator::default(), 1e-6)] {
        let reach = fig6_reach(integrator);
        let start = hand_position(&pmp::chain::Model::paper_arm(), &reach.q0);
        assert!(((reach.goal - start).norm() - 1.04).abs() < 1e-12);
        let o = reach.run().unwrap();
        // Euler saturates Γ near the deadline and stops short; the adaptive flow reaches σ → ∞.
        assert!(o.report.tasks[0].error <= bound, "{integrator:?}: {}", o.report.tasks[0].error);
        if integrator == EULER {
            euler_shortfall_is_the_closed_form(&o, 1.04);
            // The hand lags its target: a point with ẋ = K₂λ(p_T − x) behind p_T − P ∝ e^(−K₁σ)
            // ends at K₂λ/(K₂λ − K₁) times the target's distance, λ the task-space compliance
            // J Jᵀ along the approach, between its extreme eigenvalues at the final posture.
            let last = o.record.samples.last().unwrap();
            let arm = pmp::chain::Model::paper_arm();
            let mut data = pmp::chain::Data::new(&arm);
            data.update(&arm, &last.bodies[0].q).unwrap();
            let hand = arm.frame_id("hand_tip").unwrap();
            let j = data.jacobian(&arm, hand, &data.frame_position(hand));
            let jl = j.fixed_rows::<3>(0);
            let eigen = (jl * jl.transpose()).symmetric_eigenvalues();
            let (k1, k2) = (1.0, 50.0);
            let lag = |lambda: f64| k2 * lambda / (k2 * lambda - k1);
            let task = last.tasks[0].task.unwrap();
            let ratio = task.error / (task.goal - task.moving_target).norm();
            assert!(
                (lag(eigen.max()) - 1e-9..=lag(eigen.min())).contains(&ratio),
                "lag ratio {ratio}, eigenvalues {eigen}"
            );
        }
        let (t, v) = (o.record.times(), o.record.task_speeds(0));
        // One maximum: no secondary bump of even 1 % of the peak.
        assert_eq!(analysis::count_peaks(&v, 0.01), 1, "{integrator:?}: one speed maximum");
        let peak = analysis::peak_time(&t, &v);
        assert!((0.4..=0.6).contains(&peak), "{integrator:?}: peak at {peak}");
    }
}

#[test]
fn fig7_bimanual_arrival_is_synchronous() {
    for integrator in [Integrator::default(), EULER] {
        let o = fig7(integrator).unwrap();
        let errors: Vec<f64> = o.record.task_errors(0);
        let errors_left: Vec<f64> = o.record.task_errors(1);
        // Different start distances…
        assert!((errors[0] - errors_left[0]).abs() > 0.1, "{} vs {}", errors[0], errors_left[0]);
        // …one gate: each distance shrinks like its start distance × the same Γ-driven profile,
        // so the 1 % crossings coincide up to the arms' different tracking lags.
        let (a, b) = (arrival_time(&o.record, 0, 0.01), arrival_time(&o.record, 1, 0.01));
        assert!((a - b).abs() <= 1e-3, "{integrator:?}: {a} vs {b}");
        assert!(o.report.tasks.iter().all(|t| t.error <= 1e-3));
    }
}

/// The largest range (max − min) of any joint over the last `fraction` of a gesture ending at
/// `end`, in degrees.
fn last_motion_deg(o: &pmp::synergy::Outcome, end: f64, fraction: f64) -> f64 {
    let tail: Vec<&Vec<f64>> =
        o.record.samples.iter().filter(|s| s.t >= end * (1.0 - fraction) - 1e-12).map(|s| &s.bodies[0].q).collect();
    (0..tail[0].len())
        .map(|j| {
            let (lo, hi) =
                tail.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), q| (lo.min(q[j]), hi.max(q[j])));
            (hi - lo).to_degrees()
        })
        .fold(0.0, f64::max)
}

#[test]
fn fig8_range_of_motion_keeps_joints_inside() {
    let mut ends = Vec::new();
    for integrator in [Integrator::default(), EULER] {
        let free = fig8_reach(false, integrator).run().unwrap();
        assert!(
            free.report.max_limit_violation() > 10f64.to_radians(),
            "{integrator:?}: {}",
            free.report.max_limit_violation()
        );
        let bounded = fig8_reach(true, integrator).run().unwrap();
        // Eq. 10 is a soft barrier: a reference run of the paper's scheme saw 0.68°; on its own
        // gate the barrier keeps the tightest joint 3.9° inside.
        assert!(bounded.report.max_limit_violation() <= 1f64.to_radians(), "{integrator:?}");
        // The gesture ends smoothly: no joint moves more than 1° in its last 2 % (20 ms; the
        // hand's own minimum-jerk approach covers 10·0.02³ = 8e-5 of the distance there).
        // Measured: 0.77° (both integrators).
        let tail = last_motion_deg(&bounded, 1.0, 0.02);
        assert!(tail <= 1.0, "{integrator:?}: joints moved {tail:.2}° in the last 2 %");
        ends.push(bounded);
    }
    let (adaptive, euler) = (&ends[0], &ends[1]);
    let start = hand_position(&pmp::chain::Model::paper_arm(), &fig8_reach(true, EULER).q0);
    euler_shortfall_is_the_closed_form(euler, (fig8_reach(true, EULER).goal - start).norm());
    // Both stop where the attractor, gated by Γ at the end, balances the barrier, gated by its
    // constant 10/s: the hand error e satisfies Γ·K₂·J Jᵀ e ≈ −10·J τ_RoM, so e·Γ is the same
    // for both, Γ being Euler's saturated Γ_eff (the slope of its σ) and, for the adaptive
    // integrator, Γ at its deadline horizon (1e-6 of the duration before the deadline). The
    // postures agree to 0.5 % (|τ_RoM| 0.2606 against 0.2592): 5 % allows for that and for the
    // last record interval's Γ_eff. Measured: 0.0726 against 0.0713 m/s.
    let n = euler.record.samples.len();
    let (last, prev) = (&euler.record.samples[n - 1], &euler.record.samples[n - 2]);
    let gamma_eff = (last.sigma[0] - prev.sigma[0]) / (last.t - prev.t);
    let gamma_horizon = pmp::synergy::Gate::terminal(0.0, 1.0).unwrap().gamma(1.0 - 1e-6);
    let (e_euler, e_adaptive) = (euler.report.tasks[0].error, adaptive.report.tasks[0].error);
    let (balance_euler, balance_adaptive) = (e_euler * gamma_eff, e_adaptive * gamma_horizon);
    assert!(
        (balance_euler / balance_adaptive - 1.0).abs() <= 0.05,
        "e·Γ: Euler {e_euler:e}·{gamma_eff:.1} = {balance_euler:.4}, adaptive {e_adaptive:e}·{gamma_horizon:.3e} = {balance_adaptive:.4}"
    );
    // (So the adaptive hand ends 0.07/Γ_horizon ≈ 2.4e-8 m from the goal.)

    // Eq. 11 as written (the barrier on the reach's terminal gate): barrier and attractor balance
    // 2.6 mm short along a slow mode that Γ squeezes into the last milliseconds (6° in the last
    // 2 %, 4° of it in the last 2 ms).
    let mut shared = fig8_reach(true, Integrator::default());
    shared.limits_rate = None;
    let shared = shared.run().unwrap();
    assert!(last_motion_deg(&shared, 1.0, 0.02) > 3.0, "{}", last_motion_deg(&shared, 1.0, 0.02));
    assert!(shared.report.tasks[0].error > 1e-3, "{}", shared.report.tasks[0].error);
}

#[test]
fn fig9_position_and_pose_together() {
    let euler = fig9_reach(EULER).run().unwrap();
    let reach = fig9_reach(EULER);
    euler_shortfall_is_the_closed_form(
        &euler,
        (reach.goal - hand_position(&pmp::chain::Model::paper_arm(), &reach.q0)).norm(),
    );
    // Euler stops short by the saturated progress (reference 0.36 mm, 0.010°).
    assert!(euler.report.tasks[0].error <= 5e-4, "{}", euler.report.tasks[0].error);
    assert!(euler.report.tasks[1].error <= 0.05f64.to_radians(), "{}", euler.report.tasks[1].error.to_degrees());
    assert_eq!(euler.report.stats.evaluations, 10_000);

    // A covert run (no records) is the cost measure: recording caps steps at the record interval.
    let mut covert = fig9_reach(Integrator::default());
    covert.record_interval = None;
    let c = covert.run().unwrap();
    assert!(c.report.stats.evaluations <= 1000, "{} evaluations", c.report.stats.evaluations);
    let mut reach = fig9_reach(Integrator::default());
    reach.record_interval = Some(0.001);
    let o = reach.run().unwrap();
    // The converged flow keeps a tiny residual where τ_RoM pushes back (reference 0.04 mm).
    assert!(o.report.tasks[0].error <= 1e-4, "{}", o.report.tasks[0].error);
    assert!(o.report.tasks[1].error <= 0.005f64.to_radians(), "{}", o.report.tasks[1].error.to_degrees());
    assert!(o.report.within_limits, "{}", o.report.max_limit_violation().to_degrees());
    // Both targets are reached together. Near the deadline each error behaves like
    // c·(1 − ξ) ≈ 10c·s³ (s = remaining fraction; K1 = K3 = B), so each error reaches its
    // tolerance ε at s = (ε/10c)^(1/3): a cube root, so start errors c a factor 10 apart shift the
    // arrival by a factor 2.15 in s ≤ 0.05, i.e. by less than 30 ms.
    let first_below = |field: usize, eps: f64| {
        let (t, e) = (o.record.times(), o.record.task_errors(field));
        t[e.iter().position(|&x| x <= eps).unwrap()]
    };
    let (p, r) = (first_below(0, 1e-3), first_below(1, 0.1f64.to_radians()));
    assert!(p > 0.9 && r > 0.9, "{p} {r}");
    assert!((p - r).abs() <= 0.03, "{p} vs {r}");
}

/// Euler's shortfall in closed form: its saturated progress σ_eff (the record's last σ) leaves
/// the moving target at e^(−(K₁/B)σ_eff)·D from the goal (K₁/B = 1), D the start distance.
/// The target is evaluated exactly from σ: the two agree to rounding.
fn euler_shortfall_is_the_closed_form(o: &pmp::synergy::Outcome, start_distance: f64) {
    let last = o.record.samples.last().unwrap();
    let task = last.tasks[0].task.unwrap();
    let closed = (-last.sigma[0]).exp() * start_distance;
    let target = (task.goal - task.moving_target).norm();
    assert!((target - closed).abs() <= 1e-9 * closed, "target {target:e} vs e^(−σ_eff)·D = {closed:e}");
    // Saturated, not converged: σ_eff is finite and the shortfall measurable.
    assert!(last.sigma[0].is_finite() && closed > 1e-9, "σ_eff = {}", last.sigma[0]);
}
