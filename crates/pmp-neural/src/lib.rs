//! # pmp-neural
//!
//! The learned forward model of the paper's appendix A3: a body that does not trust its
//! kinematic model learns one by **babbling** (pseudo-random movements within its joint
//! ranges, recording where its hand goes), trains a feed-forward network on the recorded
//! (q, x) pairs by back-propagation, and then runs **the same network** both ways:
//!
//! * forwards for x(q) (Eq. A18) and ṗ = J q̇ (Eq. A21),
//! * backwards for τ = Jᵀ F (Eq. A23),
//!
//! with the hidden gains g′(ĥ) of one forward pass shared by both products. Fields on a
//! learned model ([`LearnedPositionField`], [`LearnedPoseField`]) plug into scenes exactly like
//! the analytic ones. Because babbling measures the real body, the learned model corrects a
//! wrong kinematic model: `examples/learned_model.rs` reaches with a network trained on a
//! miscalibrated arm.
//!
//! The fields run the network's hidden layers in f32 by default ([`Precision`]): 1.9× faster,
//! and the reach through it moves by micrometres where the network's own error is millimetres
//! (BENCHMARKS.md); [`Workspace`] is generic over the precision ([`Real`]: f64 or f32).
//!
//! What lives where: `babble` (sources, babbling, datasets), `network` (the MLP, run both ways,
//! and the report of how it was trained), `train` (Adam then Gauss–Newton, with its one `validate`),
//! `file` (safetensors), `field` (the learned fields), `error`.
//!
//! ```no_run
//! use pmp_chain::Model;
//! use pmp_neural::{Babbling, ModelSource, Output, Training};
//!
//! let mut arm = ModelSource::new(Model::paper_arm(), "hand_tip", Output::Position)?;
//! let data = Babbling { samples: 20_000, ..Babbling::default() }.run(&mut arm)?;
//! let network = Training::default().train(&data)?;
//! network.save("hand.safetensors")?;
//! # Ok::<(), pmp_neural::NeuralError>(())
//! ```

mod babble;
mod error;
mod field;
mod file;
mod network;
mod train;

pub use babble::{Babbling, Dataset, ModelSource, Source, uniform_postures};
pub use error::{FileProblem, NeuralError};
pub use field::{LearnedPoseField, LearnedPositionField, Precision};
pub use network::{Activation, Architecture, Network, Output, Real, Scaling, TrainingReport, Workspace};
pub use train::{Training, evaluate};
