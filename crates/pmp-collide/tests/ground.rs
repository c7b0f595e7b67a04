//! Where the feet touch the ground: `ground_contacts` against the geometry written in the URDF.

use pmp_chain::Data;
use pmp_collide::{CollideError, CollisionModel, foot_contacts, ground_contacts};
use pmp_urdf::{Robot, Selection};

/// Talos (robots/talos) rooted at its left sole in its half-sitting posture: each foot is a
/// 0.21 × 0.13 × 0.02 m box 0.1 m below its ankle (its bottom 3 mm below the sole frame), so
/// the contacts are the bottom corners, ±0.105 m by ±0.065 m about each sole, the right sole
/// 0.17 m to the right. Exact up to the support points' tilt (a box's corner exactly) and the
/// posture's rounding (the SRDF's 6-digit angles leave the feet parallel to 1e-6 rad).
#[test]
fn talos_stands_on_the_corners_of_its_soles() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/talos/talos.urdf");
    let selection = Selection::new("left_sole_link").tip("gripper_right_base_link").tip("right_sole_link");
    let robot = Robot::from_file(path).unwrap().select(&selection).unwrap();
    let model = robot.model();
    let deg = [
        -0.0979, -25.671, 49.239, -23.569, 0.0, 0.0, 0.0, 0.3874, -14.809, -9.915, 0.01146, -30.101, 0.0, 0.0, 5.7296,
        0.0, 0.0, -23.569, 49.239, -25.671, -0.0979,
    ];
    let q: Vec<f64> = deg.iter().map(|d: &f64| d.to_radians()).collect();
    let mut data = Data::new(model);
    data.update(model, &q).unwrap();
    let feet = ["leg_left_6_link", "leg_right_6_link"];
    // Only the feet's shapes: no other link's mesh is read (the vendored file has none).
    let collision = CollisionModel::from_robot_links(&robot, &feet).unwrap();
    let mut got = ground_contacts(&collision, model, &data, &feet, 0.005).unwrap();
    // Each corner is found by the directions of its quadrant: once per corner, to 0.1 mm.
    let key = |p: &[f64; 2]| ((p[0] * 1e4).round() as i64, (p[1] * 1e4).round() as i64);
    got.sort_by_key(key);
    got.dedup_by_key(|p| key(p));
    let mut want: Vec<[f64; 2]> = [0.0, -0.17]
        .iter()
        .flat_map(|y| [[-0.105, y - 0.065], [-0.105, y + 0.065], [0.105, y - 0.065], [0.105, y + 0.065]])
        .collect();
    want.sort_by_key(key);
    assert_eq!(got.len(), want.len(), "{got:?}");
    for (g, w) in got.iter().zip(&want) {
        assert!((g[0] - w[0]).abs() < 1e-4 && (g[1] - w[1]).abs() < 1e-4, "{g:?} vs {w:?}");
    }
    // A foot that carries no shapes, or is not a link, is named.
    let sole = ground_contacts(&collision, model, &data, &["left_sole_link"], 0.005).unwrap_err();
    assert!(matches!(&sole, CollideError::BadFoot { link, .. } if link == "left_sole_link"), "{sole}");
    assert!(sole.to_string().contains("leg_left_6_link"), "the message lists the links with shapes: {sole}");
    assert!(ground_contacts(&collision, model, &data, &["shoe"], 0.005).is_err());

    // Foot by foot: the same points, each on its own foot's side (the right sole 0.17 m to the
    // right), 3 mm below the left sole, the frame's ground (the right foot 0.3 mm lower: the
    // posture's degrees to four decimals leave the legs that much unequal). A foot lifted by
    // centimetres stands on nothing.
    let each = foot_contacts(&collision, model, &data, &feet, 0.005).unwrap();
    let flat: Vec<[f64; 2]> = each.iter().flatten().map(|p| [p.x, p.y]).collect();
    assert_eq!(flat, ground_contacts(&collision, model, &data, &feet, 0.005).unwrap());
    assert!(each[0].iter().all(|p| p.y.abs() < 0.066) && each[1].iter().all(|p| (p.y + 0.17).abs() < 0.066));
    assert!(each[0].iter().all(|p| (p.z + 0.003).abs() < 1e-12), "{each:?}");
    assert!(each[1].iter().all(|p| (p.z + 0.003).abs() < 1e-3), "{each:?}");
    let mut lifted = q.clone();
    // The right leg's hip pitch (index 17) raises its foot when bent a little more.
    lifted[17] -= 0.1;
    lifted[18] += 0.2;
    data.update(model, &lifted).unwrap();
    let each = foot_contacts(&collision, model, &data, &feet, 0.005).unwrap();
    assert!(!each[0].is_empty() && each[1].is_empty(), "{each:?}");
}
