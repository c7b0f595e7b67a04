//! A strict pass over the raw XML before urdf-rs sees it.
//!
//! urdf-rs parses vectors leniently (`xyz="1 oops 2 3"` becomes `[1, 2, 3]`), accepts `nan`, and
//! cannot tell an absent `<limit>` from `lower="0" upper="0"`. This pass rejects every numeric
//! attribute of the kinematics and the collision geometry that is not exactly the right count of
//! finite numbers, checks the `version` attribute as urdfdom does, detects unexpanded xacro, and
//! records which joints carry a `<limit>` element and on which line each joint stands.
//!
//! `<visual>` and `<material>` elements are cut out of the text handed to urdf-rs: pmp does not
//! use them, and a defect in them (a `<texture/>` without `filename`, a garbled colour) must
//! never stop a load. Their defects become [`Warning`]s. The cut keeps every newline, so the
//! line numbers of the text urdf-rs sees are the file's.
//!
//! Three more things are cut, each with a [`Warning`], so that a file loads as urdfdom loads it:
//! * a repeated element that urdfdom reads once (`FirstChildElement`: a joint's second `<axis>`,
//!   `<origin>`, `<limit>`…, a link's second `<inertial>`, a second shape in a `<geometry>`):
//!   urdfdom reads the first and never looks at the others, which urdf-rs refuses;
//! * a collision `<mesh scale>` that is not three finite numbers: a mesh is only read when
//!   collision shapes are built, so its defect is kept for then ([`Scan::bad_mesh_scales`]) and
//!   does not stop the kinematics;
//! * `quat_xyzw` of an `<origin>` before URDF 1.1, which urdfdom and urdf-rs ignore (it is not
//!   checked either).

use std::collections::HashMap;

use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};

use crate::{UrdfError, Warning};

/// What the pass learned besides "the numbers are sound".
#[derive(Debug, Default)]
pub(crate) struct Scan {
    /// Lines of each joint's `<limit>` and `<mimic>` (a joint has a `<limit>` when its line is
    /// not 0), for urdf-rs's missing-limit ambiguity and for warnings raised later.
    pub joint_lines: HashMap<String, JointLines>,
    /// `(major, minor)` of the `version` attribute, (1, 0) when it is absent (as in urdfdom).
    pub version: (u32, u32),
    /// Defects of the dropped visual data.
    pub warnings: Vec<Warning>,
    /// `(link, index of the link's <collision>)` of each collision mesh whose `scale` cannot be
    /// read: its attribute is cut (urdf-rs reads no scale), and building its shape must fail.
    pub bad_mesh_scales: Vec<(String, usize)>,
    /// Byte ranges cut before urdf-rs reads the text: `<visual>` and `<material>` elements,
    /// repeated elements, unreadable mesh scales.
    cuts: Vec<(usize, usize)>,
}

impl Scan {
    /// The text without its visual data, newlines kept (see the module documentation).
    pub fn kinematic_text<'t>(&self, text: &'t str) -> std::borrow::Cow<'t, str> {
        if self.cuts.is_empty() {
            return text.into();
        }
        let mut bytes = text.as_bytes().to_vec();
        for &(start, end) in &self.cuts {
            for b in &mut bytes[start..end] {
                if *b != b'\n' {
                    *b = b' ';
                }
            }
        }
        // Whole elements are replaced, each byte of a multi-byte character by one space.
        String::from_utf8(bytes).expect("cutting whole elements keeps UTF-8").into()
    }
}

/// Where a joint's elements stand (1-based lines, 0 for an absent element).
#[derive(Debug, Default, Clone, Copy)]
pub(crate) struct JointLines {
    pub limit: usize,
    pub mimic: usize,
}

impl Scan {
    /// Whether joint `name` has a `<limit>` element.
    pub fn has_limit(&self, name: &str) -> bool {
        self.joint_lines.get(name).is_some_and(|l| l.limit > 0)
    }
}

/// URDF versions pmp reads: urdfdom's 1.0, and 1.1 / 1.2 (quaternion origins, joints without
/// bounds) as urdf-rs reads them.
const SUPPORTED_VERSIONS: [(u32, u32); 3] = [(1, 0), (1, 1), (1, 2)];

/// urdfdom's rules for `version`: exactly `major.minor`, both non-negative decimal integers.
fn parse_version(value: &str) -> Result<(u32, u32), &'static str> {
    let parts: Vec<&str> = value.split('.').collect();
    let [major, minor] = parts[..] else { return Err("it must have the form `major.minor`") };
    let number = |part: &str| {
        if part.is_empty() {
            Err("one of its fields is blank")
        } else if part.starts_with('-') {
            Err("its numbers must be positive")
        } else if !part.bytes().all(|b| b.is_ascii_digit()) {
            Err("its fields must be decimal integers")
        } else {
            part.parse::<u32>().map_err(|_| "a field is too large")
        }
    };
    if minor.is_empty() && !major.is_empty() {
        return Err("it must have the form `major.minor`");
    }
    Ok((number(major)?, number(minor)?))
}

/// How many numbers a URDF attribute holds, `None` for a non-numeric attribute.
fn arity(element: &str, attribute: &str) -> Option<usize> {
    match (element, attribute) {
        ("origin", "xyz" | "rpy") | ("axis", "xyz") | ("box", "size") | ("mesh", "scale") => Some(3),
        ("origin", "quat_xyzw") | ("color", "rgba") => Some(4),
        ("limit" | "inertia" | "dynamics" | "safety_controller" | "calibration", _)
        | ("mimic", "multiplier" | "offset")
        | ("cylinder" | "capsule", "radius" | "length")
        | ("sphere", "radius")
        | ("mass", "value") => Some(1),
        _ => None,
    }
}

/// The largest magnitude a numeric attribute may have, where one is set, and its unit. Lengths
/// within a kilometre (pmp-collide's `MAX_SHAPE_SIZE`): beyond, f64 kinematics lose the
/// millimetre and parry's absolute tolerances their meaning; a joint 10⁹ m from its parent made
/// `pmp reach` crawl for minutes. Masses within 10⁶ kg and inertias within 10⁶ kg·m² (a loaded
/// truck): an inertia of 10¹⁹ asked rate limits for a stretch of 10⁸. urdfdom reads any finite
/// number; no robot description comes near these.
fn magnitude_bound(element: &str, attribute: &str) -> Option<(f64, &'static str)> {
    match (element, attribute) {
        ("origin", "xyz") | ("box", "size") | ("cylinder" | "capsule", "radius" | "length") | ("sphere", "radius") => {
            Some((1e3, "m"))
        }
        ("mass", "value") => Some((1e6, "kg")),
        ("inertia", _) => Some((1e6, "kg·m²")),
        _ => None,
    }
}

/// The numeric attributes of element `name` that are not the right count of finite numbers
/// within their bound: (attribute, value, what it must be).
fn bad_numbers<'a>(
    name: &'a str,
    attributes: &'a [(String, String)],
) -> impl Iterator<Item = (&'a str, &'a str, String)> {
    attributes.iter().filter_map(move |(key, value)| {
        let count = arity(name, key)?;
        let mut expected = if count == 1 { "a finite number".to_owned() } else { format!("{count} finite numbers") };
        let bound = magnitude_bound(name, key);
        if let Some((max, unit)) = bound {
            expected.push_str(&format!(" within ±{max} {unit}"));
        }
        let within = |v: &str| {
            bound.is_none_or(|(max, _)| v.split_whitespace().all(|t| t.parse::<f64>().is_ok_and(|x| x.abs() <= max)))
        };
        (!(strict_numbers(value, count) && within(value))).then_some((key.as_str(), value.as_str(), expected))
    })
}

fn strict_numbers(value: &str, count: usize) -> bool {
    let tokens: Vec<&str> = value.split_whitespace().collect();
    tokens.len() == count && tokens.iter().all(|t| t.parse::<f64>().is_ok_and(f64::is_finite))
}

fn line_of(text: &str, byte: usize) -> usize {
    let end = byte.min(text.len());
    1 + text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count()
}

fn xacro(hint: impl Into<String>) -> UrdfError {
    UrdfError::Xacro { hint: hint.into() }
}

/// What an element cut out of the text was.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cut {
    /// A link's `<visual>`: its defects are warnings.
    Visual,
    /// A top-level `<material>`: its defects are warnings.
    Material,
    /// A repeated element that urdfdom reads once: one warning, its content is never read.
    Repeat,
}

/// An open element being cut: its bytes go, its defects are at most warnings.
struct Dropped {
    /// Depth of its element (`stack.len()` when it opened).
    depth: usize,
    /// Byte where it starts.
    start: usize,
    /// For a `<visual>`: whether a `<geometry>` child was seen.
    geometry: bool,
    kind: Cut,
}

/// Whether `child`, opening inside the open elements `path` (its parent last) after the
/// children `seen`, is one that urdfdom never reads: it reads these with `FirstChildElement`
/// (joint.cpp, link.cpp), so only the first one counts; of a `<geometry>`, only the first child.
fn repeated(path: &[String], seen: &[String], child: &str) -> bool {
    let path: Vec<&str> = path.iter().map(String::as_str).collect();
    let once: &[&str] = match path[..] {
        [_, "joint"] => {
            &["origin", "parent", "child", "axis", "limit", "safety_controller", "calibration", "mimic", "dynamics"]
        }
        [_, "link"] => &["inertial"],
        [_, "link", "inertial"] => &["origin", "mass", "inertia"],
        [_, "link", "collision"] => &["origin", "geometry"],
        [_, "link", "collision", "geometry"] => return !seen.is_empty(),
        _ => return false,
    };
    once.contains(&child) && seen.iter().any(|s| s == child)
}

/// The byte range of `part` in `text`, when `part` is a slice of it (quick-xml's events borrow
/// the text they read).
fn range_in(text: &str, part: &[u8]) -> Option<(usize, usize)> {
    let start = (part.as_ptr() as usize).checked_sub(text.as_ptr() as usize)?;
    let end = start.checked_add(part.len())?;
    (end <= text.len()).then_some((start, end))
}

struct Scanner<'a> {
    text: &'a str,
    reader: Reader<&'a [u8]>,
    /// Open elements, outermost first.
    stack: Vec<String>,
    /// The names of the children read so far of each open element (beside `stack`).
    seen: Vec<Vec<String>>,
    /// `link `x`` or `joint `y`` while inside one, for messages.
    context: String,
    /// Name of the joint being read, if any.
    joint: Option<String>,
    /// Name of the link being read, if any, and how many `<collision>`s it has opened so far.
    link: Option<(String, usize)>,
    /// The visual data being read, if any.
    dropped: Option<Dropped>,
    scan: Scan,
}

impl<'a> Scanner<'a> {
    fn line(&self) -> usize {
        line_of(self.text, self.position())
    }

    fn xml_error(&self, message: impl ToString) -> UrdfError {
        UrdfError::Xml { line: self.line(), message: message.to_string() }
    }

    /// Reads one opening (or empty) element that starts at byte `start`.
    fn element(&mut self, e: &BytesStart<'a>, start: usize) -> Result<String, UrdfError> {
        let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        if name.starts_with("xacro:") {
            return Err(xacro(format!("element <{name}>")));
        }
        let depth = self.stack.len();
        // Each attribute with the bytes it spans (key to closing quote), for a cut.
        let mut attributes = Vec::new();
        let mut spans = Vec::new();
        for attribute in e.attributes() {
            let attribute = attribute.map_err(|err| self.xml_error(err))?;
            let key = String::from_utf8_lossy(attribute.key.as_ref()).into_owned();
            let span = range_in(self.text, attribute.key.as_ref())
                .zip(range_in(self.text, &attribute.value))
                .map(|((from, _), (_, to))| (from, (to + 1).min(self.text.len())));
            let value =
                attribute.decode_and_unescape_value(self.reader.decoder()).map_err(|err| self.xml_error(err))?;
            // A namespace declaration alone is not xacro input: xacro keeps it in its output.
            if value.contains("${") || value.contains("$(") {
                return Err(xacro(format!("substitution `{value}` in attribute `{key}`")));
            }
            attributes.push((key, value.into_owned()));
            spans.push(span);
        }
        if depth == 0 {
            if name != "robot" {
                return Err(UrdfError::Invalid(format!("the root element is <{name}>, not <robot>")));
            }
            if let Some((_, value)) = attributes.iter().find(|(k, _)| k == "version") {
                let version = parse_version(value)
                    .map_err(|reason| UrdfError::BadVersion { value: value.clone(), reason: reason.to_owned() })?;
                if !SUPPORTED_VERSIONS.contains(&version) {
                    return Err(UrdfError::UnsupportedVersion { value: value.clone() });
                }
                self.scan.version = version;
            }
        }
        if depth == 1 && (name == "link" || name == "joint") {
            let own = attributes.iter().find(|(k, _)| k == "name").map_or("", |(_, v)| v.as_str()).to_owned();
            self.context = format!("{name} `{own}`");
            self.link = (name == "link").then(|| (own.clone(), 0));
            self.joint = (name == "joint").then_some(own);
        }
        let repeat = self.dropped.is_none() && depth > 0 && repeated(&self.stack, &self.seen[depth - 1], &name);
        if depth > 0 {
            self.seen[depth - 1].push(name.clone());
        }
        if repeat {
            let parent = &self.stack[depth - 1];
            let first = if parent == "geometry" { "shape".to_owned() } else { format!("<{name}>") };
            let message =
                format!("<{parent}> has a {first} already: urdfdom reads only the first, so this one is ignored");
            let element = format!("{} <{name}>", self.context);
            self.scan.warnings.push(Warning::new(element, self.line(), message));
            self.dropped = Some(Dropped { depth, start, geometry: false, kind: Cut::Repeat });
            return Ok(name);
        }
        let opens_visual = depth == 2 && name == "visual" && self.stack[1] == "link";
        if self.dropped.is_none() && (opens_visual || (depth == 1 && name == "material")) {
            let kind = if opens_visual { Cut::Visual } else { Cut::Material };
            self.dropped = Some(Dropped { depth, start, geometry: false, kind });
            if depth == 1 {
                self.context =
                    format!("material `{}`", attributes.iter().find(|(k, _)| k == "name").map_or("", |(_, v)| v));
            }
        }
        let in_visual = self.dropped.as_ref().is_some_and(|d| d.kind == Cut::Visual) && name != "visual";
        let element = if in_visual {
            format!("{} <visual> <{name}>", self.context)
        } else {
            format!("{} <{name}>", self.context)
        };
        if let Some(dropped) = &mut self.dropped {
            if dropped.kind == Cut::Repeat {
                return Ok(name);
            }
            dropped.geometry |= depth == dropped.depth + 1 && name == "geometry";
            let what = if dropped.kind == Cut::Visual { "the visual is not read" } else { "the material is not read" };
            let mut warnings: Vec<String> = bad_numbers(&name, &attributes)
                .map(|(key, value, expected)| format!("attribute `{key}=\"{value}\"` must be {expected}; {what}"))
                .collect();
            if name == "texture" && !attributes.iter().any(|(k, _)| k == "filename") {
                warnings.push(format!("<texture> has no `filename`; {what}"));
            }
            let line = self.line();
            self.scan.warnings.extend(warnings.into_iter().map(|m| Warning::new(&element, line, m)));
            return Ok(name);
        }
        if depth == 2
            && name == "collision"
            && let Some((_, count)) = &mut self.link
        {
            *count += 1;
        }
        let inside_body = self.stack.get(1).is_some_and(|s| s == "link" || s == "joint");
        if inside_body {
            self.defer(&name, &element, &mut attributes, &spans);
            if let Some((attribute, value, expected)) = bad_numbers(&name, &attributes).next() {
                return Err(UrdfError::BadNumber {
                    element,
                    line: self.line(),
                    attribute: attribute.to_owned(),
                    value: value.to_owned(),
                    expected,
                });
            }
            if depth == 2
                && let Some(joint) = &self.joint
            {
                let line = self.line();
                let lines = self.scan.joint_lines.entry(joint.clone()).or_default();
                match name.as_str() {
                    "limit" => lines.limit = line,
                    "mimic" => lines.mimic = line,
                    _ => {}
                }
            }
        }
        Ok(name)
    }

    /// Takes out of `attributes` (each spanning `spans`) the ones that are not checked now, with
    /// a warning each: `quat_xyzw` before URDF 1.1 (ignored), and an unreadable collision
    /// `<mesh scale>` (cut from the text, and kept for when the shapes are built).
    fn defer(
        &mut self,
        name: &str,
        element: &str,
        attributes: &mut Vec<(String, String)>,
        spans: &[Option<(usize, usize)>],
    ) {
        let line = self.line();
        let before_1_1 = self.scan.version < (1, 1);
        let ignored_quat = |k: &str| name == "origin" && k == "quat_xyzw" && before_1_1;
        let in_collision = self.stack.get(2).is_some_and(|s| s == "collision");
        let bad_scale = |k: &str, v: &str| name == "mesh" && in_collision && k == "scale" && !strict_numbers(v, 3);
        let mut kept = Vec::with_capacity(attributes.len());
        for ((key, value), span) in attributes.drain(..).zip(spans) {
            if ignored_quat(&key) {
                let message = "`quat_xyzw` is URDF 1.1 and this file is version 1.0: it is ignored (as urdfdom \
                     ignores it), the orientation is `rpy`";
                self.scan.warnings.push(Warning::new(element, line, message));
            } else if let (true, Some(span), Some((link, count))) = (bad_scale(&key, &value), span, &self.link) {
                let message = format!(
                    "attribute `scale=\"{value}\"` must be 3 finite numbers: the kinematics load, but this \
                     mesh's collision shape cannot be built (urdfdom refuses the link)"
                );
                self.scan.warnings.push(Warning::new(element, line, message));
                self.scan.bad_mesh_scales.push((link.clone(), count.saturating_sub(1)));
                self.scan.cuts.push(*span);
            } else {
                kept.push((key, value));
            }
        }
        *attributes = kept;
    }

    fn position(&self) -> usize {
        usize::try_from(self.reader.buffer_position()).unwrap_or(usize::MAX).min(self.text.len())
    }

    /// Called after the element at `depth` has closed, its last byte before `end`.
    fn closed(&mut self, depth: usize, end: usize) {
        let Some(dropped) = self.dropped.take_if(|d| d.depth == depth) else { return };
        if dropped.kind == Cut::Visual && !dropped.geometry {
            let message = "<visual> has no <geometry>; the visual is not read";
            self.scan.warnings.push(Warning::new(format!("{} <visual>", self.context), self.line(), message));
        }
        self.scan.cuts.push((dropped.start, end));
    }

    fn run(mut self) -> Result<Scan, UrdfError> {
        loop {
            let start = self.position();
            match self.reader.read_event() {
                Err(err) => return Err(self.xml_error(err)),
                Ok(Event::Start(e)) => {
                    let name = self.element(&e, start)?;
                    self.stack.push(name);
                    self.seen.push(Vec::new());
                }
                Ok(Event::Empty(e)) => {
                    self.element(&e, start)?;
                    self.closed(self.stack.len(), self.position());
                }
                Ok(Event::End(_)) => {
                    self.stack.pop();
                    self.seen.pop();
                    self.closed(self.stack.len(), self.position());
                    if self.stack.len() == 1 {
                        self.joint = None;
                        self.link = None;
                    }
                }
                Ok(Event::Eof) => return Ok(self.scan),
                Ok(_) => {}
            }
        }
    }
}

/// Checks the raw text; see the module documentation.
pub(crate) fn scan(text: &str) -> Result<Scan, UrdfError> {
    let scanner = Scanner {
        text,
        reader: Reader::from_str(text),
        stack: Vec::new(),
        seen: Vec::new(),
        context: String::new(),
        joint: None,
        link: None,
        dropped: None,
        scan: Scan { version: (1, 0), ..Scan::default() },
    };
    scanner.run()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_strict() {
        assert!(strict_numbers(" 1 -2.5e-3\t3 ", 3));
        assert!(!strict_numbers("1 oops 2 3", 3));
        assert!(!strict_numbers("1 2", 3));
        assert!(!strict_numbers("1 nan 2", 3));
        assert!(!strict_numbers("inf", 1));
        assert!(!strict_numbers("", 1));
    }

    #[test]
    fn limits_are_recorded_per_joint() {
        let s = scan(
            r#"<robot name="r"><link name="a"/><link name="b"/>
            <joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1"/></joint>
            <joint name="k" type="revolute"><parent link="a"/><child link="b"/></joint></robot>"#,
        )
        .unwrap();
        assert!(s.has_limit("j"));
        assert!(!s.has_limit("k"));
    }

    #[test]
    fn line_numbers_count_newlines() {
        assert_eq!(line_of("a\nb\nc", 0), 1);
        assert_eq!(line_of("a\nb\nc", 4), 3);
        assert_eq!(line_of("a", 99), 1);
    }
}
