//! `[[gates]]` added to the scene, and looked up by name.

use std::collections::HashMap;

use pmp_field::GateId;
use pmp_synergy::{Gate, MAX_STROKES, Scene};

use crate::ScenarioError;
use crate::check::{DURATION, GATE_RATE, TIME, err, within};
use crate::format::GateSpec;

/// The scene's gates by name: one id for a single gate, `count` for a stroke sequence.
pub(super) struct Gates<'a> {
    ids: HashMap<&'a str, (Vec<GateId>, bool)>,
    /// Gate names, in scene order (stroke sequences as `name[i]`).
    pub names: Vec<String>,
    /// The last deadline of any gate (s), or `None` without terminal gates.
    pub last_end: Option<f64>,
}

impl<'a> Gates<'a> {
    /// Checks `specs` and adds their gates to `scene`.
    pub fn add(specs: &'a [GateSpec], scene: &mut Scene) -> Result<Self, ScenarioError> {
        let mut gates = Gates { ids: HashMap::new(), names: Vec::new(), last_end: None };
        for (i, g) in specs.iter().enumerate() {
            let path = format!("gates[{i}]");
            if gates.ids.contains_key(g.name.as_str()) {
                return Err(err(&format!("{path}.name"), format!("duplicate gate name `{}`", g.name)));
            }
            let made = made(g, &path)?;
            // Every gate closes within TIME (a day and more): a stroke sequence of allowed
            // durations and counts may still reach past it.
            if let Some(end) = made.iter().filter_map(Gate::end).reduce(f64::max) {
                if end > TIME.max {
                    return Err(err(
                        &path,
                        format!("closes at {end} s, after {} s (scenarios/README.md, \"Ranges\")", TIME.max),
                    ));
                }
                gates.last_end = Some(gates.last_end.map_or(end, |e| e.max(end)));
            }
            let single = made.len() == 1 && g.count.is_none();
            let ids = made
                .into_iter()
                .enumerate()
                .map(|(k, gate)| {
                    gates.names.push(if single { g.name.clone() } else { format!("{}[{k}]", g.name) });
                    scene.add_gate(gate)
                })
                .collect();
            gates.ids.insert(&g.name, (ids, g.count.is_some()));
        }
        Ok(gates)
    }

    /// The single gate named `name` (not a stroke sequence), or an error of `path`.
    pub fn single(&self, name: &str, path: &str) -> Result<GateId, ScenarioError> {
        match self.ids.get(name) {
            Some((ids, _)) if ids.len() == 1 => Ok(ids[0]),
            _ => Err(self.unknown(path, name, false)),
        }
    }

    /// The gates of the stroke sequence `name`, or an error of `path`.
    pub fn sequence(&self, name: &str, path: &str) -> Result<&[GateId], ScenarioError> {
        match self.ids.get(name) {
            Some((ids, sequence)) if ids.len() > 1 || *sequence => Ok(ids),
            _ => Err(self.unknown(path, name, true)),
        }
    }

    fn unknown(&self, path: &str, name: &str, sequence: bool) -> ScenarioError {
        match (self.ids.get(name), sequence) {
            (Some(_), true) => err(path, format!("gate `{name}` is not a stroke sequence (give it `count`)")),
            (Some(_), false) => {
                err(path, format!("gate `{name}` is a stroke sequence: bind the field to a single gate"))
            }
            (None, _) => {
                let mut known: Vec<&str> = self.ids.keys().copied().collect();
                known.sort_unstable();
                let hint = pmp_chain::names::closest(name, known.iter().copied())
                    .map_or(String::new(), |c| format!("; did you mean `{c}`?"));
                err(path, format!("unknown gate `{name}`{hint} (gates: {})", known.join(", ")))
            }
        }
    }
}

/// The gates of one `[[gates]]` entry: a terminal or constant gate, or a stroke sequence.
fn made(g: &GateSpec, path: &str) -> Result<Vec<Gate>, ScenarioError> {
    let t0 = within(&format!("{path}.t0"), g.t0, TIME)?;
    Ok(match (g.duration, g.rate, g.count) {
        (Some(d), None, None) => {
            if g.overlap.is_some() {
                return Err(err(&format!("{path}.overlap"), "only a stroke sequence (with `count`) has an overlap"));
            }
            vec![Gate::terminal(t0, within(&format!("{path}.duration"), d, DURATION)?).map_err(|e| err(path, e))?]
        }
        (None, Some(rate), None) => {
            vec![Gate::constant(t0, within(&format!("{path}.rate"), rate, GATE_RATE)?).map_err(|e| err(path, e))?]
        }
        (Some(d), None, Some(count)) => {
            let d = within(&format!("{path}.duration"), d, DURATION)?;
            if !(1..=MAX_STROKES).contains(&count) {
                return Err(err(
                    &format!("{path}.count"),
                    format!("must be in [1, {MAX_STROKES}] strokes, got {count}"),
                ));
            }
            let overlap = g.overlap.unwrap_or(0.5);
            if !(0.0..1.0).contains(&overlap) {
                return Err(err(&format!("{path}.overlap"), format!("must be in [0, 1), got {overlap}")));
            }
            Gate::strokes(t0, d, count, overlap).map_err(|e| err(path, e))?
        }
        _ => {
            return Err(err(
                path,
                "give `duration` (terminal gate), `duration` and `count` (stroke sequence), or `rate` (constant gate)",
            ));
        }
    })
}
