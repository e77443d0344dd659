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
    let mut walk = Walk {
        robot,
        path,
        params: ParamTable::default(),
        rotations: Rotations::new(tolerance),
        placement: vec![None; robot.links.len()],
        moves: vec![false; robot.links.len()],
        bodies: Vec::new(),
    };
    for &l in &tree.order {
        let here = match tree.parent[l] {
            None => walk.root(l, base),
            Some((joint, parent)) => walk.child(l, joint, parent)?,
        };
        let mounting = Mounting {
            moves: walk.moves[l],
            by_fixed_joint: tree.parent[l].is_some_and(|(joint, _)| {
                robot.joints[joint].joint_type == urdf_rs::JointType::Fixed
            }),
        };
        walk.attach(
            l,
            here,
            mounting,
            with_inertial.contains(&robot.links[l].name),
        )?;
    }
    Ok(Bodies {
        bodies: walk.bodies,
        params: walk.params.params,
        snapped: walk.rotations.snapped,
    })
}

/// The state of the depth-first walk over the links.
struct Walk<'a> {
    robot: &'a urdf_rs::Robot,
    path: &'a Path,
    params: ParamTable,
    rotations: Rotations,
    /// Where each link visited so far is.
    placement: Vec<Option<Placement>>,
    /// Does the link move? (false: rigidly attached to a fixed base)
    moves: Vec<bool>,
    bodies: Vec<Body>,
}

impl Walk<'_> {
    /// The root link: the base body, moving if the base is free-floating.
    fn root(&mut self, l: usize, base: Base) -> Placement {
        self.moves[l] = matches!(base, Base::FreeFloating { .. });
        self.bodies.push(Body {
            name: self.robot.links[l].name.clone(),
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

    /// Link `l`, hung on `joint` below link `parent`: a new body for a movable joint, or a
    /// place in the parent's body for a fixed one.
    fn child(&mut self, l: usize, joint: usize, parent: usize) -> Result<Placement> {
        let (path, j) = (self.path, &self.robot.joints[joint]);
        self.moves[l] = self.moves[parent];
        let at_parent = self.placement[parent].clone().expect("parent placed");
        let origin = joints::origin(path, j, &mut self.params, &mut self.rotations)?;
        // The joint frame in the parent *body* frame.
        let mut translation = at_parent.translation;
        translation.push(Offset {
            rotation: at_parent.rotation,
            xyz: origin.xyz,
        });
        let rotation = linalg::mat_mul(&at_parent.rotation, &origin.rotation);
        let Some(kind) = joints::motion(path, j)? else {
            return Ok(Placement {
                body: at_parent.body,
                rotation,
                translation,
            });
        };
        let axis = joints::unit_axis(path, j)?;
        let limits = joints::limits(path, j)?;
        self.moves[l] = true;
        self.bodies.push(Body {
            name: self.robot.links[l].name.clone(),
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
        Ok(Placement {
            body: self.bodies.len() - 1,
            rotation: linalg::IDENTITY,
            translation: Vec::new(),
        })
    }

    /// Add link `l` at `here` as a part of its body, with its inertial.
    fn attach(
        &mut self,
        l: usize,
        here: Placement,
        mounting: Mounting,
        has_inertial: bool,
    ) -> Result<()> {
        let link = &self.robot.links[l];
        let inertial = links::inertial(
            self.path,
            link,
            has_inertial,
            mounting,
            &mut self.params,
            &mut self.rotations,
        )?;
        self.bodies[here.body].parts.push(Part {
            link: link.name.clone(),
            rotation: here.rotation,
            translation: here.translation.clone(),
            inertial,
        });
        self.placement[l] = Some(here);
        Ok(())
    }
}
