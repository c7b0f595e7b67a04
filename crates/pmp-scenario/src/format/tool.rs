//! `[[tools]]`: frames attached to a body's links (the paper's "tool space").

use serde::Deserialize;

/// `[[tools]]`: a tool held by a body, a frame rigidly attached to one of its links (a stick in
/// the hand, a pen's tip), which tasks name `frame = "tool:NAME"`. With a `shape`, the tool's
/// shape joins the body's collision shapes (an `obstacles` task keeps it clear; its link name
/// there is `tool:NAME`). Or the tool is another URDF (`urdf`, rigid: fixed joints only) whose
/// root is mounted at `translation`/`axis`/`angle_deg` on the link: its `tip` link is the frame,
/// its collision shapes join the body's, its masses the body's centre of mass and dynamics.
///
/// **Taken up and let go.** `from` and `until` (s) say when the body holds the tool; its shape
/// counts for the collision fields only then. A **hand-over** is one tool name on two bodies,
/// the giver's `until` equal to the taker's `from`: each body has its own copy of the tool's
/// frame (where its hand grips it), and tasks on both copies bring them together by that
/// instant; the report gives how far apart they were then. A tool with a `urdf` is rigid
/// mass as well as shape, and its mass cannot change bodies: it is held throughout.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToolSpec {
    /// The tool's name (unique per body): its frame is `tool:NAME`.
    pub name: String,
    /// The body that holds it.
    pub body: String,
    /// The link it is attached to.
    pub link: String,
    /// A URDF of the tool (a path from the scenario's folder): its root link is mounted where
    /// `translation`, `axis` and `angle_deg` say.
    pub urdf: Option<String>,
    /// The tool URDF's link that is the tool's frame (default its root).
    pub tip: Option<String>,
    /// The tool's tip (its URDF's root) in the link's frame (m), default the link's origin.
    pub translation: Option<[f64; 3]>,
    /// Its orientation in the link's frame: an axis (any length)…
    pub axis: Option<[f64; 3]>,
    /// …and an angle (deg).
    pub angle_deg: Option<f64>,
    /// Its shape: `capsule`, `cylinder` (`radius`, `length`), `box` (`size`) or `sphere`
    /// (`radius`), in the tool's frame. A capsule or cylinder runs back from the tip along the
    /// tool's −z, a box and a sphere are centred on the tip, unless `shape_translation` says
    /// where their centre is.
    pub shape: Option<ToolShapeSpec>,
    /// capsule, cylinder, sphere: radius (m).
    pub radius: Option<f64>,
    /// capsule, cylinder: length along the tool's z (m; a capsule's caps excluded).
    pub length: Option<f64>,
    /// box: full side lengths (m).
    pub size: Option<[f64; 3]>,
    /// The shape's centre in the tool's frame (m).
    pub shape_translation: Option<[f64; 3]>,
    /// When the body takes the tool up (s; default: holds it from the start).
    pub from: Option<f64>,
    /// When it lets the tool go (s; default: never).
    pub until: Option<f64>,
}

/// The shapes a tool may take.
#[derive(Debug, Deserialize, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ToolShapeSpec {
    /// A capsule along the tool's z.
    Capsule,
    /// A cylinder along the tool's z.
    Cylinder,
    /// A box.
    Box,
    /// A ball.
    Sphere,
}
