//! Typed errors of building collision shapes.

use std::path::PathBuf;

/// Why a link's collision shapes could not be built. Every variant names the link, and the
/// mesh file when there is one, so the message reaches the user intact.
///
/// These errors exist only when collision shapes are asked for
/// ([`CollisionModel::from_robot`](crate::CollisionModel::from_robot)): loading a robot for its
/// kinematics never opens a mesh file.
#[derive(Debug, thiserror::Error)]
pub enum CollideError {
    /// The URDF names a mesh that was not found on this machine (see
    /// [`pmp_urdf::resolve_resource`] for where `package://` and relative names are looked up).
    #[error("link `{link}`: mesh `{filename}` not found{}", where_looked(filename))]
    MeshNotFound {
        /// The link whose `<collision>` names the mesh.
        link: String,
        /// The file name as written in the URDF.
        filename: String,
    },
    /// The mesh file exists but could not be read or parsed.
    #[error("link `{link}`: cannot read mesh `{}`: {reason}", path.display())]
    MeshUnreadable {
        /// The link whose `<collision>` names the mesh.
        link: String,
        /// The file that was opened.
        path: PathBuf,
        /// The reader's message.
        reason: String,
    },
    /// The mesh has no volume: no vertices, or all of them on one plane (after `scale`).
    #[error("link `{link}`: mesh `{}` ({vertices} distinct vertices) has no convex hull with volume: {reason}", path.display())]
    DegenerateHull {
        /// The link whose `<collision>` names the mesh.
        link: String,
        /// The mesh file.
        path: PathBuf,
        /// Distinct vertices after `scale`.
        vertices: usize,
        /// What is degenerate.
        reason: String,
    },
    /// A primitive with a zero or non-finite size, or a mesh with a zero or non-finite `scale`.
    #[error("link `{link}`: degenerate {kind}: {reason}")]
    DegenerateShape {
        /// The link that carries the shape.
        link: String,
        /// `box`, `cylinder`, `capsule`, `sphere` or `mesh`.
        kind: &'static str,
        /// Which size is degenerate.
        reason: String,
    },
    /// A foot named for the ground contacts ([`ground_contacts`](crate::ground_contacts)) that
    /// is not a link of the chain, or has no collision shapes.
    #[error("foot `{link}`: {reason}")]
    BadFoot {
        /// The name given.
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// An obstacle that cannot be built: a size, pose or motion that is not finite, a name
    /// used twice.
    #[error("obstacle `{name}`: {reason}")]
    BadObstacle {
        /// The obstacle's name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A collision field that cannot be set up: a link name it does not know, a reference
    /// posture that does not fit the body, a barrier that is not finite and positive.
    #[error("{field}: {reason}")]
    BadField {
        /// The field (`obstacles`, `self_collision`, `body_collision`) or the barrier.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// An obstacle's mesh file could not be made into a convex hull.
    #[error("obstacle `{name}`: {source}")]
    ObstacleMesh {
        /// The obstacle's name.
        name: String,
        /// Why.
        source: MeshError,
    },
}

/// Why a mesh file gave no convex hull ([`mesh_hull`](crate::mesh_hull),
/// [`load_mesh_vertices`](crate::load_mesh_vertices)); [`CollisionModel`](crate::CollisionModel)
/// reports it as a [`CollideError`] naming the link.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeshError {
    /// The file could not be read or parsed (or holds a non-finite coordinate).
    #[error("cannot read mesh `{}`: {reason}", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// The reader's message.
        reason: String,
    },
    /// No vertices, or all of them on one plane or line.
    #[error("mesh `{}` ({vertices} distinct vertices) has no convex hull with volume: {reason}", path.display())]
    Degenerate {
        /// The file.
        path: PathBuf,
        /// Distinct vertices after scaling.
        vertices: usize,
        /// What is degenerate.
        reason: String,
    },
}

impl MeshError {
    /// The same error, naming the link whose collision uses the mesh.
    pub fn for_link(self, link: &str) -> CollideError {
        let link = link.to_owned();
        match self {
            MeshError::Unreadable { path, reason } => CollideError::MeshUnreadable { link, path, reason },
            MeshError::Degenerate { path, vertices, reason } => {
                CollideError::DegenerateHull { link, path, vertices, reason }
            }
        }
    }
}

/// Where a mesh name was looked up ([`pmp_urdf::resolve_resource`]), for the message: a URDF
/// copied out of its package loses its meshes, and nothing else says where they were sought.
fn where_looked(filename: &str) -> &'static str {
    if filename.starts_with("package://") {
        " (a `package://PKG/…` path is looked up in each folder of ROS_PACKAGE_PATH, then in the \
         URDF's folder and every folder above it: keep the URDF inside its package's tree, or set \
         ROS_PACKAGE_PATH to the folder that holds PKG)"
    } else if filename.starts_with("http://") || filename.starts_with("https://") {
        " (meshes are not downloaded: save it and name the file)"
    } else {
        " (a relative path is taken from the URDF's folder)"
    }
}
