//! One test per file of `tests/malformed/`: each must give its intended typed error.

use pmp_urdf::{Robot, UrdfError};

fn load(name: &str) -> UrdfError {
    let path = format!("{}/tests/malformed/{name}.urdf", env!("CARGO_MANIFEST_DIR"));
    match Robot::from_file(&path) {
        Ok(_) => panic!("{name}.urdf loaded"),
        Err(e) => {
            println!("{name}: {e}");
            e
        }
    }
}

macro_rules! malformed {
    ($($name:ident => $pattern:pat $(if $guard:expr)?),* $(,)?) => {
        $(
            #[test]
            fn $name() {
                let e = load(stringify!($name));
                assert!(matches!(e, $pattern $(if $guard)?), "{}: unexpected error {e:?}", stringify!($name));
            }
        )*
    };
}

malformed! {
    duplicate_link => UrdfError::DuplicateLink(ref l) if l == "a",
    duplicate_joint => UrdfError::DuplicateJoint(ref j) if j == "j",
    unknown_parent => UrdfError::DanglingJoint { ref joint, role: "parent", ref link } if joint == "j" && link == "ghost",
    unknown_child => UrdfError::DanglingJoint { role: "child", ref link, .. } if link == "ghost",
    several_roots => UrdfError::SeveralRoots(ref roots) if roots == &["a", "c"],
    cycle => UrdfError::Cycle(ref links) if links == &["c"],
    two_parents => UrdfError::SeveralParents { ref link, ref first, ref second } if link == "b" && first == "j" && second == "k",
    garbled_vector => UrdfError::BadNumber { ref element, ref attribute, ref value, .. }
        if element == "joint `j` <origin>" && attribute == "xyz" && value == "1 oops 2 3",
    short_vector => UrdfError::BadNumber { ref attribute, .. } if attribute == "xyz",
    long_vector => UrdfError::BadNumber { ref attribute, ref value, .. } if attribute == "rpy" && value == "1 2 3 4",
    malformed_number => UrdfError::BadNumber { ref value, .. } if value == "1.0 2.10.110 3.0",
    bad_version => UrdfError::BadVersion { ref value, .. } if value == "1.0.0",
    unsupported_version => UrdfError::UnsupportedVersion { ref value } if value == "2.0",
    garbled_limit => UrdfError::BadNumber { ref attribute, ref value, .. } if attribute == "lower" && value == "-1x",
    nan_axis => UrdfError::BadNumber { ref element, .. } if element == "joint `j` <axis>",
    zero_axis => UrdfError::ZeroAxis { ref joint } if joint == "j",
    floating => UrdfError::UnsupportedJoint { ref joint, ref kind } if joint == "j" && kind == "floating",
    planar => UrdfError::UnsupportedJoint { ref kind, .. } if kind == "planar",
    xacro => UrdfError::Xacro { .. },
    missing_limit => UrdfError::MissingLimits { ref joint, kind: "revolute" } if joint == "j",
    unclosed_tag => UrdfError::Xml { .. },
    unknown_joint_type => UrdfError::Invalid(ref m) if m.contains("hinge"),
    missing_parent_element => UrdfError::Invalid(ref m) if m.contains("parent"),
    no_links => UrdfError::NoLinks,
    not_robot => UrdfError::Invalid(ref m) if m.contains("<model>"),
    negative_radius => UrdfError::BadGeometry { ref link, .. } if link == "a",
    empty_link_name => UrdfError::EmptyName("link"),
    far_origin => UrdfError::BadNumber { ref element, ref attribute, ref expected, .. }
        if element == "joint `j` <origin>" && attribute == "xyz" && expected.contains("±1000 m"),
    huge_inertia => UrdfError::BadNumber { ref attribute, ref expected, .. }
        if attribute == "ixz" && expected.contains("kg·m²"),
}

/// urdfdom's own version tests (urdf_version_test.cpp): each of these is refused there, with the
/// reason it gives.
#[test]
fn the_version_attribute_is_checked_as_urdfdom_checks_it() {
    let cases = [
        ("foo", "form"),
        ("1", "form"),
        ("1.0.0", "form"),
        ("1.", "form"),
        ("abc", "form"),
        (".1", "blank"),
        ("-1.0", "positive"),
        ("1.-1", "positive"),
        ("a.c", "integers"),
        ("1.c", "integers"),
        ("1.0~pre6", "integers"),
    ];
    for (value, reason) in cases {
        let text = format!(r#"<robot name="r" version="{value}"><link name="a"/></robot>"#);
        match Robot::from_urdf_str(&text) {
            Err(UrdfError::BadVersion { value: v, reason: r }) => {
                assert_eq!(v, value);
                assert!(r.contains(reason), "{value}: {r}");
            }
            other => panic!("{value}: {other:?}"),
        }
    }
    // Well formed but not a version pmp reads (urdfdom 6.0: "versions from 1.0 upto 1.2").
    for value in ["2.0", "1.3", "0.9", "1.10"] {
        let text = format!(r#"<robot name="r" version="{value}"><link name="a"/></robot>"#);
        match Robot::from_urdf_str(&text) {
            Err(UrdfError::UnsupportedVersion { value: v }) => assert_eq!(v, value),
            other => panic!("{value}: {other:?}"),
        }
    }
    // A bare major number is malformed, not unsupported (urdfdom: "in the form 'x.y'").
    match Robot::from_urdf_str(r#"<robot name="r" version="2"><link name="a"/></robot>"#) {
        Err(UrdfError::BadVersion { value, reason }) => {
            assert_eq!(value, "2");
            assert!(reason.contains("form"), "{reason}");
        }
        other => panic!("2: {other:?}"),
    }
    for value in ["1.0", "1.1", "1.2"] {
        let text = format!(r#"<robot name="r" version="{value}"><link name="a"/></robot>"#);
        assert!(Robot::from_urdf_str(&text).is_ok(), "{value}");
    }
}

#[test]
fn a_missing_file_is_an_io_error() {
    assert!(matches!(Robot::from_file("/nonexistent/robot.urdf"), Err(UrdfError::Io { .. })));
}

#[test]
fn a_xacro_file_name_is_refused_before_reading() {
    assert!(matches!(Robot::from_file("/nonexistent/robot.urdf.xacro"), Err(UrdfError::Xacro { .. })));
}

#[test]
fn every_file_of_the_corpus_has_a_test() {
    let dir = format!("{}/tests/malformed", env!("CARGO_MANIFEST_DIR"));
    let this = include_str!("malformed.rs");
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let stem = path.file_stem().unwrap().to_str().unwrap().to_owned();
        assert!(this.contains(&format!("    {stem} => ")), "{stem}.urdf has no test");
    }
}
