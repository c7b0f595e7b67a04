//! The library's side of `pmp run`: scenario files and TOML text load, build and run; the
//! record's columns are record.csv's; errors read as the command line prints them.

use std::path::{Path, PathBuf};

use pmp_scenario::{Scenario, ScenarioError, run_file, run_str};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A fresh folder for scenario files written by a test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pmp-scenario-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_scenario_file_runs_and_its_columns_are_the_csv() {
    let file = repo().join("scenarios/panda_reach.toml");
    let run = run_file(&file).unwrap();
    assert!(run.outcome.report.reached, "{:#?}", run.outcome.report);
    assert!(run.annotations.warnings.is_empty(), "robots/panda.urdf loads without warnings");

    let name = file.display().to_string();
    let report = run.report_value(&name);
    assert_eq!(report["reached"], true);
    assert_eq!(report["scenario"], name.as_str());
    assert_eq!(report["description"], "Panda (URDF) reach with range of motion");
    let text: serde_json::Value = serde_json::from_str(&run.report_json(&name)).unwrap();
    assert_eq!(text, report, "report.json's text and value agree");

    let csv = run.record_csv();
    let columns = run.record_columns();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let names: Vec<&str> = columns.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, head);
    assert!(names.contains(&"panda.flange.error_m") && names.contains(&"panda.q7_rad"), "{names:?}");
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), run.outcome.record.samples.len());
    assert!(columns.iter().all(|(_, c)| c.len() == rows.len()));
    for (k, row) in rows.iter().enumerate() {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), columns.len(), "row {k}");
        for (cell, (name, column)) in cells.iter().zip(&columns) {
            let v = column[k];
            match cell.is_empty() {
                true => assert!(v.is_nan(), "{name}[{k}]: empty cell but {v}"),
                // Shortest round-trip text: the same f64, bit for bit.
                false => assert_eq!(cell.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{name}[{k}]"),
            }
        }
    }
}

#[test]
fn a_scenario_from_text_resolves_relative_paths_against_its_base_dir() {
    let text = r#"
        [[bodies]]
        name = "panda"
        robot = "robots/panda.urdf"
        tip = "panda_link8"
        q0_deg = [0, -45, 0, -135, 0, 90, 45]

        [[gates]]
        name = "reach"
        duration = 1.0

        [[tasks]]
        body = "panda"
        kind = "position"
        frame = "panda_link8"
        goal_offset = [0.1, 0.1, -0.1]
        gate = "reach"
    "#;
    let run = run_str(text, &repo()).unwrap();
    assert!(run.outcome.report.reached, "{:#?}", run.outcome.report);
    assert_eq!(run.annotations.gate_names, ["reach"]);
    assert_eq!(run.deadlines(), [1.0]);

    // Against another folder, the same path names no file: the error says which body's robot.
    let elsewhere = scratch("elsewhere");
    let err = run_str(text, &elsewhere).err().expect("no robots/ there");
    assert!(err.to_string().starts_with("bodies[0].robot (line 4): "), "{err}");
    assert!(err.to_string().contains("robots/panda.urdf"), "{err}");
}

#[test]
fn broken_scenarios_give_the_command_lines_messages() {
    let dir = scratch("broken");
    let file = dir.join("broken.toml");
    let shown = file.display();
    let body = "[[bodies]]\nname = \"right\"\nrobot = \"builtin:paper-arm\"\n";
    let gate = "[[gates]]\nname = \"reach\"\nduration = 1.0\n";
    let task = "[[tasks]]\nbody = \"right\"\nkind = \"position\"\nframe = \"hand_tip\"\ngoal_offset = [0.1, 0, 0]\n";

    // A meaning error: the file, the key, what is wrong (`pmp run` prints the same after
    // `pmp: error: `).
    std::fs::write(&file, format!("{body}{gate}{task}gate = \"nope\"\n")).unwrap();
    let err = run_file(&file).err().unwrap();
    // The key's line: three lines of body, three of gate, five of task, then `gate`.
    assert_eq!(err.to_string(), format!("{shown}: tasks[0].gate (line 12): unknown gate `nope` (gates: reach)"));
    let ScenarioError::InFile { source, .. } = &err else { panic!("{err:?}") };
    assert!(matches!(&**source, ScenarioError::Invalid { key, .. } if key == "tasks[0].gate"), "{source:?}");

    // From text, the same message without the file.
    let text = std::fs::read_to_string(&file).unwrap();
    let err = run_str(&text, &dir).err().unwrap();
    assert_eq!(err.to_string(), "tasks[0].gate (line 12): unknown gate `nope` (gates: reach)");

    // A shape error: toml's message, after the file's name.
    std::fs::write(&file, format!("{body}colour = \"red\"\n{gate}")).unwrap();
    let err = run_file(&file).err().unwrap().to_string();
    assert!(err.starts_with(&format!("{shown}: ")) && err.contains("unknown field `colour`"), "{err}");
    assert_eq!(
        Scenario::from_toml_str("duration = \"long\"").err().unwrap().to_string(),
        toml::from_str::<Scenario>("duration = \"long\"").err().unwrap().to_string()
    );

    // Build errors without a key, and missing files.
    std::fs::write(&file, "").unwrap();
    let err = run_file(&file).err().unwrap().to_string();
    assert_eq!(err, format!("{shown}: bodies: a scenario needs at least one [[bodies]] entry"));
    let err = run_file(Path::new("/nonexistent/scenario.toml")).err().unwrap().to_string();
    assert!(err.starts_with("cannot read `/nonexistent/scenario.toml`: "), "{err}");
    let robot = "[[bodies]]\nname = \"right\"\nrobot = \"builtin:paper-leg\"\n";
    std::fs::write(&file, robot).unwrap();
    let err = run_file(&file).err().unwrap().to_string();
    assert_eq!(
        err,
        format!(
            "{shown}: bodies[0].robot (line 3): unknown built-in robot `paper-leg` (known: builtin:paper-arm, builtin:paper-arm-left)"
        )
    );
}

const ARM: &str = r#"
[[bodies]]
name = "arm"
robot = "builtin:paper-arm"
q0_deg = [0, 0, 0, 30, 0, 0, 0]

[[gates]]
name = "reach"
duration = 1.0

[[gates]]
name = "strokes"
duration = 0.5
count = 2
"#;

const GOAL: [f64; 3] = [0.1, -0.4, 0.6];

#[test]
fn extra_fields_are_bound_by_name_like_tasks() {
    use pmp_field::{Field, PositionField};
    use pmp_scenario::ExtraField;
    let task = format!(
        "{ARM}\n[[tasks]]\nname = \"hand\"\nbody = \"arm\"\nkind = \"position\"\nframe = \"hand_tip\"\ngate = \"reach\"\ngoal = {GOAL:?}\n"
    );
    let from_file = run_str(&task, Path::new(".")).unwrap();
    // The same field made in code, boxed, bound by the names of its body and gate: the same
    // gesture (Box<dyn Field> forwards every method, the stiffness included, so the same steps).
    let scenario = Scenario::from_toml_str(ARM).unwrap();
    let extra = ExtraField {
        body: "arm".into(),
        gate: "reach".into(),
        make: Box::new(|model| {
            let hand = model.frame_id("hand_tip").map_err(|e| e.to_string())?;
            let gate = pmp_field::GateId(0);
            let field = PositionField::reach(hand, GOAL.into(), gate, 1.0, 50.0).map_err(|e| e.to_string())?;
            Ok(Box::new(field.named("hand")) as Box<dyn Field>)
        }),
    };
    let from_code = scenario.build_with(Path::new("."), vec![extra]).unwrap().run().unwrap();
    assert_eq!(from_code.record_csv(), from_file.record_csv());
    assert!(from_code.outcome.report.reached);

    let fails = |body: &str, gate: &str, make: pmp_scenario::MakeField| {
        let extra = ExtraField { body: body.into(), gate: gate.into(), make };
        scenario.build_with(Path::new("."), vec![extra]).err().map(|e| e.to_string())
    };
    let never = || -> pmp_scenario::MakeField { Box::new(|_| Err("not reached".into())) };
    assert_eq!(fails("leg", "reach", never()).unwrap(), "fields[0].body: unknown body `leg` (bodies: arm)");
    assert!(fails("arm", "strokes", never()).unwrap().starts_with("fields[0].gate: "));
    assert!(fails("arm", "nope", never()).unwrap().starts_with("fields[0].gate: "));
    assert_eq!(fails("arm", "reach", never()).unwrap(), "fields[0]: not reached");
}
