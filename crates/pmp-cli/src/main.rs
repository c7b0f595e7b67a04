//! `pmp`: the command line of the Passive Motion Paradigm workspace.
//!
//! What lives where:
//! - [`commands`]: one module per subcommand, each its `Args` (clap) and
//!   `run(&Args) -> Result<(), CliError>`; a command never imports another;
//! - [`present`]: how a gesture is shown (`gesture.png`, obstacles and clearances, plotted
//!   series, `gesture.rrd` with the feature `rerun`), from one view struct;
//! - [`robot_arg`]: the `ROBOT` argument and [`robot_arg::ChainArgs`] (`ROBOT [--base] --tip`),
//!   which fk, reach, learn and intent flatten;
//! - [`lists`]: parsers of the comma-separated list options, one element each;
//! - [`error`], [`output`], [`progress`]: the error type, stdout without panics, progress bars.
//!
//! Imports run one way: `commands` use `present` and the helpers below it; `present` uses only
//! `error`.

mod commands;
mod error;
mod lists;
mod output;
mod present;
mod progress;
mod robot_arg;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub use error::CliError;

#[derive(Parser)]
#[command(name = "pmp", version, about = "Passive Motion Paradigm: robots, kinematics and gestures")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print a robot's tree (links, joints, types, limits), its tips and its degrees of freedom.
    Inspect(commands::inspect::Args),
    /// Tip pose and 6×n Jacobian of a chain, relative to its base link, at given configurations.
    Fk(commands::fk::Args),
    /// Run a scenario file; write report.json, record.csv and gesture.png to a folder.
    Run(commands::run::Args),
    /// Regenerate the paper's Figs. 2, 3, 4, 6, 7, 8, 9 as PNG, with summary.json.
    Figures(commands::figures::Args),
    /// Reach a chain's tip to target poses by covert gestures, in parallel; success rate and timing.
    #[command(long_about = commands::reach::LONG_ABOUT)]
    Reach(commands::reach::Args),
    /// Learn a chain's forward model by babbling, train a network on it, test it, save it (.safetensors).
    #[command(long_about = commands::learn::LONG_ABOUT)]
    Learn(commands::learn::Args),
    /// Guess a partner's goal among candidates from the first part of its reach (covert gestures).
    #[command(long_about = commands::intent::LONG_ABOUT)]
    Intent(commands::intent::Args),
    /// Evaluate intention reading on seeded random reaches: accuracy against a velocity baseline.
    #[command(name = "intent-bench", long_about = commands::intent_bench::LONG_ABOUT)]
    IntentBench(commands::intent_bench::Args),
    /// Measure step costs: `pmp bench scaling` times PMP and a DLS baseline from 7 to 4096 DoF.
    Bench(commands::bench::Args),
}

/// The exit status after an interrupt: 128 + SIGINT, as shells report it.
const INTERRUPTED: u8 = 130;

/// On Ctrl-C (or SIGTERM, SIGHUP): remove the temporaries of unfinished files and exit. Every
/// output lands through pmp-io, so the files already in place are complete, and a batch being
/// renamed (`pmp run`'s report and record) finishes first: nothing is left half-written.
fn handle_interrupts() {
    let installed = ctrlc::set_handler(|| {
        // Held until the exit: no file is renamed into place after this point.
        let _held = pmp_io::interrupt();
        eprintln!("pmp: interrupted; the files already written are complete, the others were not written");
        std::process::exit(i32::from(INTERRUPTED));
    });
    if let Err(e) = installed {
        eprintln!("pmp: warning: no interrupt handler ({e}): Ctrl-C may leave temporary files (*.tmp-*)");
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    handle_interrupts();
    let result = match &cli.command {
        Command::Inspect(args) => commands::inspect::run(args),
        Command::Fk(args) => commands::fk::run(args),
        Command::Run(args) => commands::run::run(args),
        Command::Figures(args) => commands::figures::run(args),
        Command::Reach(args) => commands::reach::run(args),
        Command::Learn(args) => commands::learn::run(args),
        Command::Intent(args) => commands::intent::run(args),
        Command::IntentBench(args) => commands::intent_bench::run(args),
        Command::Bench(args) => commands::bench::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pmp: error: {e}");
            ExitCode::FAILURE
        }
    }
}
