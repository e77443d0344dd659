//! Model files: the manifest (`<name>.toml`) and its URDF, parsed and validated into a
//! [`Robot`] — a tree of moving bodies (fixed joints merged), a table of numeric
//! parameters, and the coordinates in FXT's order.
//!
//! Reading goes: the manifest (`manifest`), the link tree (`tree`: names, one root, no
//! cycles, depth-first order), then depth-first over the links (`merge`): each joint's
//! origin, motion, axis and limits (`joints`), each link's inertial (`links`), movable
//! joints starting bodies and fixed joints merging links into them; numbers become
//! parameters or structural rotations (`params`) and are checked as they are read
//! (`validate`); finally the plane of a planar model is found (`planar`).
//!
//! Conventions (shared with the numeric reference in `fxt-verify`):
//! - The URDF root link is the spacecraft base and carries no joint (SPART's convention).
//! - Coordinates: base coordinates first, then movable joints depth-first from the root,
//!   children of a link in the order their joints appear in the file.
//! - Rotations (`rpy`, `axis`) are *structural*: they decide which products vanish and
//!   whether the model is planar, so they are folded in at generation time. Every other
//!   number (masses, centres of mass, inertia components, joint offsets) is a
//!   [`Param`]: a field of the generated `Params` struct.

mod joints;
mod links;
mod manifest;
mod merge;
mod names;
mod params;
mod planar;
mod tree;
mod validate;

pub use names::{module_ident, sanitize};
pub use validate::{MAX_ANGLE, MAX_GRAVITY, MAX_INERTIA, MAX_LENGTH, MAX_MASS};

use crate::error::{Error, Result};
use crate::linalg::{self, Mat3, Vec3};
use serde::Deserialize;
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

/// Index into [`Robot::params`].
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

/// A validated model, ready for derivation: the robot's tree of moving bodies, its
/// parameters and coordinates. The generated `Model` struct, the user-facing dynamics, is
/// emitted from it.
#[derive(Clone, Debug)]
pub struct Robot {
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
    /// Effort limit of an actuated base attitude (N·m; manifest `[effort]`), which no
    /// URDF joint carries.
    pub base_effort: Option<f64>,
}

fn sha256_hex(parts: &[&[u8]]) -> String {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for p in parts {
        h.update(p);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

impl Robot {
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

    /// Kind and `<limit>` of each coordinate, in [`Robot::coordinate_names`] order (a
    /// planar base attitude is an unlimited angle).
    pub fn coordinate_limits(&self) -> Vec<(JointKind, JointLimits)> {
        let mut out = Vec::new();
        if let Base::FreeFloating {
            attitude: Attitude::Actuated,
        } = self.base
        {
            out.push((
                JointKind::Revolute,
                JointLimits {
                    effort: self.base_effort,
                    ..JointLimits::default()
                },
            ));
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
pub fn load(manifest_path: impl AsRef<Path>) -> Result<Robot> {
    let manifest_path = manifest_path.as_ref().to_path_buf();
    let manifest = manifest::Manifest::read(&manifest_path)?;
    let urdf_path = manifest.urdf_path;
    let urdf_text = std::fs::read_to_string(&urdf_path).map_err(|source| Error::Io {
        path: urdf_path.clone(),
        source,
    })?;
    let name = manifest_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".into());
    let mut model = from_urdf_str_with(
        &name,
        &urdf_text,
        &urdf_path,
        manifest.base,
        manifest.angle_tolerance,
    )?;
    model.strategy = manifest.strategy;
    apply_efforts(&mut model, &manifest.effort, &manifest_path)?;
    model.source_sha256 = sha256_hex(&[manifest.text.as_bytes(), urdf_text.as_bytes()]);
    model.manifest_path = manifest_path.clone();
    model.inputs = vec![manifest_path, urdf_path];
    Ok(model)
}

/// The manifest's `[effort]` limits, by coordinate name, onto `model`.
fn apply_efforts(model: &mut Robot, effort: &[(String, f64)], manifest: &Path) -> Result<()> {
    let names = model.coordinate_names();
    for (name, v) in effort {
        let Some(k) = names.iter().position(|n| n == name) else {
            return Err(Error::Manifest {
                path: manifest.to_path_buf(),
                message: format!(
                    "key `effort.{name:?}`: no coordinate of that name; the coordinates are: {}",
                    names.join(", ")
                ),
            });
        };
        let base_coords = names.len() - model.joint_count();
        if k < base_coords {
            model.base_effort = Some(*v);
        } else if let Some(j) = model.bodies[k - base_coords + 1].joint.as_mut() {
            j.limits.effort = Some(*v);
        }
    }
    Ok(())
}

/// Parse and validate a URDF given as text. `path` is used in messages only.
pub fn from_urdf_str(name: &str, text: &str, path: &Path, base: Base) -> Result<Robot> {
    from_urdf_str_with(name, text, path, base, linalg::DEFAULT_ANGLE_TOLERANCE)
}

/// [`from_urdf_str`] with `rpy` angles snapped to multiples of π/2 within `tol` rad.
pub fn from_urdf_str_with(
    name: &str,
    text: &str,
    path: &Path,
    base: Base,
    tol: f64,
) -> Result<Robot> {
    let with_inertial = links::with_inertial(text, path)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| Error::UrdfSyntax {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let tree = tree::LinkTree::new(&robot, path)?;
    let merge::Bodies {
        bodies,
        params,
        snapped,
    } = merge::bodies(&robot, &tree, &with_inertial, base, tol, path)?;
    let mut model = Robot {
        name: name.to_string(),
        module: module_ident(name),
        manifest_path: PathBuf::new(),
        urdf_path: path.to_path_buf(),
        robot_name: robot.name.clone(),
        base,
        bodies,
        params,
        planar: None,
        strategy: StrategyChoice::Auto,
        angle_tolerance: tol,
        snapped_angles: snapped,
        inputs: vec![path.to_path_buf()],
        source_sha256: sha256_hex(&[text.as_bytes()]),
        base_effort: None,
    };
    model.planar = planar::detect_plane(&model);
    validate::body_masses(&model, path)?;
    if model.joint_count() == 0 {
        return Err(validate::model_error(
            path,
            "robot",
            "has no movable joint: there is nothing to control",
        ));
    }
    Ok(model)
}
