//! From links and joints to moving bodies: walking the link tree depth-first, every
//! movable joint starts a new body, and every link hung on a fixed joint is merged into
//! its parent's body as a [`Part`] placed by the fixed joints' composed origins.

use super::links::{self, Mounting};
use super::params::{ParamTable, Rotations};
use super::tree::LinkTree;
use super::{joints, Base, Body, MovableJoint, Offset, Param, Part};
use crate::error::Result;
use crate::linalg::{self, Mat3};
use std::collections::HashSet;
use std::path::Path;

/// Where a link's frame is: in which body, rotated and offset from the body frame.
#[derive(Clone)]
struct Placement {
    body: usize,
    rotation: Mat3,
    translation: Vec<Offset>,
}

/// The bodies of a model and what reading them produced.
pub(super) struct Bodies {
    /// In coordinate order: the base first, then one body per movable joint, depth-first.
    pub bodies: Vec<Body>,
    pub params: Vec<Param>,
    /// `rpy` angles the tolerance snapped: `(element, as written, used)`.
    pub snapped: Vec<(String, f64, f64)>,
}

/// Build the bodies of `robot` (whose tree is `tree`; `with_inertial` names the links
/// that have an `<inertial>`), with `rpy` angles snapped within `tolerance`.
pub(super) fn bodies(
    robot: &urdf_rs::Robot,
    tree: &LinkTree,
    with_inertial: &HashSet<String>,
    base: Base,
    tolerance: f64,
    path: &Path,
) -> Result<Bodies> {
    let mut params = ParamTable::default();
    let mut rotations = Rotations::new(tolerance);
    let mut placement: Vec<Option<Placement>> = vec![None; robot.links.len()];
    let mut bodies: Vec<Body> = Vec::new();
    // Does the link move? (false: rigidly attached to a fixed base)
    let mut moves = vec![false; robot.links.len()];
    for &l in &tree.order {
        let link = &robot.links[l];
        let here = match tree.parent[l] {
            None => {
                moves[l] = matches!(base, Base::FreeFloating { .. });
                bodies.push(Body {
                    name: link.name.clone(),
                    parent: None,
                    joint: None,
                    parts: Vec::new(),
                });
                Placement {
                    body: 0,
                    rotation: linalg::IDENTITY,
                    translation: Vec::new(),
                }
            }
            Some((ji, parent)) => {
                let j = &robot.joints[ji];
                moves[l] = moves[parent];
                let at_parent = placement[parent].clone().expect("parent placed");
                let origin = joints::origin(path, j, &mut params, &mut rotations)?;
                // The joint frame in the parent *body* frame.
                let mut translation = at_parent.translation;
                translation.push(Offset {
                    rotation: at_parent.rotation,
                    xyz: origin.xyz,
                });
                let rotation = linalg::mat_mul(&at_parent.rotation, &origin.rotation);
                match joints::motion(path, j)? {
                    None => Placement {
                        body: at_parent.body,
                        rotation,
                        translation,
                    },
                    Some(kind) => {
                        let axis = joints::unit_axis(path, j)?;
                        let limits = joints::limits(path, j)?;
                        moves[l] = true;
                        bodies.push(Body {
                            name: link.name.clone(),
                            parent: Some(at_parent.body),
                            joint: Some(MovableJoint {
                                name: j.name.clone(),
                                kind,
                                axis,
                                rotation,
                                translation,
                                limits,
                            }),
                            parts: Vec::new(),
                        });
                        Placement {
                            body: bodies.len() - 1,
                            rotation: linalg::IDENTITY,
                            translation: Vec::new(),
                        }
                    }
                }
            }
        };
        let mounting = Mounting {
            moves: moves[l],
            by_fixed_joint: tree.parent[l]
                .is_some_and(|(ji, _)| robot.joints[ji].joint_type == urdf_rs::JointType::Fixed),
        };
        let inertial = links::inertial(
            path,
            link,
            with_inertial.contains(&link.name),
            mounting,
            &mut params,
            &mut rotations,
        )?;
        bodies[here.body].parts.push(Part {
            link: link.name.clone(),
            rotation: here.rotation,
            translation: here.translation.clone(),
            inertial,
        });
        placement[l] = Some(here);
    }
    Ok(Bodies {
        bodies,
        params: params.params,
        snapped: rotations.snapped,
    })
}
