//! One module per subcommand.

pub mod bench;
pub mod figures;
pub mod fk;
pub mod inspect;
pub mod learn;
pub mod reach;
pub mod run;
pub mod scenery;
