//! Where a robot stands: the lowest points of its feet's collision shapes, the corners of a
//! support polygon (`pmp_field::BalanceField`).

use nalgebra::{Point3, Vector3};
use pmp_chain::{Data, Model};

use crate::convert;
use crate::{CollideError, CollisionModel};

/// Directions fanned around −z that find a shape's lowest points: a support point toward
/// (cos θ, sin θ, −[`STEEP`]) is the lowest point that lies farthest toward θ. On a flat-bottomed
/// shape (a box, a mesh sole) that is a corner of its bottom face; on a round one (a sphere, a
/// capsule's end), a point within r/STEEP of its lowest.
const FAN: usize = 16;
const STEEP: f64 = 100.0;

/// The ground contacts of the links named in `feet` at the posture in `data` (forward
/// kinematics done): each shape's lowest points (16 support points fanned around −z of the base
/// frame), kept where they lie within `tolerance` (m) of the lowest point of all the feet, as
/// (x, y) in the base frame. The base frame is the ground's: root the chain at a sole, z up.
///
/// Errors: a name that is not a link of the model, or a link without collision shapes in
/// `collision` (both [`CollideError::BadFoot`]).
pub fn ground_contacts(
    collision: &CollisionModel,
    model: &Model,
    data: &Data,
    feet: &[&str],
    tolerance: f64,
) -> Result<Vec<[f64; 2]>, CollideError> {
    let each = foot_contacts(collision, model, data, feet, tolerance)?;
    Ok(each.iter().flatten().map(|p| [p.x, p.y]).collect())
}

/// [`ground_contacts`] foot by foot, in 3-D: the points of each link of `feet` (in its order)
/// that stand on the ground, in the base frame; a foot whose lowest point is raised above the
/// others by more than `tolerance` has none.
pub fn foot_contacts(
    collision: &CollisionModel,
    model: &Model,
    data: &Data,
    feet: &[&str],
    tolerance: f64,
) -> Result<Vec<Vec<Point3<f64>>>, CollideError> {
    let mut each: Vec<Vec<Point3<f64>>> = Vec::new();
    for &foot in feet {
        let mut points = Vec::new();
        let bad = |reason: String| CollideError::BadFoot { link: foot.to_owned(), reason };
        let frame = model.frame_id(foot).map_err(|_| bad("not a link of the chain".into()))?;
        let link = collision.link(frame).filter(|l| !l.shapes().is_empty()).ok_or_else(|| {
            let with: Vec<&str> =
                collision.links().iter().filter(|l| !l.shapes().is_empty()).map(|l| l.name()).collect();
            bad(format!("it has no collision shapes (links with shapes: {})", with.join(", ")))
        })?;
        for shape in link.shapes() {
            let support = shape.shape().as_support_map().ok_or_else(|| bad("a shape that is not convex".into()))?;
            let pose = convert::pose_to_parry(&(data.frame_pose(frame) * shape.placement()));
            for k in 0..FAN {
                let theta = std::f64::consts::TAU * k as f64 / FAN as f64;
                let dir = convert::vector_to_parry(&Vector3::new(theta.cos(), theta.sin(), -STEEP));
                points.push(convert::point_from_parry(support.support_point(&pose, dir)));
            }
        }
        each.push(points);
    }
    let lowest = each.iter().flatten().map(|p| p.z).fold(f64::INFINITY, f64::min);
    each.iter_mut().for_each(|points| points.retain(|p| p.z <= lowest + tolerance));
    Ok(each)
}
