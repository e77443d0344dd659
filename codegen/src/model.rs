//! Model files: the manifest (`<name>.toml`) and its URDF, parsed and validated into a
//! [`Model`] — a tree of moving bodies (fixed joints merged), a table of numeric
//! parameters, and the coordinates in FXT's order.
//!
//! Conventions (shared with the numeric reference in `fxt-verify`):
//! - The URDF root link is the spacecraft base and carries no joint (SPART's convention).
//! - Coordinates: base coordinates first, then movable joints depth-first from the root,
//!   children of a link in the order their joints appear in the file.
//! - Rotations (`rpy`, `axis`) are *structural*: they decide which products vanish and
//!   whether the model is planar, so they are folded in at generation time. Every other
//!   number (masses, centres of mass, inertia components, joint offsets) is a
//!   [`Param`]: a field of the generated `Params` struct.

use crate::error::{Error, Result};
use crate::linalg::{self, Mat3, Vec3};
use serde::Deserialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// How the base is held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Base {
    /// Bolted to the world; optional uniform gravity (in the base frame, m/s²).
    Fixed { gravity: Option<Vec3> },
    /// Floating in orbit with zero total momentum; the base translation is eliminated.
    FreeFloating { attitude: Attitude },
}

/// For free-floating bases: what happens to the base attitude.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Attitude {
    /// The attitude stays a controlled coordinate (the paper's q0).
    Actuated,
    /// The attitude is eliminated too (zero total linear and angular momentum).
    Free,
}

#[derive(Deserialize)]
#[serde(rename_all = "kebab-case")]
enum BaseKey {
    Fixed,
    FreeFloating,
}

/// The manifest file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestFile {
    urdf: String,
    base: BaseKey,
    attitude: Option<Attitude>,
    gravity: Option<Vec3>,
    #[serde(default)]
    strategy: StrategyChoice,
    angle_tolerance: Option<f64>,
}

/// Optional manifest key `strategy`: how H is represented.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StrategyChoice {
    /// Whichever needs fewer operations (default).
    #[default]
    Auto,
    /// The fully expanded trigonometric form; an error if it grows past the limit.
    Expanded,
    /// The unrolled recursion only.
    Recursive,
}

/// Joint motion type (after merging fixed joints only these remain).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
}

/// Index into [`Model::params`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ParamId(pub usize);

/// One numeric parameter of the model.
#[derive(Clone, Debug)]
pub struct Param {
    /// Rust field name (sanitized, unique).
    pub field: String,
    /// Human description, e.g. `link "arm" mass (kg)`.
    pub doc: String,
    /// Value in the URDF.
    pub value: f64,
}

/// A translation `rotation · [p_x, p_y, p_z]` with the components taken from parameters.
#[derive(Clone, Debug)]
pub struct Offset {
    pub rotation: Mat3,
    pub xyz: [ParamId; 3],
}

/// Inertial parameters of one URDF link, in the link frame.
#[derive(Clone, Debug)]
pub struct Inertial {
    pub mass: ParamId,
    /// Centre of mass in the link frame.
    pub com: [ParamId; 3],
    /// Orientation of the inertia frame in the link frame.
    pub com_rotation: Mat3,
    /// `ixx, ixy, ixz, iyy, iyz, izz` about the COM, in the inertia frame.
    pub inertia: [ParamId; 6],
}

/// A URDF link rigidly attached to a moving body.
#[derive(Clone, Debug)]
pub struct Part {
    pub link: String,
    /// Orientation of the link frame in the body frame.
    pub rotation: Mat3,
    /// Position of the link frame origin in the body frame (sum of offsets).
    pub translation: Vec<Offset>,
    pub inertial: Option<Inertial>,
}

/// The movable joint that connects a body to its parent body.
#[derive(Clone, Debug)]
pub struct MovableJoint {
    pub name: String,
    pub kind: JointKind,
    /// Unit axis in the joint (= child body) frame.
    pub axis: Vec3,
    /// Orientation of the joint frame in the parent body frame.
    pub rotation: Mat3,
    /// Position of the joint frame origin in the parent body frame.
    pub translation: Vec<Offset>,
    /// The URDF's `<limit>`, as far as it states one.
    pub limits: JointLimits,
}

/// A joint's `<limit>` element: position limits (revolute and prismatic joints with
/// `lower < upper`), effort and velocity (when positive). Continuous joints have no
/// position limits whatever the element says.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointLimits {
    pub position: Option<(f64, f64)>,
    pub effort: Option<f64>,
    pub velocity: Option<f64>,
}

/// A rigid moving body: a link with a movable joint (or the base) plus every link merged
/// into it through fixed joints.
#[derive(Clone, Debug)]
pub struct Body {
    pub name: String,
    pub parent: Option<usize>,
    pub joint: Option<MovableJoint>,
    pub parts: Vec<Part>,
}

/// The plane of a planar model, in the base frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Unit normal: the first revolute axis.
    pub normal: Vec3,
    /// In-plane unit vectors, `w = normal × u`.
    pub u: Vec3,
    pub w: Vec3,
}

/// A validated model, ready for derivation.
#[derive(Clone, Debug)]
pub struct Model {
    /// Model name: the manifest's file stem.
    pub name: String,
    /// Module identifier derived from `name`.
    pub module: String,
    pub manifest_path: PathBuf,
    pub urdf_path: PathBuf,
    pub robot_name: String,
    pub base: Base,
    /// Bodies in coordinate order: `bodies[0]` is the base, `bodies[k]` (k ≥ 1) is moved
    /// by joint coordinate `k − 1`.
    pub bodies: Vec<Body>,
    pub params: Vec<Param>,
    pub planar: Option<Plane>,
    /// Requested derivation strategy for H.
    pub strategy: StrategyChoice,
    /// `rpy` angles within this distance of a multiple of π/2 were taken as that multiple
    /// (rad; manifest key `angle_tolerance`, default
    /// [`linalg::DEFAULT_ANGLE_TOLERANCE`]).
    pub angle_tolerance: f64,
    /// `rpy` angles that the tolerance changed by more than the default would have:
    /// `(element, angle as written, angle used)`.
    pub snapped_angles: Vec<(String, f64, f64)>,
    /// Every file read (for `rerun-if-changed`).
    pub inputs: Vec<PathBuf>,
    /// SHA-256 (hex) of the manifest's bytes followed by the URDF's bytes: identifies the
    /// model in certificates.
    pub source_sha256: String,
}

fn sha256_hex(parts: &[&[u8]]) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for p in parts {
        h.update(p);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

impl Model {
    /// Number of movable joints.
    pub fn joint_count(&self) -> usize {
        self.bodies.len() - 1
    }

    /// Names of the generalized coordinates of the reduced model, in order.
    pub fn coordinate_names(&self) -> Vec<String> {
        let mut names = Vec::new();
        if let Base::FreeFloating {
            attitude: Attitude::Actuated,
        } = self.base
        {
            names.push(format!("{}:theta", self.bodies[0].name));
        }
        names.extend(self.bodies[1..].iter().map(|b| {
            b.joint
                .as_ref()
                .expect("non-base body has a joint")
                .name
                .clone()
        }));
        names
    }

    /// Kind and `<limit>` of each coordinate, in [`Model::coordinate_names`] order (a
    /// planar base attitude is an unlimited angle).
    pub fn coordinate_limits(&self) -> Vec<(JointKind, JointLimits)> {
        let mut out = Vec::new();
        if let Base::FreeFloating {
            attitude: Attitude::Actuated,
        } = self.base
        {
            out.push((JointKind::Revolute, JointLimits::default()));
        }
        out.extend(self.bodies[1..].iter().map(|b| {
            let j = b.joint.as_ref().expect("non-base body has a joint");
            (j.kind, j.limits)
        }));
        out
    }

    /// Degrees of freedom of the reduced model.
    pub fn dof(&self) -> usize {
        self.coordinate_names().len()
    }

    /// Parameter values as written in the URDF.
    pub fn default_values(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.value).collect()
    }
}

/// Load a manifest and its URDF and validate them.
pub fn load(manifest_path: impl AsRef<Path>) -> Result<Model> {
    let manifest_path = manifest_path.as_ref().to_path_buf();
    let text = std::fs::read_to_string(&manifest_path).map_err(|source| Error::Io {
        path: manifest_path.clone(),
        source,
    })?;
    let manifest: ManifestFile = toml::from_str(&text).map_err(|e| Error::Manifest {
        path: manifest_path.clone(),
        message: e.message().to_string()
            + &e.span()
                .map(|s| format!(" (at byte {})", s.start))
                .unwrap_or_default(),
    })?;
    let base = match (manifest.base, manifest.attitude, manifest.gravity) {
        (BaseKey::Fixed, None, g) => {
            if let Some(g) = g {
                if g.iter().any(|x| !x.is_finite()) {
                    return Err(Error::Manifest {
                        path: manifest_path,
                        message: format!("key `gravity`: value {g:?} is not finite"),
                    });
                }
            }
            Base::Fixed { gravity: g }
        }
        (BaseKey::Fixed, Some(a), _) => {
            return Err(Error::Manifest {
                path: manifest_path,
                message: format!(
                    "key `attitude` = {:?} is only meaningful with base = \"free-floating\"",
                    a
                ),
            })
        }
        (BaseKey::FreeFloating, _, Some(g)) => {
            return Err(Error::Manifest {
                path: manifest_path,
                message: format!(
                    "key `gravity` = {g:?} is not allowed with base = \"free-floating\" (a free-flying robot in orbit has no net gravity)"
                ),
            })
        }
        (BaseKey::FreeFloating, None, None) => {
            return Err(Error::Manifest {
                path: manifest_path,
                message: "base = \"free-floating\" needs key `attitude` = \"actuated\" or \"free\"".into(),
            })
        }
        (BaseKey::FreeFloating, Some(attitude), None) => Base::FreeFloating { attitude },
    };
    let urdf_path = manifest_path
        .parent()
        .unwrap_or_else(|| Path::new("."))
        .join(&manifest.urdf);
    let urdf_text = std::fs::read_to_string(&urdf_path).map_err(|source| Error::Io {
        path: urdf_path.clone(),
        source,
    })?;
    let name = manifest_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    let tol = match manifest.angle_tolerance {
        None => linalg::DEFAULT_ANGLE_TOLERANCE,
        Some(t) if t.is_finite() && (0.0..=linalg::MAX_ANGLE_TOLERANCE).contains(&t) => t,
        Some(t) => {
            return Err(Error::Manifest {
                path: manifest_path,
                message: format!(
                    "key `angle_tolerance` = {t}: must be between 0 and {} rad (it is how far an rpy angle may be from a multiple of π/2 and still be taken as one)",
                    linalg::MAX_ANGLE_TOLERANCE
                ),
            })
        }
    };
    let mut model = from_urdf_str_with(&name, &urdf_text, &urdf_path, base, tol)?;
    model.strategy = manifest.strategy;
    model.source_sha256 = sha256_hex(&[text.as_bytes(), urdf_text.as_bytes()]);
    model.manifest_path = manifest_path.clone();
    model.inputs = vec![manifest_path, urdf_path];
    Ok(model)
}

/// Which links have an `<inertial>` element, and the names of all `<link>`/`<joint>`
/// elements directly under `<robot>` (urdf-rs fills a missing `<inertial>` with zeros,
/// so presence has to be read from the XML itself).
struct Prescan {
    has_inertial: HashMap<String, bool>,
}

fn prescan(text: &str, path: &Path) -> Result<Prescan> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut depth = 0usize;
    let mut current_link: Option<String> = None;
    let mut has_inertial = HashMap::new();
    loop {
        let ev = reader.read_event().map_err(|e| Error::UrdfSyntax {
            path: path.to_path_buf(),
            message: format!("at byte {}: {e}", reader.buffer_position()),
        })?;
        match ev {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let is_empty = matches!(ev, Event::Empty(_));
                let tag = e.name().as_ref().to_vec();
                if depth == 1 && tag == b"link" {
                    let name = e
                        .attributes()
                        .flatten()
                        .find(|a| a.key.as_ref() == b"name")
                        .map(|a| String::from_utf8_lossy(&a.value).into_owned())
                        .unwrap_or_default();
                    has_inertial.entry(name.clone()).or_insert(false);
                    if !is_empty {
                        current_link = Some(name);
                    }
                } else if depth == 2 && tag == b"inertial" {
                    if let Some(l) = &current_link {
                        has_inertial.insert(l.clone(), true);
                    }
                }
                if !is_empty {
                    depth += 1;
                }
            }
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                if depth == 1 {
                    current_link = None;
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(Prescan { has_inertial })
}

/// Turn arbitrary text into a snake_case identifier fragment (`[a-z0-9_]`, never empty,
/// never starting with a digit).
pub fn sanitize(s: &str) -> String {
    let mut out = String::new();
    let mut last_us = true;
    for ch in s.chars() {
        let c = ch.to_ascii_lowercase();
        if c.is_ascii_alphanumeric() {
            out.push(c);
            last_us = false;
        } else if !last_us {
            out.push('_');
            last_us = true;
        }
    }
    while out.ends_with('_') {
        out.pop();
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "m_");
    }
    out
}

/// A module identifier for a model name: sanitized, and not a Rust keyword.
pub fn module_ident(name: &str) -> String {
    let s = sanitize(name);
    if syn::parse_str::<syn::Ident>(&s).is_ok() && s != "self" && s != "super" && s != "crate" {
        s
    } else {
        format!("{s}_model")
    }
}

struct ParamTable {
    params: Vec<Param>,
    used: HashMap<String, usize>,
}

impl ParamTable {
    fn add(&mut self, field: String, doc: String, value: f64) -> ParamId {
        let n = self.used.entry(field.clone()).or_insert(0);
        *n += 1;
        let field = if *n == 1 {
            field
        } else {
            format!("{field}_{n}")
        };
        self.params.push(Param { field, doc, value });
        ParamId(self.params.len() - 1)
    }
}

fn check_finite(path: &Path, element: &str, what: &str, values: &[f64]) -> Result<()> {
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(Error::Model {
            path: path.to_path_buf(),
            element: element.to_string(),
            message: format!("{what} has a non-finite value {v}"),
        });
    }
    Ok(())
}

/// Parse and validate a URDF given as text. `path` is used in messages only.
pub fn from_urdf_str(name: &str, text: &str, path: &Path, base: Base) -> Result<Model> {
    from_urdf_str_with(name, text, path, base, linalg::DEFAULT_ANGLE_TOLERANCE)
}

/// The `<limit>` of a movable joint. URDF requires `<limit>` on revolute and prismatic
/// joints, but a missing element reads as all zeros, so `lower = upper` (and a
/// non-positive effort or velocity) means "not stated". Values must be finite, and
/// `lower ≤ upper`.
fn joint_limits(path: &Path, el: &str, j: &urdf_rs::Joint) -> Result<JointLimits> {
    let l = &j.limit;
    let err = |message: String| Error::Model {
        path: path.to_path_buf(),
        element: el.to_string(),
        message,
    };
    for (name, v) in [
        ("lower", l.lower),
        ("upper", l.upper),
        ("effort", l.effort),
        ("velocity", l.velocity),
    ] {
        if !v.is_finite() {
            return Err(err(format!(
                "<limit {name}=\"{v}\"> is not a finite number"
            )));
        }
    }
    if l.lower > l.upper {
        return Err(err(format!(
            "<limit lower=\"{}\" upper=\"{}\">: lower is above upper",
            l.lower, l.upper
        )));
    }
    let limited = j.joint_type != urdf_rs::JointType::Continuous && l.lower < l.upper;
    Ok(JointLimits {
        position: limited.then_some((l.lower, l.upper)),
        effort: (l.effort > 0.0).then_some(l.effort),
        velocity: (l.velocity > 0.0).then_some(l.velocity),
    })
}

/// [`from_urdf_str`] with `rpy` angles snapped to multiples of π/2 within `tol` rad.
pub fn from_urdf_str_with(
    name: &str,
    text: &str,
    path: &Path,
    base: Base,
    tol: f64,
) -> Result<Model> {
    let mut snapped: Vec<(String, f64, f64)> = Vec::new();
    let mut rotation = |element: String, rpy: &Vec3| -> Mat3 {
        for (k, &a) in rpy.iter().enumerate() {
            let used = linalg::snap_angle_within(a, tol);
            if used != linalg::snap_angle(a) {
                snapped.push((
                    format!("{element} {}", ["roll", "pitch", "yaw"][k]),
                    a,
                    used,
                ));
            }
        }
        linalg::rpy_to_matrix_within(rpy, tol)
    };
    let pre = prescan(text, path)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| Error::UrdfSyntax {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let err = |element: String, message: String| Error::Model {
        path: path.to_path_buf(),
        element,
        message,
    };

    // --- names -------------------------------------------------------------------------
    let mut link_index = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if l.name.is_empty() {
            return Err(err(format!("link #{}", i + 1), "has an empty name".into()));
        }
        if link_index.insert(l.name.clone(), i).is_some() {
            return Err(err(
                format!("link \"{}\"", l.name),
                "duplicate link name".into(),
            ));
        }
    }
    if robot.links.is_empty() {
        return Err(err("robot".into(), "has no <link>".into()));
    }
    let mut joint_names = HashMap::new();
    for j in &robot.joints {
        if joint_names.insert(j.name.clone(), ()).is_some() {
            return Err(err(
                format!("joint \"{}\"", j.name),
                "duplicate joint name".into(),
            ));
        }
    }

    // --- tree --------------------------------------------------------------------------
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let el = format!("joint \"{}\"", j.name);
        let parent = *link_index.get(&j.parent.link).ok_or_else(|| {
            err(
                el.clone(),
                format!("parent link \"{}\" does not exist", j.parent.link),
            )
        })?;
        let child = *link_index.get(&j.child.link).ok_or_else(|| {
            err(
                el.clone(),
                format!("child link \"{}\" does not exist", j.child.link),
            )
        })?;
        if let Some(other) = parent_joint[child] {
            return Err(err(
                el,
                format!(
                    "child link \"{}\" already has parent joint \"{}\" (not a tree)",
                    j.child.link, robot.joints[other].name
                ),
            ));
        }
        parent_joint[child] = Some(ji);
        children[parent].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_none())
        .collect();
    if roots.len() != 1 {
        let names: Vec<_> = roots
            .iter()
            .map(|&i| format!("\"{}\"", robot.links[i].name))
            .collect();
        return Err(err(
            "robot".into(),
            if roots.is_empty() {
                "has no root link: the joints form a cycle".into()
            } else {
                format!(
                    "has {} root links ({}); the base must be the only link without a parent joint",
                    roots.len(),
                    names.join(", ")
                )
            },
        ));
    }
    let root = roots[0];
    // Depth-first order; detects cycles not reachable from the root.
    let mut order = Vec::new();
    let mut stack = vec![root];
    let mut seen = vec![false; robot.links.len()];
    while let Some(l) = stack.pop() {
        seen[l] = true;
        order.push(l);
        for &ji in children[l].iter().rev() {
            stack.push(link_index[&robot.joints[ji].child.link]);
        }
    }
    if let Some(l) = (0..robot.links.len()).find(|&l| !seen[l]) {
        return Err(err(
            format!("link \"{}\"", robot.links[l].name),
            "is not connected to the base: its joints form a cycle".into(),
        ));
    }

    // --- parameters, bodies --------------------------------------------------------------
    let mut table = ParamTable {
        params: Vec::new(),
        used: HashMap::new(),
    };
    let free_floating = matches!(base, Base::FreeFloating { .. });
    // For every link: (body index, rotation body→link, translation offsets).
    let mut placement: Vec<Option<(usize, Mat3, Vec<Offset>)>> = vec![None; robot.links.len()];
    let mut bodies: Vec<Body> = Vec::new();
    // Does the link move? (false: rigidly attached to a fixed base)
    let mut moves = vec![false; robot.links.len()];
    for &l in &order {
        let link = &robot.links[l];
        let lname = &link.name;
        let (body, rot, trans) = match parent_joint[l] {
            None => {
                moves[l] = free_floating;
                bodies.push(Body {
                    name: lname.clone(),
                    parent: None,
                    joint: None,
                    parts: Vec::new(),
                });
                (0, linalg::IDENTITY, Vec::new())
            }
            Some(ji) => {
                let j = &robot.joints[ji];
                let el = format!("joint \"{}\"", j.name);
                let parent = link_index[&j.parent.link];
                moves[l] = moves[parent];
                let (pbody, prot, ptrans) = placement[parent].clone().expect("parent placed");
                check_finite(path, &el, "<origin xyz>", &j.origin.xyz.0)?;
                check_finite(path, &el, "<origin rpy>", &j.origin.rpy.0)?;
                let jrot = rotation(format!("{el} <origin rpy>"), &j.origin.rpy.0);
                let jn = sanitize(&j.name);
                let xyz = [
                    table.add(
                        format!("{jn}_origin_x"),
                        format!("joint \"{}\" origin x (m)", j.name),
                        j.origin.xyz.0[0],
                    ),
                    table.add(
                        format!("{jn}_origin_y"),
                        format!("joint \"{}\" origin y (m)", j.name),
                        j.origin.xyz.0[1],
                    ),
                    table.add(
                        format!("{jn}_origin_z"),
                        format!("joint \"{}\" origin z (m)", j.name),
                        j.origin.xyz.0[2],
                    ),
                ];
                // Joint frame in the parent *body* frame.
                let mut trans = ptrans.clone();
                trans.push(Offset {
                    rotation: prot,
                    xyz,
                });
                let rot = linalg::mat_mul(&prot, &jrot);
                use urdf_rs::JointType as T;
                let kind = match j.joint_type {
                    T::Revolute | T::Continuous => Some(JointKind::Revolute),
                    T::Prismatic => Some(JointKind::Prismatic),
                    T::Fixed => None,
                    T::Floating | T::Planar | T::Spherical => {
                        return Err(err(
                            el,
                            format!(
                                "type \"{}\" is not supported inside the arm (only revolute, continuous, prismatic and fixed; the base's own motion is set by the manifest's `base`)",
                                match j.joint_type {
                                    T::Floating => "floating",
                                    T::Planar => "planar",
                                    _ => "spherical",
                                }
                            ),
                        ))
                    }
                };
                match kind {
                    None => (pbody, rot, trans),
                    Some(kind) => {
                        check_finite(path, &el, "<axis xyz>", &j.axis.xyz.0)?;
                        let a = j.axis.xyz.0;
                        let n = linalg::norm(&a);
                        if n < 1e-12 {
                            return Err(err(
                                el,
                                format!(
                                    "<axis xyz=\"{} {} {}\"> is a zero vector",
                                    a[0], a[1], a[2]
                                ),
                            ));
                        }
                        let limits = joint_limits(path, &el, j)?;
                        moves[l] = true;
                        bodies.push(Body {
                            name: lname.clone(),
                            parent: Some(pbody),
                            joint: Some(MovableJoint {
                                name: j.name.clone(),
                                kind,
                                axis: [a[0] / n, a[1] / n, a[2] / n],
                                rotation: rot,
                                translation: trans,
                                limits,
                            }),
                            parts: Vec::new(),
                        });
                        (bodies.len() - 1, linalg::IDENTITY, Vec::new())
                    }
                }
            }
        };
        // Inertial parameters of this link.
        let el = format!("link \"{lname}\"");
        let present = pre.has_inertial.get(lname).copied().unwrap_or(false);
        let attached_by_fixed = parent_joint[l]
            .map(|ji| robot.joints[ji].joint_type == urdf_rs::JointType::Fixed)
            .unwrap_or(false);
        let inertial = if !present {
            if moves[l] && !attached_by_fixed {
                return Err(err(
                    el,
                    "moves but has no <inertial> (a moving body needs mass and inertia)".into(),
                ));
            }
            None
        } else {
            // Every <inertial> written is checked, also where it does not enter the
            // dynamics (a link rigidly attached to a fixed base): the file must describe
            // physical bodies whatever the model reduces to.
            let i = &link.inertial;
            check_finite(
                path,
                &format!("{el} <inertial>"),
                "<origin xyz>",
                &i.origin.xyz.0,
            )?;
            check_finite(
                path,
                &format!("{el} <inertial>"),
                "<origin rpy>",
                &i.origin.rpy.0,
            )?;
            check_finite(
                path,
                &format!("{el} <inertial>"),
                "<mass value>",
                &[i.mass.value],
            )?;
            let t = &i.inertia;
            let comps = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
            check_finite(path, &format!("{el} <inertial>"), "<inertia>", &comps)?;
            let m = i.mass.value;
            // Links attached by a fixed joint (and those of a fixed base) may be massless
            // frames; a link with its own movable joint, and a free-floating base, may not.
            let must_be_positive = moves[l] && !attached_by_fixed;
            if m < 0.0 || (must_be_positive && m <= 0.0) {
                return Err(err(
                    format!("{el} <inertial>/<mass>"),
                    format!(
                        "value {m} must be {}",
                        if must_be_positive {
                            "> 0"
                        } else {
                            "≥ 0 (0 for a massless frame)"
                        }
                    ),
                ));
            }
            check_inertia_tensor(path, lname, m, &comps)?;
            if !moves[l] {
                // Rigidly attached to a fixed base: irrelevant to the dynamics.
                None
            } else {
                let ln = sanitize(lname);
                let mass = table.add(
                    format!("{ln}_mass"),
                    format!("link \"{lname}\" mass (kg)"),
                    m,
                );
                let com = [0, 1, 2].map(|k| {
                    table.add(
                        format!("{ln}_com_{}", ["x", "y", "z"][k]),
                        format!(
                            "link \"{lname}\" centre of mass {} in the link frame (m)",
                            ["x", "y", "z"][k]
                        ),
                        i.origin.xyz.0[k],
                    )
                });
                let names = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];
                let inertia = [0, 1, 2, 3, 4, 5].map(|k| {
                    table.add(
                        format!("{ln}_{}", names[k]),
                        format!(
                            "link \"{lname}\" inertia {} about the centre of mass (kg·m²)",
                            names[k]
                        ),
                        comps[k],
                    )
                });
                Some(Inertial {
                    mass,
                    com,
                    com_rotation: rotation(
                        format!("{el} <inertial> <origin rpy>"),
                        &i.origin.rpy.0,
                    ),
                    inertia,
                })
            }
        };
        bodies[body].parts.push(Part {
            link: lname.clone(),
            rotation: rot,
            translation: trans.clone(),
            inertial,
        });
        placement[l] = Some((body, rot, trans));
    }

    let mut model = Model {
        name: name.to_string(),
        module: module_ident(name),
        manifest_path: PathBuf::new(),
        urdf_path: path.to_path_buf(),
        robot_name: robot.name.clone(),
        base,
        bodies,
        params: table.params,
        planar: None,
        strategy: StrategyChoice::Auto,
        angle_tolerance: tol,
        snapped_angles: snapped,
        inputs: vec![path.to_path_buf()],
        source_sha256: sha256_hex(&[text.as_bytes()]),
    };
    model.planar = detect_plane(&model);
    check_body_masses(&model, path)?;
    if model.joint_count() == 0 {
        return Err(err(
            "robot".into(),
            "has no movable joint: there is nothing to control".into(),
        ));
    }
    Ok(model)
}

/// Numeric value of an offset list.
fn offset_value(model: &Model, offs: &[Offset]) -> Vec3 {
    let mut p = [0.0; 3];
    for o in offs {
        let v = o.xyz.map(|id| model.params[id.0].value);
        let r = linalg::mat_vec(&o.rotation, &v);
        for k in 0..3 {
            p[k] += r[k];
        }
    }
    p
}

/// Planar detection (see module docs of `derive`): every revolute axis ∥ n̂, every
/// prismatic axis ⊥ n̂, every joint offset ⊥ n̂ — all in the base frame at q = 0, with
/// tolerance 1e-9.
fn detect_plane(model: &Model) -> Option<Plane> {
    const TOL: f64 = 1e-9;
    // Orientation of every body frame in the base frame at q = 0.
    let mut rot = vec![linalg::IDENTITY; model.bodies.len()];
    let mut normal: Option<Vec3> = None;
    for (k, b) in model.bodies.iter().enumerate().skip(1) {
        let j = b.joint.as_ref().expect("joint");
        let parent = b.parent.expect("parent");
        rot[k] = linalg::mat_mul(&rot[parent], &j.rotation);
        let axis = linalg::mat_vec(&rot[k], &j.axis);
        if j.kind == JointKind::Revolute && normal.is_none() {
            normal = Some(axis);
        }
    }
    let n = normal?;
    for (k, b) in model.bodies.iter().enumerate().skip(1) {
        let j = b.joint.as_ref().expect("joint");
        let axis = linalg::mat_vec(&rot[k], &j.axis);
        match j.kind {
            JointKind::Revolute => {
                if linalg::norm(&linalg::cross(&axis, &n)) > TOL {
                    return None;
                }
            }
            JointKind::Prismatic => {
                if linalg::dot(&axis, &n).abs() > TOL {
                    return None;
                }
            }
        }
        // Joint offset, in the base frame.
        let parent = b.parent.expect("parent");
        let off = linalg::mat_vec(&rot[parent], &offset_value(model, &j.translation));
        if linalg::dot(&off, &n).abs() > TOL * (1.0 + linalg::norm(&off)) {
            return None;
        }
    }
    let xb = [1.0, 0.0, 0.0];
    let e = if linalg::dot(&xb, &n).abs() > 0.9 {
        [0.0, 1.0, 0.0]
    } else {
        xb
    };
    let d = linalg::dot(&e, &n);
    let u0 = [e[0] - d * n[0], e[1] - d * n[1], e[2] - d * n[2]];
    let nu = linalg::norm(&u0);
    let u = u0.map(|x| x / nu);
    let w = linalg::cross(&n, &u);
    Some(Plane { normal: n, u, w })
}

/// Physical consistency of one link's inertia tensor (about its centre of mass, in its
/// inertia frame), whatever the model reduces to: symmetric positive definite, and its
/// principal moments satisfy the triangle inequality `I₁ + I₂ ≥ I₃` (as MuJoCo's compiler
/// demands too). A planar model's dynamics see only the moment about the plane
/// normal, but a tensor no body can have is an error in the file all the same. A
/// massless frame (`mass = 0`, allowed on links attached by fixed joints) may have a
/// positive semi-definite tensor.
fn check_inertia_tensor(path: &Path, link: &str, mass: f64, c: &[f64; 6]) -> Result<()> {
    let local = [[c[0], c[1], c[2]], [c[1], c[3], c[4]], [c[2], c[4], c[5]]];
    let err = |message: String| Error::Model {
        path: path.to_path_buf(),
        element: format!("link \"{link}\" <inertial>/<inertia>"),
        message,
    };
    let desc = format!(
        "ixx={} ixy={} ixz={} iyy={} iyz={} izz={}",
        c[0], c[1], c[2], c[3], c[4], c[5]
    );
    let strict = mass > 0.0;
    let e = linalg::symmetric_eigenvalues(&local);
    let tol = 1e-12 * e[2].abs().max(1e-300);
    if (strict && e[0] <= tol) || e[0] < -tol {
        return Err(err(format!(
            "{desc} is not positive {}definite (principal moments {:?})",
            if strict { "" } else { "semi-" },
            e
        )));
    }
    if e[0] + e[1] < e[2] - tol {
        return Err(err(format!(
            "{desc} breaks the triangle inequality: principal moments {} + {} < {}",
            e[0], e[1], e[2]
        )));
    }
    Ok(())
}

/// Every moving body (each body with a joint, and a free-floating base) needs mass: the
/// sum over the links merged into it must be positive.
fn check_body_masses(model: &Model, path: &Path) -> Result<()> {
    for (k, b) in model.bodies.iter().enumerate() {
        let body_mass: f64 = b
            .parts
            .iter()
            .filter_map(|part| part.inertial.as_ref())
            .map(|inr| model.params[inr.mass.0].value)
            .sum();
        let moving = k > 0 || matches!(model.base, Base::FreeFloating { .. });
        if moving && body_mass <= 0.0 {
            return Err(Error::Model {
                path: path.to_path_buf(),
                element: format!("link \"{}\"", b.name),
                message: "moves but the body it belongs to has zero mass".into(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sanitize_makes_identifiers() {
        assert_eq!(sanitize("Link 1\"; drop(x); //"), "link_1_drop_x");
        assert_eq!(sanitize("9lives"), "m_9lives");
        assert_eq!(sanitize("---"), "m_");
        assert_eq!(module_ident("type"), "type_model");
        assert_eq!(module_ident("paper_robot"), "paper_robot");
    }
}
