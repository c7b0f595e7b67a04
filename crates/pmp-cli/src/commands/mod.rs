//! One module per subcommand.

pub mod bench;
pub mod figures;
pub mod fk;
pub mod inspect;
pub mod intent;
pub mod intent_bench;
pub mod learn;
pub mod reach;
pub mod run;
