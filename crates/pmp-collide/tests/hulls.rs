//! Convex hulls of meshes: they contain every vertex, their point distances agree with a brute
//! force over their faces, and the three file formats load.
//!
//! Tolerances. A hull's vertices are mesh vertices, unchanged, so only two round-offs stand
//! between a vertex and "inside":
//! * parry's quickhull calls a point visible from a facet only when it is more than 100 ε above
//!   it in coordinates normalised by the bounding-box diagonal D (and then by the largest
//!   covariance eigenvalue, ≤ 1/4): a vertex left out may stick out by ≲ 100 ε D / 4 ≈ 6·10⁻¹⁵ D;
//! * a plane through three vertices, evaluated at a fourth, carries a round-off of a few ε D.
//!
//! The facets the tests check against are found by brute force, not by parry (see [`facets`]).
//!
//! So 10⁻¹³ D (≈ 10⁻¹⁴ m for a 10 cm link) bounds both with a 15× margin; an actually missing
//! vertex sticks out by the mesh's feature size (≥ 10⁻⁴ m here).

mod common;

use common::{Draw, PANDA_MESHES, Rng, diagonal, fixture, point_triangle_distance};
use nalgebra::{Point3, Vector3};
use pmp_collide::convert::{point_from_parry, point_to_parry};
use pmp_collide::parry3d_f64::query::PointQuery;
use pmp_collide::parry3d_f64::shape::{ConvexPolyhedron, Shape};
use pmp_collide::{MeshHull, load_mesh_vertices, mesh_hull};

const CONTAINMENT: f64 = 1e-13;

/// parry's GJK on example-robot-data's finely tessellated hulls (only in the env-gated test):
/// its simplex refuses a triangle whose |ab × ac|² is below 10 ε in absolute units (m⁴), so on
/// hulls with sub-millimetre facets it stops early. Worst seen: 1.2·10⁻³ D, a vertex reported
/// 40 µm outside a 3 cm finger phalanx (points 1 cm off such hulls: 1·10⁻³ D). The facet
/// check above it stays at [`CONTAINMENT`].
const GJK_ON_BOUNDARY: f64 = 2e-3;

/// The hull's facets, found without parry: every triangle of hull vertices whose plane has
/// all hull vertices on one side (within 10⁻¹³ D), oriented outward. A face with more than
/// three vertices yields every triangle of its vertices; their union is the face, so distances
/// to the triangles are distances to the faces. O(n³) with an early exit: fine for the few
/// hundred vertices of a collision hull.
fn facets(hull: &ConvexPolyhedron) -> Vec<[Point3<f64>; 3]> {
    let v: Vec<Point3<f64>> = hull.points().iter().map(|p| point_from_parry(*p)).collect();
    let tol = CONTAINMENT * diagonal(&v);
    let mut facets = Vec::new();
    for i in 0..v.len() {
        for j in i + 1..v.len() {
            for k in j + 1..v.len() {
                let n = (v[j] - v[i]).cross(&(v[k] - v[i]));
                let Some(n) = n.try_normalize(1e-300) else { continue };
                let side = |sign: f64| v.iter().all(|p| sign * (p - v[i]).dot(&n) <= tol);
                if side(1.0) {
                    facets.push([v[i], v[j], v[k]]);
                } else if side(-1.0) {
                    facets.push([v[i], v[k], v[j]]);
                }
            }
        }
    }
    facets
}

/// Largest signed distance of `p` above the facets' planes (≤ 0 inside).
fn plane_excess(facets: &[[Point3<f64>; 3]], p: &Point3<f64>) -> f64 {
    facets.iter().map(|[a, b, c]| (p - a).dot(&(b - a).cross(&(c - a)).normalize())).fold(f64::NEG_INFINITY, f64::max)
}

/// The worst height of `vertices` above the planes of the hull's triangles, after checking
/// that those triangles bound the hull: (1) each triangle's plane has every hull vertex on its
/// inner side (it supports the hull), and (2) each directed edge appears once, reversed once
/// (a closed oriented surface). A closed surface of supporting triangles is the hull's
/// boundary, so a vertex below every triangle plane is inside the hull.
fn excess_over_triangles(hull: &MeshHull, vertices: &[Point3<f64>]) -> f64 {
    let points: Vec<Point3<f64>> = hull.hull.points().iter().map(|v| point_from_parry(*v)).collect();
    let tol = CONTAINMENT * diagonal(&points);
    let planes: Vec<_> = hull
        .triangles
        .iter()
        .map(|t| t.map(|i| points[i as usize]))
        .map(|[a, b, c]| (a, (b - a).cross(&(c - a)).normalize()))
        .collect();
    let excess = |v: &Point3<f64>| planes.iter().map(|(a, n)| (v - a).dot(n)).fold(f64::NEG_INFINITY, f64::max);
    assert!(points.iter().all(|p| excess(p) <= tol), "a triangle does not support the hull");
    let mut edges = std::collections::HashMap::new();
    for t in &hull.triangles {
        for k in 0..3 {
            *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
        }
    }
    assert!(edges.iter().all(|(&(a, b), &n)| n == 1 && edges.get(&(b, a)) == Some(&1)), "the triangles are not closed");
    vertices.iter().map(excess).fold(f64::NEG_INFINITY, f64::max)
}

/// Worst outward excess of `vertices` over `hull`: by parry's solid point query (GJK), and by
/// the hull's verified triangles.
fn worst_excess(hull: &MeshHull, vertices: &[Point3<f64>]) -> (f64, f64) {
    let gjk = vertices.iter().map(|v| hull.hull.distance_to_local_point(point_to_parry(v), true)).fold(0.0, f64::max);
    (gjk, excess_over_triangles(hull, vertices))
}

fn check_contains_all(name: &str, hull: &MeshHull, vertices: &[Point3<f64>]) {
    let d = diagonal(vertices);
    let (gjk, planes) = worst_excess(hull, vertices);
    println!(
        "{name}: {} vertices in the file, {} distinct, hull {} vertices / {} faces; worst excess: GJK {:.1e} D, planes {:.1e} D",
        vertices.len(),
        hull.info.vertices,
        hull.info.hull_vertices,
        hull.info.hull_faces,
        gjk / d,
        planes / d
    );
    assert!(gjk <= CONTAINMENT * d, "{name}: a vertex is {gjk:e} m outside the hull (GJK)");
    assert!(planes <= CONTAINMENT * d, "{name}: a vertex is {planes:e} m above a hull facet");
    // The brute-force facets (no parry) agree for hulls small enough.
    if hull.hull.points().len() <= 300 {
        let facets = facets(&hull.hull);
        let brute = vertices.iter().map(|v| plane_excess(&facets, v)).fold(f64::NEG_INFINITY, f64::max);
        assert!(brute <= CONTAINMENT * d, "{name}: a vertex is {brute:e} m above a brute-force facet");
    }
    // The hull's vertices are mesh vertices, bit for bit.
    for v in hull.hull.points() {
        assert!(vertices.contains(&point_from_parry(*v)), "{name}: hull vertex {v:?} is not a mesh vertex");
    }
}

#[test]
fn every_panda_hull_contains_every_vertex_of_its_mesh() {
    for name in PANDA_MESHES {
        let path = fixture(&format!("panda/{name}.stl"));
        let vertices = load_mesh_vertices(&path).unwrap().vertices;
        let hull = mesh_hull(&path, &Vector3::repeat(1.0)).unwrap();
        check_contains_all(name, &hull, &vertices);
    }
}

/// Also a thin plate: 0.25 mm thick across 0.25 m, below parry's flatness threshold unless the
/// points are whitened first (parry alone returns a 25-vertex polygon 0.1 mm off).
#[test]
fn scale_is_applied_to_each_axis_before_the_hull() {
    let path = fixture("panda/link3.stl");
    let scale = Vector3::new(2.0, -0.5, 1e-3);
    let vertices: Vec<Point3<f64>> = load_mesh_vertices(&path)
        .unwrap()
        .vertices
        .iter()
        .map(|v| Point3::from(v.coords.component_mul(&scale)))
        .collect();
    let hull = mesh_hull(&path, &scale).unwrap();
    check_contains_all("link3 scaled (2, −0.5, 0.001)", &hull, &vertices);
}

/// The exact distance from a point outside a convex polyhedron is the least distance to one of
/// its triangular facets; parry gets it by GJK on the vertices. GJK stops when its lower and
/// upper bounds agree to √(10 ε) ≈ 5·10⁻⁸ of the distance, hence the relative tolerance; it
/// can never exceed the distance to the nearest vertex.
#[test]
fn point_distance_to_a_hull_matches_the_brute_force_over_its_facets() {
    let mut rng = Rng::new(7);
    let mut checked = 0;
    for name in ["link1", "link4", "hand", "finger"] {
        let hull = mesh_hull(&fixture(&format!("panda/{name}.stl")), &Vector3::repeat(1.0)).unwrap().hull;
        let facets = facets(&hull);
        let vertices: Vec<Point3<f64>> = hull.points().iter().map(|v| point_from_parry(*v)).collect();
        let d = diagonal(&vertices);
        for _ in 0..2000 {
            let p = rng.point(d);
            let parry = hull.distance_to_local_point(point_to_parry(&p), true);
            if plane_excess(&facets, &p) <= 0.0 {
                assert_eq!(parry, 0.0, "{name}: inside point {p:?}");
                continue;
            }
            let brute = facets.iter().map(|t| point_triangle_distance(&p, t)).fold(f64::INFINITY, f64::min);
            let nearest_vertex = vertices.iter().map(|v| (p - v).norm()).fold(f64::INFINITY, f64::min);
            assert!((parry - brute).abs() <= 1e-7 * brute + 1e-12, "{name}: {p:?}: parry {parry}, facets {brute}");
            assert!(parry <= nearest_vertex + 1e-12, "{name}: {p:?}: parry {parry} > nearest vertex {nearest_vertex}");
            checked += 1;
        }
    }
    assert!(checked > 4000, "{checked} outside points");
}

/// Inside, the distance to the surface of a convex polyhedron is the least distance to a facet
/// plane (the ball of that radius fits in every half-space and touches the nearest plane on
/// the polyhedron). parry finds it by EPA; same relative tolerance as GJK.
#[test]
fn depth_inside_a_hull_matches_the_nearest_facet_plane() {
    let mut rng = Rng::new(11);
    let hull = mesh_hull(&fixture("panda/link2.stl"), &Vector3::repeat(1.0)).unwrap().hull;
    let facets = facets(&hull);
    let vertices: Vec<Point3<f64>> = hull.points().iter().map(|v| point_from_parry(*v)).collect();
    let mut checked = 0;
    for _ in 0..3000 {
        let p = rng.point(0.5 * diagonal(&vertices));
        let depth = -plane_excess(&facets, &p);
        if depth <= 1e-6 {
            continue;
        }
        let proj = hull.project_local_point(point_to_parry(&p), false);
        assert!(proj.is_inside, "{p:?} is {depth} m deep");
        let parry = (point_from_parry(proj.point) - p).norm();
        assert!((parry - depth).abs() <= 1e-7 * depth + 1e-12, "{p:?}: parry {parry}, planes {depth}");
        checked += 1;
    }
    assert!(checked > 100, "{checked} inside points");
}

#[test]
fn ascii_stl_tetrahedron() {
    let hull = mesh_hull(&fixture("tetra_ascii.stl"), &Vector3::repeat(1.0)).unwrap();
    assert_eq!((hull.info.meshes, hull.info.vertices, hull.info.hull_vertices, hull.info.hull_faces), (1, 4, 4, 4));
    // Corners at 0.1, 0.2, 0.3 m on the axes, read as f32: volume abc/6 to f32 precision.
    let volume = hull.hull.mass_properties(1.0).mass();
    assert!((volume - 0.1 * 0.2 * 0.3 / 6.0).abs() < 1e-7 * volume, "{volume}");
}

#[test]
fn obj_cube_leaves_its_interior_vertex_out() {
    let hull = mesh_hull(&fixture("cube.obj"), &Vector3::repeat(1.0)).unwrap();
    assert_eq!((hull.info.vertices, hull.info.hull_vertices, hull.info.hull_faces), (9, 8, 6));
    let volume = hull.hull.mass_properties(1.0).mass();
    assert!((volume - 0.008).abs() < 1e-7 * volume, "{volume}");
    let vertices = load_mesh_vertices(&fixture("cube.obj")).unwrap().vertices;
    check_contains_all("cube.obj", &hull, &vertices);
}

/// The COLLADA box is 20 × 10 × 40 cm, turned 90° about x and moved 10 cm up by its node, in a
/// file whose unit is the centimetre: x ∈ ±0.1, y ∈ ±0.2, z ∈ [0.05, 0.15] m, as assimp reads
/// it too (checked once by `assimp export`).
#[test]
fn collada_box_in_centimetres_with_a_node_transform() {
    let path = fixture("box_cm.dae");
    let hull = mesh_hull(&path, &Vector3::repeat(1.0)).unwrap();
    assert_eq!((hull.info.vertices, hull.info.hull_vertices, hull.info.hull_faces), (8, 8, 6));
    let aabb = hull.hull.compute_local_aabb();
    let (lo, hi) = (point_from_parry(aabb.mins), point_from_parry(aabb.maxs));
    // f32 coordinates times an f32 transform: a few 10⁻⁸ m.
    assert!((lo - Point3::new(-0.1, -0.2, 0.05)).amax() < 1e-7, "{lo}");
    assert!((hi - Point3::new(0.1, 0.2, 0.15)).amax() < 1e-7, "{hi}");
    let vertices = load_mesh_vertices(&path).unwrap().vertices;
    check_contains_all("box_cm.dae", &hull, &vertices);
}

/// With `PMP_ERD_ROBOTS` set to example-robot-data's `robots` folder: every Panda collision
/// mesh of the tree, then every mesh `<collision>` of every URDF pmp-urdf loads, has a hull
/// containing all its vertices. Skipped (and passing) otherwise.
#[test]
fn example_robot_data_hulls_contain_their_vertices() {
    let Some(root) = std::env::var_os("PMP_ERD_ROBOTS") else {
        println!("skipped: PMP_ERD_ROBOTS not set");
        return;
    };
    let root = std::path::PathBuf::from(root);
    let panda = root.join("panda_description/meshes/collision");
    let mut panda_meshes = 0;
    for entry in std::fs::read_dir(&panda).unwrap_or_else(|e| panic!("{}: {e}", panda.display())) {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "stl") {
            let vertices = load_mesh_vertices(&path).unwrap().vertices;
            check_contains_all(
                &path.display().to_string(),
                &mesh_hull(&path, &Vector3::repeat(1.0)).unwrap(),
                &vertices,
            );
            panda_meshes += 1;
        }
    }
    assert!(panda_meshes >= 10, "{panda_meshes} Panda collision meshes in {}", panda.display());

    let mut urdfs = Vec::new();
    for dir in std::fs::read_dir(&root).unwrap() {
        let urdf_dir = dir.unwrap().path().join("urdf");
        if let Ok(files) = std::fs::read_dir(&urdf_dir) {
            urdfs.extend(files.map(|f| f.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "urdf")));
        }
    }
    urdfs.sort();
    let (mut loaded, mut built, mut meshes, mut seen) = (0, 0, 0, std::collections::HashSet::new());
    let mut worst_gjk: f64 = 0.0;
    for urdf in &urdfs {
        let Ok(robot) = pmp_urdf::Robot::from_file(urdf) else { continue };
        loaded += 1;
        let model = match pmp_collide::CollisionModel::from_robot(&robot) {
            Ok(model) => model,
            Err(e) => {
                println!("{}: {e}", urdf.display());
                continue;
            }
        };
        built += 1;
        for shape in model.shapes() {
            let pmp_urdf::Geometry::Mesh { resolved: Some(path), scale, .. } = shape.geometry() else { continue };
            if !seen.insert((path.clone(), scale.map(f64::to_bits))) {
                continue;
            }
            let hull = mesh_hull(path, scale).unwrap();
            assert_eq!(hull.hull.points(), shape.shape().as_convex_polyhedron().unwrap().points());
            let vertices: Vec<Point3<f64>> = load_mesh_vertices(path)
                .unwrap()
                .vertices
                .iter()
                .map(|v| Point3::from(v.coords.component_mul(scale)))
                .collect();
            let d = diagonal(&vertices);
            let (gjk, planes) = worst_excess(&hull, &vertices);
            assert!(planes <= CONTAINMENT * d, "{}: a vertex is {planes:e} m above a facet", path.display());
            worst_gjk = worst_gjk.max(gjk / d);
            assert!(gjk <= GJK_ON_BOUNDARY * d, "{}: GJK puts a vertex {gjk:e} m outside", path.display());
            meshes += 1;
        }
    }
    println!(
        "example-robot-data: {panda_meshes} Panda meshes; {} URDFs, {loaded} loaded, {built} collision models, {meshes} distinct collision meshes checked; worst GJK excess {worst_gjk:.1e} D",
        urdfs.len()
    );
}
