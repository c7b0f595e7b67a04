//! Support maps for GJK: a convex hull's by hill climbing (on link hulls), and which shapes GJK
//! meets as polytopes.
//!
//! parry's `ConvexPolyhedron` finds a support point by scanning every vertex; GJK asks for one
//! per iteration, so on a 150-vertex link hull the scan is most of a distance query. Climbing
//! the hull's vertex graph visits a few neighbourhoods instead.

use std::cell::Cell;

use parry3d_f64::math::Vector;
use parry3d_f64::shape::{ConvexPolyhedron, Shape, ShapeType, SupportMap};

/// A convex polyhedron's support points by hill climbing on its edge graph (GJK meets it
/// through [`Hinted`]): from the best of a few fixed starting vertices, or from the last
/// answer, move to a neighbour with a larger dot product with the
/// direction until none has one. On a convex polytope a vertex that no edge-neighbour improves
/// maximises the linear function over the whole polytope (the simplex method's argument), so
/// the result is the support point exactly; extra edges (chords of merged coplanar faces) only
/// add neighbours and keep that true.
#[derive(Debug, Clone)]
pub(crate) struct ClimbingHull {
    points: Vec<Vector>,
    /// Neighbours of vertex `i`: `neighbours[offsets[i]..offsets[i + 1]]`.
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
    /// The extreme vertices along the 14 directions ±x, ±y, ±z and (±1, ±1, ±1).
    starts: Vec<u32>,
}

/// Below this many vertices a scan is as cheap as a climb.
const MIN_VERTICES: usize = 24;

impl ClimbingHull {
    /// `None` for a small hull (a scan is as fast) or one whose edge graph leaves a vertex
    /// with fewer than 3 neighbours (not a polytope's skeleton: climbing could stop short).
    pub fn new(hull: &ConvexPolyhedron) -> Option<Self> {
        let points = hull.points().to_vec();
        let n = points.len();
        if n < MIN_VERTICES {
            return None;
        }
        let mut adjacent: Vec<Vec<u32>> = vec![Vec::new(); n];
        for edge in hull.edges() {
            let [a, b] = edge.vertices;
            if a != b && (a as usize) < n && (b as usize) < n {
                adjacent[a as usize].push(b);
                adjacent[b as usize].push(a);
            }
        }
        let mut offsets = Vec::with_capacity(n + 1);
        let mut neighbours = Vec::new();
        offsets.push(0);
        for list in &mut adjacent {
            list.sort_unstable();
            list.dedup();
            if list.len() < 3 {
                return None;
            }
            neighbours.extend_from_slice(list);
            offsets.push(u32::try_from(neighbours.len()).ok()?);
        }
        let mut directions = Vec::new();
        for axis in [Vector::X, Vector::Y, Vector::Z] {
            directions.extend([axis, -axis]);
        }
        for i in 0..8 {
            let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
            directions.push(Vector::new(s(1), s(2), s(4)));
        }
        let scan =
            |dir: Vector| (0..n).max_by(|&i, &j| points[i].dot(dir).total_cmp(&points[j].dot(dir))).unwrap_or(0) as u32;
        let mut starts: Vec<u32> = directions.into_iter().map(scan).collect();
        starts.sort_unstable();
        starts.dedup();
        Some(Self { points, offsets, neighbours, starts })
    }

    /// Index of the support vertex along `dir`, climbing from the best fixed start.
    pub fn support_index(&self, dir: Vector) -> usize {
        let dot = |i: u32| self.points[i as usize].dot(dir);
        let (mut best, mut best_dot) = (self.starts[0], dot(self.starts[0]));
        for &s in &self.starts[1..] {
            let d = dot(s);
            if d > best_dot {
                (best, best_dot) = (s, d);
            }
        }
        self.climb(best, dir) as usize
    }

    /// Index of the support vertex along `dir`, climbing from vertex `from` (any vertex: a
    /// climb ends on the support point wherever it starts, and near it after a few edges when
    /// the direction has changed little since `from` was the answer).
    pub fn climb(&self, from: u32, dir: Vector) -> u32 {
        let dot = |i: u32| self.points[i as usize].dot(dir);
        let (mut best, mut best_dot) = (from, dot(from));
        loop {
            let (from, to) = (self.offsets[best as usize] as usize, self.offsets[best as usize + 1] as usize);
            let mut improved = false;
            for &m in &self.neighbours[from..to] {
                let d = dot(m);
                if d > best_dot {
                    (best, best_dot, improved) = (m, d, true);
                }
            }
            if !improved {
                return best;
            }
        }
    }

    /// Its number of vertices.
    pub fn len(&self) -> usize {
        self.points.len()
    }
}

/// No vertex yet: a climb starts from the hull's best fixed start.
pub(crate) const COLD: u32 = u32::MAX;

/// A hull's support map that climbs from where its last climb ended: GJK's and EPA's
/// successive directions are close, and so, warm-started, are a pair's queries from one
/// evaluation to the next.
pub(crate) struct Hinted<'a> {
    hull: &'a ClimbingHull,
    /// The vertex the last climb ended on.
    pub at: Cell<u32>,
}

impl<'a> Hinted<'a> {
    /// Climbs `hull` from vertex `from`, or first from its best fixed start when `from` is
    /// not one of its vertices (a cold start: [`COLD`]).
    pub fn new(hull: &'a ClimbingHull, from: u32) -> Self {
        Self { hull, at: Cell::new(from) }
    }
}

impl SupportMap for Hinted<'_> {
    fn local_support_point(&self, dir: Vector) -> Vector {
        let at = self.at.get();
        let i = if (at as usize) < self.hull.len() {
            self.hull.climb(at, dir)
        } else {
            self.hull.support_index(dir) as u32
        };
        self.at.set(i);
        self.hull.points[i as usize]
    }
}

/// Whether GJK meets `shape` as a polytope (its support points are vertices): a box, a hull,
/// a segment or a triangle. (A ball's centre and a part's capsule axis are polytopes too; the
/// callers say so.)
pub(crate) fn polytope(shape: &dyn Shape) -> bool {
    matches!(
        shape.shape_type(),
        ShapeType::Cuboid | ShapeType::ConvexPolyhedron | ShapeType::Segment | ShapeType::Triangle
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn climbing_finds_the_scanned_support_point() {
        // A dense convex cloud: points on an ellipsoid, so that every point is a hull vertex.
        let mut points = Vec::new();
        for i in 0..20 {
            for j in 0..12 {
                let (u, v) = (i as f64 * 0.314, 0.1 + j as f64 * 0.25);
                points.push(Vector::new(0.1 * v.sin() * u.cos(), 0.05 * v.sin() * u.sin(), 0.2 * v.cos()));
            }
        }
        let hull = ConvexPolyhedron::from_convex_hull(&points).unwrap();
        let climber = ClimbingHull::new(&hull).expect("a large hull climbs");
        // Cold (from the best fixed start) and warm (from the last answer, as GJK asks).
        let warm = Hinted::new(&climber, COLD);
        let mut seed = 1u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..2000 {
            let dir = Vector::new(next(), next(), next());
            let scanned = hull.points().iter().map(|p| p.dot(dir)).fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(climber.points[climber.support_index(dir)].dot(dir), scanned, "{dir:?}");
            assert_eq!(warm.local_support_point(dir).dot(dir), scanned, "warm: {dir:?}");
        }
    }

    #[test]
    fn climbing_finds_the_scanned_support_point_on_the_panda_hulls() {
        for name in ["link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7", "hand"] {
            let path = format!("{}/tests/fixtures/panda/{name}.stl", env!("CARGO_MANIFEST_DIR"));
            let hull = crate::mesh_hull(path.as_ref(), &nalgebra::Vector3::repeat(1.0)).unwrap().hull;
            let climber = ClimbingHull::new(&hull).expect("Panda hulls have 100+ vertices");
            let warm = Hinted::new(&climber, COLD);
            for k in 0..3000 {
                let (a, b) = (k as f64 * 0.618_034, k as f64 * 0.137_5);
                let dir = Vector::new(a.sin() * b.cos(), a.sin() * b.sin(), a.cos());
                let scanned = hull.points().iter().map(|p| p.dot(dir)).fold(f64::NEG_INFINITY, f64::max);
                assert_eq!(climber.points[climber.support_index(dir)].dot(dir), scanned, "{name}: {dir:?}");
                assert_eq!(warm.local_support_point(dir).dot(dir), scanned, "{name}, warm: {dir:?}");
            }
        }
    }
}
