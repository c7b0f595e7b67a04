//! The `ROBOT` argument: a URDF file or a built-in model ([`pmp_urdf::RobotSource`], which
//! reads scenario bodies and Python's robots the same way), and [`ChainArgs`], the chain a
//! command works on (`ROBOT [--base B] --tip T`, flattened into fk, reach, learn and intent).

use pmp_chain::names::hint;
use pmp_chain::{FrameId, JointKind, Model, Variable};
use pmp_urdf::{BUILTINS, RobotChain, RobotSource, UrdfError, Warning};
use serde::Serialize;

use crate::CliError;

/// Help text for `ROBOT` arguments.
pub const ROBOT_HELP: &str = "URDF file, or builtin:paper-arm / builtin:paper-arm-left";

/// Loads `ROBOT`: `builtin:paper-arm`, `builtin:paper-arm-left` or a URDF path. A misspelt
/// built-in name gets a did-you-mean, and so does a missing file named like a built-in
/// (`paper-arm` without `builtin:`).
pub fn load(arg: &str) -> Result<RobotSource, CliError> {
    let builtins: Vec<String> = BUILTINS.iter().map(|b| format!("builtin:{b}")).collect();
    let choices = || builtins.iter().map(String::as_str);
    match RobotSource::parse(arg) {
        Err(UrdfError::UnknownBuiltin { name }) => Err(CliError::Message(format!(
            "unknown built-in robot `{name}`{}",
            hint(&format!("builtin:{name}"), choices())
        ))),
        Err(e) if !arg.starts_with("builtin:") && !std::path::Path::new(arg).exists() => {
            let with_extension = format!("{arg}.urdf");
            if std::path::Path::new(&with_extension).is_file() {
                return Err(CliError::Message(format!("{e}; did you mean `{with_extension}`?")));
            }
            let builtin = format!("builtin:{arg}");
            // `closest` skips an exact match: `paper-arm` is `builtin:paper-arm` itself.
            let exact = choices().find(|b| *b == builtin);
            match exact.or_else(|| pmp_chain::names::closest(&builtin, choices())) {
                Some(b) => Err(CliError::Message(format!("{e}; did you mean the built-in model `{b}`?"))),
                None => Err(e.into()),
            }
        }
        other => Ok(other?),
    }
}

/// `ROBOT [--base B] --tip T`. A command that says more about the base or the tip (its
/// frame, what it is) sets its own help with `#[command(mut_args(help("base", …)))]`.
#[derive(clap::Args)]
pub struct ChainArgs {
    /// The robot (its help: [`ROBOT_HELP`]).
    #[arg(help = ROBOT_HELP)]
    pub robot: String,
    /// Base link of the chain [default: the robot's root link].
    #[arg(long)]
    pub base: Option<String>,
    /// Tip link (or frame) of the chain.
    #[arg(long)]
    pub tip: String,
}

impl ChainArgs {
    /// Loads `ROBOT` and cuts out the chain from `--base` to `--tip`, whose tip is then known
    /// to be a frame of the model (a built-in model's chain is the whole model: its tip is
    /// checked here, with a did-you-mean).
    pub fn load(&self) -> Result<RobotChain, CliError> {
        let chain = load(&self.robot)?.chain(self.base.as_deref(), &self.tip)?;
        self.tip_frame(&chain.model)?;
        Ok(chain)
    }

    /// `--tip` as a frame of `model`; the error suggests the closest frame and lists them when
    /// there are few ([`pmp_chain::names::hint`]).
    pub fn tip_frame(&self, model: &Model) -> Result<FrameId, CliError> {
        model
            .frame_id(&self.tip)
            .map_err(|_| CliError::Message(format!("unknown tip `{}`{}", self.tip, hint(&self.tip, model.frames()))))
    }
}

/// Sets the help of the argument `id` (e.g. `--base` of [`ChainArgs`]) for one command, in
/// place: the arguments keep their order in the usage line.
pub fn help(id: &'static str, text: &'static str) -> impl FnMut(clap::Arg) -> clap::Arg {
    move |arg| if arg.get_id() == id { arg.help(text) } else { arg }
}

/// Checks that `option` gives one `item` per degree of freedom of `model`; the error names the
/// chain's variables, e.g. `--start has 3 values but the chain has 7 degrees of freedom (j1, …)`.
pub fn one_per_dof(model: &Model, option: &str, given: usize, item: &str) -> Result<(), CliError> {
    if given == model.dof() {
        return Ok(());
    }
    let names: Vec<&str> = model.variables().iter().map(|v| v.name.as_str()).collect();
    Err(CliError::Message(format!(
        "{option} has {} but the chain has {} ({})",
        plural(given, item),
        count(model.dof(), "degree of freedom", "degrees of freedom"),
        names.join(", ")
    )))
}

/// How joint values were written on the command line. Radians are the CLI's unit (as in the
/// libraries and the JSON files); the `-deg` options (`--q-deg`, `--start-deg`) take degrees.
/// Prismatic joints are in metres either way.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Unit {
    /// rad (m for prismatic joints).
    Radians,
    /// deg (m for prismatic joints).
    Degrees,
}

impl Unit {
    /// `v` written in this unit, in rad (m).
    fn to_si(self, kind: JointKind, v: f64) -> f64 {
        match (self, kind) {
            (Unit::Degrees, JointKind::Revolute) => v.to_radians(),
            _ => v,
        }
    }

    /// `v` (rad, m) as written in this unit.
    fn written(self, kind: JointKind, v: f64) -> f64 {
        match (self, kind) {
            (Unit::Degrees, JointKind::Revolute) => v.to_degrees(),
            _ => v,
        }
    }

    /// The unit's symbol for a joint of `kind`.
    fn symbol(self, kind: JointKind) -> &'static str {
        match (self, kind) {
            (_, JointKind::Prismatic) => "m",
            (Unit::Radians, JointKind::Revolute) => "rad",
            (Unit::Degrees, JointKind::Revolute) => "deg",
        }
    }
}

/// `values` written in `unit`, one per variable of `variables`, in rad and m.
pub fn to_si(variables: &[&Variable], values: &[f64], unit: Unit) -> Vec<f64> {
    // Every value is kept, converted where its joint is known: a list of the wrong length stays
    // wrong, for the length check downstream to report (zip would cut it silently).
    values.iter().enumerate().map(|(i, &x)| variables.get(i).map_or(x, |v| unit.to_si(v.kind, x))).collect()
}

/// Where joint values came from, for [`limit_warnings`]: the option as the user wrote it
/// (`--q`, `--start zero`), the unit it is in, and its degree twin (`--q-deg`) when a slip
/// into degrees can be corrected with one.
pub struct Given {
    /// The option, as a message names it.
    pub option: String,
    /// The unit its values were written in.
    pub unit: Unit,
    /// The option taking degrees instead, suggested when the values look like degrees.
    pub degrees_twin: Option<&'static str>,
}

impl Given {
    /// Values of `option` in radians, whose degree twin is `twin` (`--q`, `--q-deg`).
    pub fn radians(option: impl Into<String>, twin: &'static str) -> Self {
        Self { option: option.into(), unit: Unit::Radians, degrees_twin: Some(twin) }
    }

    /// Values of `option` in degrees.
    pub fn degrees(option: impl Into<String>) -> Self {
        Self { option: option.into(), unit: Unit::Degrees, degrees_twin: None }
    }

    /// Values not typed as numbers (`--start zero`): no unit slip to suggest.
    pub fn word(option: impl Into<String>) -> Self {
        Self { option: option.into(), unit: Unit::Radians, degrees_twin: None }
    }
}

/// Beyond this many joints out of range, one summarising line instead of one per joint.
const WARN_LINES_AT_MOST: usize = 4;

/// A number as short as it can be and still readable: at most 4 decimals, no trailing zeros.
fn short(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_owned() } else { s };
    if s == "-0" { "0".to_owned() } else { s }
}

/// Whether `q` (rad, m) is inside `v`'s limits, up to rounding (a limit written in degrees
/// comes back 1 ulp off).
fn inside(v: &Variable, q: f64) -> bool {
    v.limits.is_none_or(|l| {
        let slack = 1e-9 * l.lower.abs().max(l.upper.abs()).max(1.0);
        q >= l.lower - slack && q <= l.upper + slack
    })
}

/// What to warn about joint values `q` (rad, m; one per variable of `variables`) that lie
/// outside their joints' limits, without the `pmp: warning: ` prefix: one line per joint
/// (`--q: joint `j2` = -45 rad is outside its range [-1.7628, 1.7628] rad`), one summarising
/// line when many are, then `these look like degrees: use --q-deg` when the values would all
/// be inside their limits read as degrees. Empty when every value is inside.
pub fn limit_warnings(given: &Given, variables: &[&Variable], q: &[f64]) -> Vec<String> {
    let unit = given.unit;
    let outside: Vec<(&Variable, f64)> =
        variables.iter().zip(q).filter(|(v, x)| !inside(v, **x)).map(|(v, &x)| (*v, x)).collect();
    let written = |v: &Variable, x: f64| format!("{} {}", short(unit.written(v.kind, x)), unit.symbol(v.kind));
    let mut lines: Vec<String> = if outside.len() <= WARN_LINES_AT_MOST {
        outside
            .iter()
            .map(|&(v, x)| {
                let l = v.limits.expect("only a limited joint is outside");
                let u = unit.symbol(v.kind);
                format!(
                    "{}: joint `{}` = {} is outside its range [{}, {}] {u}",
                    given.option,
                    v.name,
                    written(v, x),
                    short(unit.written(v.kind, l.lower)),
                    short(unit.written(v.kind, l.upper))
                )
            })
            .collect()
    } else {
        let listed: Vec<String> = outside.iter().map(|&(v, x)| format!("`{}` = {}", v.name, written(v, x))).collect();
        vec![format!(
            "{}: {} of {} joint values are outside their ranges ({}); `pmp inspect ROBOT` lists the ranges",
            given.option,
            outside.len(),
            q.len(),
            listed.join(", ")
        )]
    };
    // Degrees typed as radians: every value inside its limits once read as degrees, and at
    // least one beyond a half turn (a value just past a limit is a slip, not a unit).
    let as_degrees = variables.iter().zip(q).all(|(v, &x)| inside(v, Unit::Degrees.to_si(v.kind, x)));
    let large = outside.iter().any(|(v, x)| v.kind == JointKind::Revolute && x.abs() > std::f64::consts::PI);
    if let Some(twin) = given.degrees_twin
        && unit == Unit::Radians
        && large
        && as_degrees
    {
        lines.push(format!("{}: these look like degrees: use {twin}", given.option));
    }
    lines
}

/// Prints warnings (from [`limit_warnings`]) on stderr.
pub fn print_lines(lines: &[String]) {
    for line in lines {
        eprintln!("pmp: warning: {line}");
    }
}

/// `n` and `noun`, plural (`noun` + s) when `n` is not 1: `1 target`, `2 targets`.
pub fn plural(n: usize, noun: &str) -> String {
    if n == 1 { format!("1 {noun}") } else { format!("{n} {noun}s") }
}

/// `n` and the singular `one` or the plural `many`: `1 degree of freedom`, `7 degrees of freedom`.
pub fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// A load warning as the `--json` outputs carry it.
#[derive(Serialize)]
pub struct JsonWarning<'a> {
    element: &'a str,
    line: usize,
    message: &'a str,
}

/// `warnings` for a JSON output.
pub fn json_warnings(warnings: &[Warning]) -> Vec<JsonWarning<'_>> {
    warnings.iter().map(|w| JsonWarning { element: &w.element, line: w.line, message: &w.message }).collect()
}

/// Prints `warnings` on stderr, so that stdout stays the command's result.
pub fn print_warnings(source: &str, warnings: &[Warning]) {
    for w in warnings {
        eprintln!("pmp: warning: {source}: {w}");
    }
}
