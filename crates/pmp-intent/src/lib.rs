//! # pmp-intent
//!
//! Intention reading the PMP way: to guess which goal a partner is reaching for, the observer
//! runs **its own gesture covertly** toward each candidate goal and asks which one explains the
//! observed part of the partner's reach (the paper's "guessing the intention of a partner" by
//! the same model that generates one's own actions, §1, §4).
//!
//! An [`Observer`] holds a body model (the observer's own, taken as the model of the
//! partner's), its tip frame and [`IntentOptions`]. [`Observer::rank`] takes an
//! [`Observation`] (CSV `t_s,x,y,z`, the first part of a reach, noisy) and candidate goals
//! (JSON `[[x, y, z], …]`, see [`parse_candidates`]) and returns a [`Ranking`]: posterior,
//! log-likelihoods, fitted duration and onset per candidate, the best, the start posture and
//! the wall time. [`Observer::stream`] gives a [`Stream`] that updates the ranking sample by
//! sample, for a control loop (the covert gestures once, then a refit per sample).
//! [`evaluation`] is the seeded benchmark behind `pmp intent-bench`.
//!
//! ## Partners who are not the observer
//! Each candidate is explained by two families of movement, with equal prior weight: the
//! observer's own covert gesture (its body, its gains) and a straight minimum-jerk hand path
//! ([`HandPath::straight`], Flash & Hogan's model of a human reach). A person's hand path is
//! nearly straight where the observer's arm curves by centimetres; with its own gesture alone,
//! a wrong candidate whose curved path happened to fit a straight reach won, confidently
//! (`pmp intent-bench`: straight reaches at 30 % observed, 92–94 % top-1 and 10–15 confident
//! errors in 200; with both families 100 % and none). [`Ranking::straight_share`] says how much
//! of each candidate's likelihood the straight family carries.
//!
//! **Deviations, corrected by the deadline.** No family is the partner's exact path: a partner
//! bows, moves its joints rather than its hand in straight lines, has its own gains. The
//! likelihood lets the hand deviate from each family's path by a smooth deviation that is
//! corrected toward the path by the deadline, as a terminal attractor corrects it: minimum-jerk
//! feedback to rest at τ = 1 (Hoff & Arbib 1993) driven by white jerk of intensity κ²|d|²
//! ([`IntentOptions::deviation`], d the path's displacement, so the deviation grows with the
//! movement), a Kalman filter per (t₀, T). A deviation now must shrink as the deadline nears:
//! where a bowed or joint-space reach bends back toward its goal, the true candidate's deviation
//! shrinks and a wrong one's keeps growing, which costs it. κ is marginalised over κ/4 … 8κ
//! (partners deviate by different amounts). What it adds (`pmp intent-bench`, 200 trials, seeds
//! 1 and 2, BENCHMARKS.md): bowed reaches at 50 % observed 79.5 → 99–100 % top-1, joint-space
//! ones from below the velocity baseline to at or above it in every cell; the straight and PMP
//! partners keep their accuracy, with fewer confident errors (8 → 1–2 in 200 on the PMP
//! partner at 30 %). Still over-confident early in a reach that no family models (a bowed or
//! joint-space one at 20–30 % observed): see BENCHMARKS.md.
//!
//! ## What is unknown, and what is done about it
//! * **Start posture**: inferred (a covert reach of the observer's hand to the first observed
//!   position) or given. Not marginalised: a 7-DoF arm has a 4-D family of postures for one
//!   hand position, and the observer commits to its own.
//! * **Start position**: the first sample is noisy; its error δ (prior N(0, σ²)) is
//!   marginalised in closed form.
//! * **Onset t₀ and duration T**: the best fit is reported; the likelihood is marginalised
//!   over both (uniform priors on t₀ and ln T, Laplace approximation at the best fit).
//! * **The deviation scale κ**: marginalised over a log-uniform grid (see above), at the fit.
//!
//! ## Why one covert gesture per candidate suffices
//! q̇ = Γ(t) C Jᵀ K₂ (p_T(σ) − x(q)) with σ = ∫Γ dt gives dq/dσ independent of T (Eqs. 7, 11,
//! A1), and σ = −ln(1 − ξ(τ)) depends on τ = (t − t₀)/T only. So the hand path is a function
//! of τ: one gesture with T = 1 s, tabulated every 1 ms of τ ([`HandPath`]), predicts the hand
//! at every (t₀, T) by interpolation.
//!
//! ```
//! use nalgebra::Vector3;
//! use pmp_chain::Model;
//! use pmp_intent::{IntentOptions, Observation, Observer};
//!
//! let observer = Observer::new(Model::paper_arm(), "hand_tip", IntentOptions::default())?;
//! let start = vec![0.3, 0.4, 0.6, 1.2, 0.0, 0.1, 0.0];
//! let goals = [Vector3::new(0.45, -0.35, 0.45), Vector3::new(0.2, -0.6, 0.5)];
//! // The observer's own reach toward goal 1 (T = 1.2 s, onset 50 ms), first 40 %, at 100 Hz.
//! let path = observer.prepare(observer.hand(&start)?, &goals, Some(&start))?.paths()[1].clone();
//! let t: Vec<f64> = (0..54).map(|i| i as f64 * 0.01).collect();
//! let x = t.iter().map(|t| path.at((t - 0.05) / 1.2)).collect();
//! let ranking = observer.rank(&Observation::new(t, x)?, &goals, Some(&start))?;
//! assert_eq!(ranking.best, 1);
//! # Ok::<(), pmp_intent::IntentError>(())
//! ```

#![warn(missing_docs)]

mod deviation;
mod error;
pub mod evaluation;
mod fit;
mod likelihood;
mod observation;
mod observer;
mod path;

pub use error::IntentError;
pub use observation::{HEADER, Observation, SAME_GOAL, parse_candidates};
pub use observer::{IntentOptions, MIN_SAMPLES, Observer, Prepared, Ranking, START_REACH, Stream};
pub use path::{HandPath, PATH_INTERVALS, RECORD_INTERVAL, covert_path};
