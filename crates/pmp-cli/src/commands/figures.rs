//! `pmp figures --out DIR`: the paper's Figs. 2, 3, 4, 6, 7, 8 and 9 as PNG files
//! (`fig2.png` …) and their numbers in `DIR/summary.json`.
//!
//! Every figure comes from `pmp::figures` with the default integrator: the same functions that
//! `tests/paper_figures.rs` asserts. Units are SI; degrees only where a key says `deg`.
//!
//! Each file lands whole as soon as its figure is drawn (pmp-io), summary.json last: after
//! Ctrl-C, the figures already finished are complete and the rest are absent (or old).

use std::fmt::Write as _;
use std::path::PathBuf;

use nalgebra::Vector3;
use pmp::chain::Model;
use pmp::figures::{self, Fig2, Fig3, Fig4};
use pmp::synergy::{Integrator, Outcome, analysis};
use pmp_viz::{Color, Figure, GREY, Legend, PALETTE, Panel, Series, Style};
use serde::Serialize;

use crate::CliError;
use crate::output::emit;
use crate::present::gesture::{GestureView, Marks};
use crate::present::series::{GAMMA_CLIP, clipped, xy};
use crate::progress;

/// The gesture figure of one of the paper's reaches: one gate closing at 1 s, no goal change,
/// no via points, no obstacles.
fn paper_gesture(title: &str, outcome: &Outcome, models: &[&Model], gate_names: &[String]) -> Figure {
    let marks = Marks { deadlines: &[1.0], events: &[], handovers: &[] };
    GestureView { title, status: &[], outcome, models, gate_names, marks, via: &[], surroundings: None, limits: &[] }
        .figure()
}

#[derive(clap::Args)]
pub struct Args {
    /// Output folder (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Print nothing on success.
    #[arg(long)]
    quiet: bool,
}

/// `summary.json`: exactly these keys.
#[derive(Serialize)]
struct Summary {
    fig2: Fig2Summary,
    fig3: Fig3Summary,
    fig4: Fig4Summary,
    fig6: Fig6Summary,
    fig7: Fig7Summary,
    fig8: Fig8Summary,
    fig9: Fig9Summary,
}

#[derive(Serialize)]
struct Fig2Summary {
    straight_max_dev_over_chord: f64,
    curved_max_dev_over_chord: f64,
    peak_speed_time_s: f64,
    final_error_m: f64,
}

#[derive(Serialize)]
struct Fig3Summary {
    target1_miss_m: f64,
    max_speed_jump_m_s: f64,
    final_error_m: f64,
}

#[derive(Serialize)]
struct Fig4Summary {
    power_law_slope: f64,
    r_logc_logv: f64,
    r_c_v: f64,
}

#[derive(Serialize)]
struct Fig6Summary {
    start_distance_m: f64,
    final_position_error_m: f64,
}

#[derive(Serialize)]
struct Fig7Summary {
    arrival_difference_s: f64,
    final_position_error_m: [f64; 2],
}

#[derive(Serialize)]
struct Fig8Summary {
    max_limit_violation_rad: f64,
    final_position_error_m: f64,
}

#[derive(Serialize)]
struct Fig9Summary {
    final_position_error_m: f64,
    final_pose_error_deg: f64,
    max_limit_violation_rad: f64,
}

fn fail(figure: &str, e: impl std::fmt::Display) -> CliError {
    CliError::Message(format!("{figure}: {e}"))
}

fn save(fig: &Figure, out: &std::path::Path, name: &str, written: &mut Vec<PathBuf>) -> Result<(), CliError> {
    let path = out.join(name);
    fig.save_png(&path).map_err(CliError::from)?;
    written.push(path);
    Ok(())
}

fn planar(path: &[Vector3<f64>]) -> Vec<(f64, f64)> {
    path.iter().map(|p| (p.x, p.y)).collect()
}

fn max_abs_jump(v: &[f64]) -> f64 {
    v.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max)
}

pub fn run(args: &Args) -> Result<(), CliError> {
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Message(format!("cannot create the output folder `{}`: {e}", args.out.display())))?;
    let out = args.out.as_path();
    let mut written = Vec::new();
    let integrator = Integrator::default();
    let bar = progress::bar(7, "figures", false);

    bar.set_message("fig2");
    let f2 = figures::fig2().map_err(|e| fail("fig2", e))?;
    save(&fig2_figure(&f2), out, "fig2.png", &mut written)?;
    bar.inc(1);
    bar.set_message("fig3");
    let f3 = figures::fig3().map_err(|e| fail("fig3", e))?;
    save(&fig3_figure(&f3), out, "fig3.png", &mut written)?;
    bar.inc(1);
    bar.set_message("fig4");
    let f4 = figures::fig4().map_err(|e| fail("fig4", e))?;
    save(&fig4_figure(&f4), out, "fig4.png", &mut written)?;
    bar.inc(1);
    bar.set_message("fig6");

    let o6 = figures::fig6_reach(integrator).run().map_err(|e| fail("fig6", e))?;
    let arm = Model::paper_arm();
    let fig6 =
        paper_gesture("Fig. 6: reach of the 7-DoF arm (K1 = 1, K2 = 50, C = I)", &o6, &[&arm], &[String::from("Γ")]);
    save(&fig6, out, "fig6.png", &mut written)?;
    bar.inc(1);
    bar.set_message("fig7");

    let o7 = figures::fig7(integrator).map_err(|e| fail("fig7", e))?;
    let [right, left] = figures::fig7_arms();
    let fig7 = paper_gesture("Fig. 7: bimanual reach, one Γ command", &o7, &[&right, &left], &[String::from("Γ")]);
    save(&fig7, out, "fig7.png", &mut written)?;
    bar.inc(1);
    bar.set_message("fig8");

    let o8 = figures::fig8_reach(true, integrator).run().map_err(|e| fail("fig8", e))?;
    let mut fig8 = paper_gesture(
        "Fig. 8: hand to the face with range of motion (K_RoM = 1, γ = 50)",
        &o8,
        &[&arm],
        &[String::from("Γ reach"), format!("Γ range of motion ({} /s)", figures::FIG8_LIMITS_RATE)],
    );
    fig8.push(rom_torque_panel(figures::Gains::default().k_rom, figures::Gains::default().gamma));
    save(&fig8, out, "fig8.png", &mut written)?;
    bar.inc(1);
    bar.set_message("fig9");

    let mut reach9 = figures::fig9_reach(integrator);
    reach9.record_interval = Some(0.001);
    let o9 = reach9.run().map_err(|e| fail("fig9", e))?;
    let fig9 = paper_gesture("Fig. 9: position + pose + range of motion", &o9, &[&arm], &[String::from("Γ")]);
    save(&fig9, out, "fig9.png", &mut written)?;
    bar.finish_and_clear();

    let summary = Summary {
        fig2: Fig2Summary {
            straight_max_dev_over_chord: f2.straight_max_dev_over_chord,
            curved_max_dev_over_chord: f2.curved_max_dev_over_chord,
            peak_speed_time_s: f2.peak_speed_time_s,
            final_error_m: f2.final_error_m,
        },
        fig3: Fig3Summary {
            target1_miss_m: f3.target1_miss_m,
            max_speed_jump_m_s: max_abs_jump(&f3.superposed.speed),
            final_error_m: f3.final_error_m,
        },
        fig4: Fig4Summary { power_law_slope: f4.fit.slope, r_logc_logv: f4.fit.r, r_c_v: f4.r_c_v },
        fig6: Fig6Summary {
            start_distance_m: o6.record.task_errors(0).first().copied().unwrap_or(f64::NAN),
            final_position_error_m: o6.report.tasks[0].error,
        },
        fig7: Fig7Summary {
            arrival_difference_s: (figures::arrival_time(&o7.record, 0, 0.01)
                - figures::arrival_time(&o7.record, 1, 0.01))
            .abs(),
            final_position_error_m: [o7.report.tasks[0].error, o7.report.tasks[1].error],
        },
        fig8: Fig8Summary {
            max_limit_violation_rad: o8.report.max_limit_violation(),
            final_position_error_m: o8.report.tasks[0].error,
        },
        fig9: Fig9Summary {
            final_position_error_m: o9.report.tasks[0].error,
            final_pose_error_deg: o9.report.tasks[1].error.to_degrees(),
            max_limit_violation_rad: o9.report.max_limit_violation(),
        },
    };
    let path = out.join("summary.json");
    let mut json = serde_json::to_string_pretty(&summary).expect("plain data serialises");
    json.push('\n');
    pmp_io::write(&path, json)?;
    written.push(path);
    if !args.quiet {
        let mut text = String::new();
        let s = &summary;
        let _ = writeln!(
            text,
            "fig2: deviation/chord straight {:.1e}, curved {:.4}; speed peak at {:.4} s",
            s.fig2.straight_max_dev_over_chord, s.fig2.curved_max_dev_over_chord, s.fig2.peak_speed_time_s
        );
        let _ = writeln!(
            text,
            "fig3: target 1 missed by {:.4} m; largest speed jump {:.2e} m/s",
            s.fig3.target1_miss_m, s.fig3.max_speed_jump_m_s
        );
        let _ = writeln!(
            text,
            "fig4: power-law slope {:.3} (r = {:.3}), r(c, v) = {:.3}",
            s.fig4.power_law_slope, s.fig4.r_logc_logv, s.fig4.r_c_v
        );
        let _ = writeln!(
            text,
            "fig6: {:.3} m reached within {:.1e} m",
            s.fig6.start_distance_m, s.fig6.final_position_error_m
        );
        let _ = writeln!(text, "fig7: arrivals {:.1e} s apart", s.fig7.arrival_difference_s);
        let _ = writeln!(
            text,
            "fig8: final error {:.2e} m, worst limit excursion {:.3} deg",
            s.fig8.final_position_error_m,
            s.fig8.max_limit_violation_rad.to_degrees()
        );
        let _ = writeln!(
            text,
            "fig9: errors {:.1e} m, {:.1e} deg",
            s.fig9.final_position_error_m, s.fig9.final_pose_error_deg
        );
        let _ =
            writeln!(text, "wrote {}", written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "));
        emit(&text)?;
    }
    Ok(())
}

/// Γ(t) of a unit gate (0, 1 s) on the times `t`, clipped and scaled to `top`.
fn unit_gate_scaled(t: &[f64], top: f64) -> Vec<(f64, f64)> {
    let gate = pmp::synergy::Gate::Terminal { t0: 0.0, duration: 1.0 };
    let gamma: Vec<f64> = t.iter().map(|&x| gate.gamma(x)).collect();
    xy(t, &clipped(&gamma).iter().map(|g| g / GAMMA_CLIP * top).collect::<Vec<_>>())
}

fn fig2_figure(f: &Fig2) -> Figure {
    let goal = vec![(0.3, 0.0)];
    let path_panel = |title: &str, rec: &pmp::synergy::Record| {
        Panel::new(title)
            .x_label("x (m)")
            .y_label("y (m)")
            .with(Series::line("path", planar(&rec.task_values(0))))
            .with(Series::markers("start", vec![(0.0, 0.0)]).color(PALETTE[2]))
            .with(Series::crosses("target", goal.clone()).color(Color(0, 0, 0)))
            .equal_aspect()
            .legend(Legend::UpperLeft)
    };
    let t = f.straight.times();
    let (vs, vc) = (f.straight.task_speeds(0), f.curved.task_speeds(0));
    let top = vs.iter().chain(&vc).copied().fold(0.0, f64::max);
    let speed = Panel::new("D: speed profiles")
        .x_label("t (s)")
        .y_label("|v| (m/s)")
        .with(Series::line("isotropic (α = 0)", xy(&t, &vs)))
        .with(Series::dashed("rotated (α = −15°)", xy(&f.curved.times(), &vc)).color(PALETTE[1]))
        .with(Series::dashed("Γ (clipped, scaled)", unit_gate_scaled(&t, top)).color(GREY).style(Style::Dashed(1)))
        .legend(Legend::UpperLeft);
    Figure::new(3)
        .title("Fig. 2: terminal-attractor reach of a point, isotropic and rotated fields (k = 1, T = 1 s)")
        .panel_size(480, 400)
        .with(path_panel("A: isotropic field (α = 0)", &f.straight))
        .with(path_panel("B: rotated field (α = −15°)", &f.curved))
        .with(speed)
}

fn fig3_figure(f: &Fig3) -> Figure {
    let via = vec![(0.2, 0.2), (0.4, 0.0)];
    let s = &f.superposed;
    let path = Panel::new("path: two curved strokes, 50 % overlap")
        .x_label("x (m)")
        .y_label("y (m)")
        .with(Series::line("superposed strokes", planar(&s.path)))
        .with(Series::dashed("summed attractors", planar(&f.summed.task_values(0))).color(PALETTE[1]))
        .with(Series::markers("targets 1, 2", via).color(Color(0, 0, 0)))
        .equal_aspect()
        .legend(Legend::LowerRight);
    let summed_t = f.summed.times();
    let summed_v = analysis::speed(&summed_t, &f.summed.task_values(0));
    let speed = Panel::new("speed")
        .x_label("t (s)")
        .y_label("|v| (m/s)")
        .with(Series::line("superposed strokes", xy(&s.t, &s.speed)))
        .with(Series::dashed("summed attractors", xy(&summed_t, &summed_v)).color(PALETTE[1]))
        .legend(Legend::UpperLeft);
    let mut gamma = Panel::new(&format!("Γ1, Γ2 (clipped at {GAMMA_CLIP} /s)")).x_label("t (s)").y_label("Γ (1/s)");
    for (i, g) in s.gates.iter().enumerate() {
        let values: Vec<f64> = s.t.iter().map(|&t| g.gamma(t)).collect();
        gamma.push(Series::line(&format!("Γ{}", i + 1), xy(&s.t, &clipped(&values))).color(PALETTE[i + 2]));
    }
    Figure::new(3)
        .title("Fig. 3: a scribble from two overlapping curved strokes (α = −15°)")
        .panel_size(480, 400)
        .with(path)
        .with(speed)
        .with(gamma.y_range(0.0, GAMMA_CLIP * 1.05).legend(Legend::UpperLeft))
}

fn fig4_figure(f: &Fig4) -> Figure {
    let s = &f.strokes;
    let path = Panel::new("scribble: 12 strokes, 50 % overlap")
        .x_label("x (m)")
        .y_label("y (m)")
        .with(Series::line("", planar(&s.path)))
        .equal_aspect()
        .legend(Legend::Hidden);
    let count = s.gates.len();
    let (t0, t1) = (s.gates[1].start(), s.gates[count - 2].end().unwrap_or(f64::INFINITY));
    let window: Vec<usize> = (0..s.t.len()).filter(|&i| s.t[i] >= t0 && s.t[i] <= t1).collect();
    let cloud: Vec<(f64, f64)> = window.iter().step_by(4).map(|&i| (f.curvature[i], s.speed[i])).collect();
    let (c_lo, c_hi) =
        cloud.iter().filter(|p| p.0 > 0.0).fold((f64::INFINITY, 0.0f64), |a, p| (a.0.min(p.0), a.1.max(p.0)));
    let fit = |c: f64| (f.fit.intercept + f.fit.slope * c.ln()).exp();
    let law = Panel::new(&format!("log-log: slope {:.3}, r = {:.3}", f.fit.slope, f.fit.r))
        .x_label("curvature c (1/m)")
        .y_label("speed v (m/s)")
        .log_log()
        .with(Series::markers("samples", cloud).style(Style::Markers(1)).color(PALETTE[0]))
        .with(Series::line("fit v ∝ c^slope", vec![(c_lo, fit(c_lo)), (c_hi, fit(c_hi))]).color(PALETTE[1]))
        .legend(Legend::UpperRight);
    // Profiles, each scaled to its maximum over the fit window (curvature spikes at the turns).
    let peak = |v: &[f64]| window.iter().map(|&i| v[i]).fold(0.0, f64::max);
    let (pv, pc) = (peak(&s.speed), peak(&f.curvature));
    let profiles = Panel::new(&format!("profiles (r(c, v) = {:.2})", f.r_c_v))
        .x_label("t (s)")
        .y_label("scaled to max (1)")
        .with(Series::line("speed / max", xy(&s.t, &s.speed.iter().map(|v| v / pv).collect::<Vec<_>>())))
        .with(
            Series::line(
                "curvature / max",
                xy(&s.t, &f.curvature.iter().map(|c| (c / pc).min(1.2)).collect::<Vec<_>>()),
            )
            .color(PALETTE[1]),
        )
        .y_range(0.0, 1.25)
        .legend(Legend::UpperRight);
    Figure::new(3)
        .title("Fig. 4: iterated ellipses from overlapping curved strokes, and the 2/3 power law")
        .panel_size(480, 400)
        .with(path)
        .with(law)
        .with(profiles)
}

/// Eq. (10) over a normalised range: τ = −K[exp((q − 1)/Δq) − exp(−q/Δq)], Δq = 1/γ.
fn rom_torque_panel(k: f64, gamma: f64) -> Panel {
    let dq = 1.0 / gamma;
    let points: Vec<(f64, f64)> = (0..=400)
        .map(|i| {
            let q = i as f64 / 400.0;
            (q, -k * (((q - 1.0) / dq).exp() - (-q / dq).exp()))
        })
        .collect();
    Panel::new("D: τ_RoM over the range (Eq. 10)")
        .x_label("(q − q_min)/(q_max − q_min) (1)")
        .y_label("τ_RoM (field units)")
        .with(Series::line("K_RoM = 1, γ = 50", points))
        .y_range(-5.0, 5.0)
        .legend(Legend::UpperRight)
}
