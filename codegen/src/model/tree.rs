//! The link tree of a URDF: unique names, one parent joint per link, a single root (the
//! base), no cycles, and the depth-first order in which coordinates are numbered.

use super::validate::model_error;
use crate::error::Result;
use std::collections::HashMap;
use std::path::Path;

/// The tree structure of `robot.links` and `robot.joints`, by index.
pub(super) struct LinkTree {
    /// For each link: `(its parent joint, the parent link)`; `None` for the root.
    pub parent: Vec<Option<(usize, usize)>>,
    /// Links depth-first from the root, children in the order their joints appear.
    pub order: Vec<usize>,
}

impl LinkTree {
    /// Check the names and the topology of `robot`.
    pub fn new(robot: &urdf_rs::Robot, path: &Path) -> Result<Self> {
        let link_index = link_index(robot, path)?;
        unique_joint_names(robot, path)?;
        let n = robot.links.len();
        let mut parent: Vec<Option<(usize, usize)>> = vec![None; n];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (ji, j) in robot.joints.iter().enumerate() {
            let el = format!("joint \"{}\"", j.name);
            let link = |role: &str, name: &str| {
                link_index.get(name).copied().ok_or_else(|| {
                    model_error(
                        path,
                        el.clone(),
                        format!("{role} link \"{name}\" does not exist"),
                    )
                })
            };
            let p = link("parent", &j.parent.link)?;
            let child = link("child", &j.child.link)?;
            if let Some((other, _)) = parent[child] {
                return Err(model_error(
                    path,
                    el,
                    format!(
                        "child link \"{}\" already has parent joint \"{}\" (not a tree)",
                        j.child.link, robot.joints[other].name
                    ),
                ));
            }
            parent[child] = Some((ji, p));
            children[p].push(child);
        }
        let root = single_root(robot, &parent, path)?;
        // Depth-first order; detects cycles not reachable from the root.
        let mut order = Vec::new();
        let mut stack = vec![root];
        let mut seen = vec![false; n];
        while let Some(l) = stack.pop() {
            seen[l] = true;
            order.push(l);
            stack.extend(children[l].iter().rev());
        }
        if let Some(l) = (0..n).find(|&l| !seen[l]) {
            return Err(model_error(
                path,
                format!("link \"{}\"", robot.links[l].name),
                "is not connected to the base: its joints form a cycle",
            ));
        }
        Ok(LinkTree { parent, order })
    }
}

/// Link name → index; names must be non-empty and unique, and there must be a link.
fn link_index(robot: &urdf_rs::Robot, path: &Path) -> Result<HashMap<String, usize>> {
    let mut index = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if l.name.is_empty() {
            return Err(model_error(
                path,
                format!("link #{}", i + 1),
                "has an empty name",
            ));
        }
        if index.insert(l.name.clone(), i).is_some() {
            return Err(model_error(
                path,
                format!("link \"{}\"", l.name),
                "duplicate link name",
            ));
        }
    }
    if robot.links.is_empty() {
        return Err(model_error(path, "robot", "has no <link>"));
    }
    Ok(index)
}

fn unique_joint_names(robot: &urdf_rs::Robot, path: &Path) -> Result<()> {
    let mut names = std::collections::HashSet::new();
    for j in &robot.joints {
        if !names.insert(j.name.as_str()) {
            return Err(model_error(
                path,
                format!("joint \"{}\"", j.name),
                "duplicate joint name",
            ));
        }
    }
    Ok(())
}

/// The only link without a parent joint: the base.
fn single_root(
    robot: &urdf_rs::Robot,
    parent: &[Option<(usize, usize)>],
    path: &Path,
) -> Result<usize> {
    let roots: Vec<usize> = (0..robot.links.len())
        .filter(|&i| parent[i].is_none())
        .collect();
    match roots[..] {
        [root] => Ok(root),
        [] => Err(model_error(
            path,
            "robot",
            "has no root link: the joints form a cycle",
        )),
        _ => {
            let names: Vec<_> = roots
                .iter()
                .map(|&i| format!("\"{}\"", robot.links[i].name))
                .collect();
            Err(model_error(
                path,
                "robot",
                format!(
                    "has {} root links ({}); the base must be the only link without a parent joint",
                    roots.len(),
                    names.join(", ")
                ),
            ))
        }
    }
}
