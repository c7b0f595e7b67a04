//! The format's shape: every task kind refuses a key that is not its own (serde, one struct
//! per kind), naming the task, its kind and the key; the old `model` key names its replacement.

use pmp_scenario::Scenario;

const HEAD: &str = r#"
[[bodies]]
name = "arm"
robot = "builtin:paper-arm"

[[gates]]
name = "reach"
duration = 1.0
"#;

/// Each kind with its required keys.
const KINDS: [(&str, &str); 7] = [
    ("position", "body = \"arm\"\ngate = \"reach\"\nframe = \"hand_tip\"\ngoal = [0.3, -0.5, 0.6]"),
    ("pose", "body = \"arm\"\ngate = \"reach\"\nframe = \"hand_tip\"\naxis = [0, 0, 1]\nangle_deg = 10"),
    ("range_of_motion", "body = \"arm\"\ngate = \"reach\""),
    ("posture", "body = \"arm\"\ngate = \"reach\""),
    ("obstacles", "body = \"arm\"\ngate = \"reach\""),
    ("self_collision", "body = \"arm\"\ngate = \"reach\""),
    ("body_collision", "bodies = [\"arm\", \"other\"]\ngate = \"reach\""),
];

/// How a message names task 0 of `kind`.
fn task0(kind: &str) -> String {
    format!("tasks[0] ({} `{kind}` task)", if kind.starts_with('o') { "an" } else { "a" })
}

fn with_task(kind: &str, keys: &str, extra: &str) -> String {
    format!("{HEAD}\n[[tasks]]\nkind = \"{kind}\"\n{keys}\n{extra}\n")
}

#[test]
fn every_kind_refuses_an_unknown_key_by_name() {
    for (kind, keys) in KINDS {
        Scenario::from_toml_str(&with_task(kind, keys, "")).unwrap_or_else(|e| panic!("{kind}: {e}"));
        // `goal_offset` belongs to position tasks only; `nonsense` to none.
        for key in ["nonsense", "goal_offset"].into_iter().filter(|k| kind != "position" || *k == "nonsense") {
            let text = with_task(kind, keys, &format!("{key} = [0, 0, 0]"));
            let err = Scenario::from_toml_str(&text).err().unwrap_or_else(|| panic!("{kind} took `{key}`"));
            let err = err.to_string();
            assert!(err.contains(&format!("{}: unknown field `{key}`", task0(kind))), "{kind}: {err}");
        }
    }
    // The second task is named as such.
    let text = with_task("posture", KINDS[3].1, "")
        + &with_task("range_of_motion", KINDS[2].1, "rest_deg = [0]")[HEAD.len()..];
    let err = Scenario::from_toml_str(&text).err().unwrap().to_string();
    assert!(err.contains("tasks[1] (a `range_of_motion` task): unknown field `rest_deg`"), "{err}");
    let err = Scenario::from_toml_str(&with_task("positon", "", "")).err().unwrap().to_string();
    assert!(err.contains("tasks[0] (a `positon` task): unknown variant `positon`"), "{err}");
}

#[test]
fn the_old_model_key_names_its_replacement() {
    let cases = [
        ("position", KINDS[0].1, "model = \"hand.safetensors\"", "use `network = \"hand.safetensors\"`"),
        ("pose", KINDS[1].1, "model = \"rotation.safetensors\"", "use `network = \"rotation.safetensors\"`"),
        ("obstacles", KINDS[4].1, "model = \"capsules\"", "use `geometry = \"capsules\"`"),
        ("self_collision", KINDS[5].1, "model = \"shapes\"", "use `geometry = \"shapes\"`"),
        ("body_collision", KINDS[6].1, "model = \"capsules\"", "use `geometry = \"capsules\"`"),
    ];
    for (kind, keys, old, new) in cases {
        let err = Scenario::from_toml_str(&with_task(kind, keys, old)).err();
        let err = err.unwrap_or_else(|| panic!("{kind} took `model`")).to_string();
        let expected = format!("{}: the key `model` is renamed: {new}", task0(kind));
        assert!(err.contains(&expected), "{kind}: {err}");
    }
    // Other kinds never had it: an unknown key.
    let err = Scenario::from_toml_str(&with_task("posture", KINDS[3].1, "model = \"x\"")).err().unwrap().to_string();
    assert!(err.contains("tasks[0] (a `posture` task): unknown field `model`"), "{err}");
    let text = with_task("self_collision", KINDS[5].1, "geometry = \"capsule\"");
    let err = Scenario::from_toml_str(&text).err().unwrap().to_string();
    assert!(err.contains("unknown variant `capsule`, expected `shapes` or `capsules`"), "{err}");
}
