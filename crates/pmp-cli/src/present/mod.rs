//! Presentation: how a gesture is shown, apart from the commands that run it.
//!
//! Every presenter reads one [`gesture::GestureView`] (the run's outcome, its models, gate
//! names, marked instants, via points and surroundings):
//! - [`gesture`]: `gesture.png`, the run's figure (also the paper's Figs. 6–9 in `pmp figures`);
//! - [`balance`]: its panel of the ground from above, for a body with a balance task;
//! - [`scenery`]: the [`scenery::Surroundings`] (obstacles, clearances) and their panels;
//! - [`series`]: time series as plotted (Γ clipped, speeds without the deadline samples);
//! - [`status`]: the lines under the figure's title (reached or not, each task's final error);
//! - `rrd` (cargo feature `rerun`): `gesture.rrd`, a rerun recording of the same view.
//!
//! Imports run one way: `gesture` and `rrd` use `balance`, `scenery`, `series` and `status`,
//! which use none of them.

pub mod balance;
pub mod gesture;
#[cfg(feature = "rerun")]
pub mod rrd;
pub mod scenery;
pub mod series;
pub mod status;
