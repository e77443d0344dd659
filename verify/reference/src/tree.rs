//! URDF → kinematic tree (plain `f64` constants), and planar detection.

use std::collections::HashMap;

use nalgebra::{Matrix3, Vector3};
use urdf_rs::JointType;

use super::error::ReferenceError;
use super::kinematics::{forward_kinematics, rpy_matrix};

/// How a body moves relative to its parent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Motion {
    /// The root (spacecraft base) or a fixed joint.
    Fixed,
    /// Revolute or continuous: rotation about the joint axis.
    Revolute,
    /// Translation along the joint axis.
    Prismatic,
}

/// One link, with the joint that attaches it to its parent.
#[derive(Debug, Clone)]
pub(crate) struct Body {
    /// The link name.
    pub name: String,
    /// The name of the joint to the parent; `None` for the root.
    pub joint_name: Option<String>,
    /// The parent body (index into [`Tree::bodies`]); `None` for the root.
    pub parent: Option<usize>,
    /// The joint's motion.
    pub motion: Motion,
    /// The movable coordinate of this body's joint (index into the joint coordinates).
    pub coord: Option<usize>,
    /// Joint origin: rotation parent frame → joint frame.
    pub origin_rot: Matrix3<f64>,
    /// Joint origin: position of the joint frame in the parent frame.
    pub origin_pos: Vector3<f64>,
    /// Unit joint axis in the joint (= child link) frame; zero for fixed joints.
    pub axis: Vector3<f64>,
    /// Link mass.
    pub mass: f64,
    /// COM in the link frame.
    pub com: Vector3<f64>,
    /// Inertia about the COM, in link-frame axes (the inertial `rpy` already applied).
    pub inertia: Matrix3<f64>,
    /// Movable coordinates on the path root → this body (this body's own included), in order.
    pub path_coords: Vec<usize>,
}

/// The whole tree, bodies in depth-first pre-order (parents before children).
#[derive(Debug, Clone)]
pub(crate) struct Tree {
    /// Name of the URDF source for messages.
    pub src: String,
    /// `bodies[0]` is the root (base).
    pub bodies: Vec<Body>,
    /// Movable joint names, in coordinate order.
    pub joint_names: Vec<String>,
    /// Body of each movable coordinate.
    pub coord_body: Vec<usize>,
}

impl Tree {
    /// Number of movable joints.
    pub fn n_joints(&self) -> usize {
        self.joint_names.len()
    }

    /// Name of the root link.
    pub fn base_name(&self) -> &str {
        &self.bodies[0].name
    }

    /// Total mass.
    pub fn total_mass(&self) -> f64 {
        self.bodies.iter().map(|b| b.mass).sum()
    }
}

fn finite(src: &str, element: &str, attribute: &str, v: f64) -> Result<f64, ReferenceError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ReferenceError::NonFinite {
            src: src.to_owned(),
            element: element.to_owned(),
            attribute: attribute.to_owned(),
            value: v,
        })
    }
}

fn finite3(
    src: &str,
    element: &str,
    attribute: &str,
    v: &[f64; 3],
) -> Result<Vector3<f64>, ReferenceError> {
    for &x in v {
        finite(src, element, attribute, x)?;
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

fn joint_type_name(t: &JointType) -> &'static str {
    match t {
        JointType::Revolute => "revolute",
        JointType::Continuous => "continuous",
        JointType::Prismatic => "prismatic",
        JointType::Fixed => "fixed",
        JointType::Floating => "floating",
        JointType::Planar => "planar",
        JointType::Spherical => "spherical",
    }
}

/// The links by name, the joints leaving each link (file order) and the root link.
struct Links<'a> {
    index: HashMap<&'a str, usize>,
    children: Vec<Vec<usize>>,
    root: usize,
}

/// The connectivity of `robot`: unique names, known links, one parent per link, one root.
fn links<'a>(robot: &'a urdf_rs::Robot, src: &str) -> Result<Links<'a>, ReferenceError> {
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(ReferenceError::DuplicateLink {
                src: src.into(),
                link: l.name.clone(),
            });
        }
    }
    let mut joint_seen: HashMap<&str, ()> = HashMap::new();
    // parent joint of each link; children (joint indices) of each link in file order
    let mut parent_joint: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        if joint_seen.insert(j.name.as_str(), ()).is_some() {
            return Err(ReferenceError::DuplicateJoint {
                src: src.into(),
                joint: j.name.clone(),
            });
        }
        let lookup = |role: &'static str, name: &str| {
            link_index
                .get(name)
                .copied()
                .ok_or_else(|| ReferenceError::UnknownLink {
                    src: src.into(),
                    joint: j.name.clone(),
                    role,
                    link: name.to_owned(),
                })
        };
        let p = lookup("parent", &j.parent.link)?;
        let c = lookup("child", &j.child.link)?;
        parent_joint[c].push(ji);
        children[p].push(ji);
    }
    for (li, pj) in parent_joint.iter().enumerate() {
        if pj.len() > 1 {
            return Err(ReferenceError::MultipleParents {
                src: src.into(),
                link: robot.links[li].name.clone(),
                joints: pj.iter().map(|&k| robot.joints[k].name.clone()).collect(),
            });
        }
    }
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent_joint[i].is_empty())
        .collect();
    if roots.len() != 1 {
        return Err(ReferenceError::Root {
            src: src.into(),
            roots: roots.iter().map(|&i| robot.links[i].name.clone()).collect(),
        });
    }
    Ok(Links {
        index: link_index,
        children,
        root: roots[0],
    })
}

/// The motion, origin and unit axis of `joint` on `body`; the axis for a movable joint,
/// `None` for a fixed one.
fn attach_joint(
    body: &mut Body,
    joint: &urdf_rs::Joint,
    src: &str,
) -> Result<Option<Vector3<f64>>, ReferenceError> {
    let el = format!("<joint name=\"{}\">", joint.name);
    body.motion = match joint.joint_type {
        JointType::Revolute | JointType::Continuous => Motion::Revolute,
        JointType::Prismatic => Motion::Prismatic,
        JointType::Fixed => Motion::Fixed,
        ref other => {
            return Err(ReferenceError::UnsupportedJoint {
                src: src.into(),
                joint: joint.name.clone(),
                kind: joint_type_name(other).to_owned(),
            })
        }
    };
    let xyz = finite3(src, &el, "origin xyz", &joint.origin.xyz.0)?;
    let rpy = finite3(src, &el, "origin rpy", &joint.origin.rpy.0)?;
    body.origin_pos = xyz;
    body.origin_rot = rpy_matrix(rpy[0], rpy[1], rpy[2]);
    if body.motion == Motion::Fixed {
        return Ok(None);
    }
    let axis = finite3(src, &el, "axis xyz", &joint.axis.xyz.0)?;
    let norm = axis.norm();
    if norm == 0.0 {
        return Err(ReferenceError::ZeroAxis {
            src: src.into(),
            joint: joint.name.clone(),
            axis: joint.axis.xyz.0,
        });
    }
    Ok(Some(axis / norm))
}

/// Builds the tree from a parsed URDF.
pub(crate) fn build_tree(robot: &urdf_rs::Robot, src: &str) -> Result<Tree, ReferenceError> {
    if robot.links.is_empty() {
        return Err(ReferenceError::NoLinks { src: src.into() });
    }
    let Links {
        index: link_index,
        children,
        root,
    } = links(robot, src)?;

    // Depth-first pre-order; children in the order their joints appear in the file.
    let mut bodies: Vec<Body> = Vec::with_capacity(robot.links.len());
    let mut joint_names = Vec::new();
    let mut coord_body = Vec::new();
    let mut visited = vec![false; robot.links.len()];
    // stack of (link index, parent body index, joint index)
    let mut stack: Vec<(usize, Option<usize>, Option<usize>)> = vec![(root, None, None)];
    while let Some((li, parent, ji)) = stack.pop() {
        visited[li] = true;
        let link = &robot.links[li];
        let body_index = bodies.len();
        let mut body = link_body(link, src)?;
        body.parent = parent;
        body.joint_name = ji.map(|ji| robot.joints[ji].name.clone());
        if let (Some(ji), Some(pb)) = (ji, parent) {
            body.path_coords = bodies[pb].path_coords.clone();
            if let Some(axis) = attach_joint(&mut body, &robot.joints[ji], src)? {
                body.axis = axis;
                let coord = joint_names.len();
                joint_names.push(robot.joints[ji].name.clone());
                coord_body.push(body_index);
                body.coord = Some(coord);
                body.path_coords.push(coord);
            }
        }
        bodies.push(body);
        for &cj in children[li].iter().rev() {
            let child = link_index[robot.joints[cj].child.link.as_str()];
            stack.push((child, Some(body_index), Some(cj)));
        }
    }
    let unreachable: Vec<String> = (0..robot.links.len())
        .filter(|&i| !visited[i])
        .map(|i| robot.links[i].name.clone())
        .collect();
    if !unreachable.is_empty() {
        return Err(ReferenceError::Unreachable {
            src: src.into(),
            root: robot.links[root].name.clone(),
            links: unreachable,
        });
    }
    Ok(Tree {
        src: src.to_owned(),
        bodies,
        joint_names,
        coord_body,
    })
}

/// A body from a link's `<inertial>`, with an identity fixed joint (filled in by the caller).
fn link_body(link: &urdf_rs::Link, src: &str) -> Result<Body, ReferenceError> {
    let el = format!("<link name=\"{}\"> <inertial>", link.name);
    let inertial = &link.inertial;
    let mass = finite(src, &el, "mass value", inertial.mass.value)?;
    if mass < 0.0 {
        return Err(ReferenceError::NegativeMass {
            src: src.into(),
            link: link.name.clone(),
            mass,
        });
    }
    let com = finite3(src, &el, "origin xyz", &inertial.origin.xyz.0)?;
    let rpy = finite3(src, &el, "origin rpy", &inertial.origin.rpy.0)?;
    let i = &inertial.inertia;
    for (name, v) in [
        ("inertia ixx", i.ixx),
        ("inertia ixy", i.ixy),
        ("inertia ixz", i.ixz),
        ("inertia iyy", i.iyy),
        ("inertia iyz", i.iyz),
        ("inertia izz", i.izz),
    ] {
        finite(src, &el, name, v)?;
    }
    let i_com = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    let r = rpy_matrix(rpy[0], rpy[1], rpy[2]);
    Ok(Body {
        name: link.name.clone(),
        joint_name: None,
        parent: None,
        motion: Motion::Fixed,
        coord: None,
        origin_rot: Matrix3::identity(),
        origin_pos: Vector3::zeros(),
        axis: Vector3::zeros(),
        mass,
        com,
        inertia: r * i_com * r.transpose(),
        path_coords: Vec::new(),
    })
}

/// The motion plane of a planar model, in the base frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Plane {
    /// Unit normal n̂ (axis of the first revolute joint, base frame, q = 0).
    pub n: Vector3<f64>,
    /// First in-plane unit vector.
    pub u: Vector3<f64>,
    /// Second in-plane unit vector, w = n̂ × u.
    pub w: Vector3<f64>,
}

/// Tolerance of the planar test.
pub(crate) const PLANAR_TOL: f64 = 1e-9;

/// Planar detection (see the module docs). `Err` carries the reason the model is not planar.
pub(crate) fn detect_plane(tree: &Tree) -> Result<Plane, String> {
    let q0 = vec![0.0_f64; tree.n_joints()];
    let kin = forward_kinematics(tree, &q0);
    let first = (0..tree.n_joints())
        .find(|&c| tree.bodies[tree.coord_body[c]].motion == Motion::Revolute)
        .ok_or_else(|| "it has no revolute or continuous joint".to_owned())?;
    let n = kin.axis[first];
    for c in 0..tree.n_joints() {
        let body = &tree.bodies[tree.coord_body[c]];
        let a = kin.axis[c];
        match body.motion {
            Motion::Revolute => {
                if a.cross(&n).norm() > PLANAR_TOL {
                    return Err(format!(
                        "revolute joint '{}' has axis [{}, {}, {}] (base frame, q = 0), not parallel to \
                         the plane normal [{}, {}, {}] of joint '{}'",
                        tree.joint_names[c], a.x, a.y, a.z, n.x, n.y, n.z, tree.joint_names[first]
                    ));
                }
            }
            Motion::Prismatic => {
                if a.dot(&n).abs() > PLANAR_TOL {
                    return Err(format!(
                        "prismatic joint '{}' has axis [{}, {}, {}] (base frame, q = 0), not \
                         perpendicular to the plane normal [{}, {}, {}]",
                        tree.joint_names[c], a.x, a.y, a.z, n.x, n.y, n.z
                    ));
                }
            }
            Motion::Fixed => unreachable!("movable coordinate on a fixed joint"),
        }
    }
    for (bi, body) in tree.bodies.iter().enumerate().skip(1) {
        let p = body.parent.expect("non-root body has a parent");
        let t = kin.rot[p] * body.origin_pos;
        let off = t.dot(&n);
        if off.abs() > PLANAR_TOL {
            return Err(format!(
                "joint '{}' (to link '{}') has origin translation [{}, {}, {}] (base frame) with \
                 component {} along the plane normal",
                body.joint_name.as_deref().unwrap_or("?"),
                tree.bodies[bi].name,
                t.x,
                t.y,
                t.z,
                off
            ));
        }
    }
    let xb = Vector3::x();
    let seed = if xb.dot(&n).abs() > 0.9 {
        Vector3::y()
    } else {
        xb
    };
    let u = (seed - n * seed.dot(&n)).normalize();
    let w = n.cross(&u);
    Ok(Plane { n, u, w })
}
