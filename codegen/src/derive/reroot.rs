//! Re-rooting a free-floating tree at another body.
//!
//! With every base direction eliminated (spatial base, `attitude = "free"`), the reduced
//! model `H*(q)`, `C*(q, q̇)` does not depend on which body is called the base: the system
//! is a free tree of rigid bodies with zero momentum, and the joint angles are the same
//! coordinates whichever body the derivation starts from. The derivation works in the
//! frame of its root body, so its cost grows with the depth of the tree below that root:
//! every level composes one more rotation, and the recursions visit every
//! ancestor–descendant pair. A serial arm on a spacecraft is a chain whose deepest link is
//! `n` joints from the base; rooted at its middle link, no body is more than about `n/2`
//! joints away. [`crate::derive::derive`] derives both forms and keeps the one with fewer
//! operations (`docs/derivation.md`).
//!
//! The transformation is exact and structural (no numbers are rounded): writing a joint
//! as `F_child = F_parent · T(t, E) · R(a, q)` (origin offset, then the motion), the
//! reversed joint is `F_parent = F_child · R(−a, q) · T(t, E)⁻¹`. Each body on the path
//! from the new root to the old base gets a new frame, located at its joint towards the
//! root; its links and its other joints are re-expressed in it by the constant transform
//! `T(t, E)⁻¹`, which is a sum of parameter offsets like any URDF origin. The joint
//! coordinates keep their meaning and index (`q_k` of the reversed joint is still the
//! angle of the child relative to the parent in the URDF's sense).

use crate::linalg::{mat_mul, transpose, Mat3, IDENTITY};
use crate::model::{Body, MovableJoint, Offset, Part, Robot};

/// A constant frame transform `T(translation, rotation)`: `x ↦ rotation·x + translation`.
#[derive(Clone, Debug)]
pub(crate) struct Transform {
    pub rotation: Mat3,
    pub translation: Vec<Offset>,
}

impl Transform {
    fn identity() -> Self {
        Transform {
            rotation: IDENTITY,
            translation: Vec::new(),
        }
    }

    /// `self · T(t, r)`.
    fn then(&self, rotation: &Mat3, translation: &[Offset]) -> Transform {
        let mut t = self.translation.clone();
        t.extend(translation.iter().map(|o| Offset {
            rotation: mat_mul(&self.rotation, &o.rotation),
            xyz: o.xyz,
        }));
        Transform {
            rotation: mat_mul(&self.rotation, rotation),
            translation: t,
        }
    }

    /// `T(t, E)⁻¹ = T(−Eᵀ t, Eᵀ)`.
    fn inverse_of(rotation: &Mat3, translation: &[Offset]) -> Transform {
        let et = transpose(rotation);
        Transform {
            rotation: et,
            translation: translation
                .iter()
                .map(|o| {
                    let m = mat_mul(&et, &o.rotation);
                    Offset {
                        rotation: m.map(|row| row.map(|x| -x)),
                        xyz: o.xyz,
                    }
                })
                .collect(),
        }
    }
}

/// A model re-rooted at another body, and how to map its results back.
pub(crate) struct Rerooted {
    /// The same system with `bodies[0]` the new root (DFS order from it).
    pub model: Robot,
    /// `coord[k]` (k ≥ 1): the original joint coordinate that body `k`'s joint moves.
    pub coord: Vec<usize>,
    /// Index (in `model`) of the original base body.
    pub base_body: usize,
    /// The original base frame in that body's new frame.
    pub base_frame: Transform,
    /// Indices (in `model`) of the original leaf bodies, in original order.
    pub leaves: Vec<usize>,
}

/// Depth sum `Σ_k depth(k)` of the tree when rooted at each body (the derivation's cost
/// grows with it); returns the body with the smallest sum (the original base on ties).
pub(crate) fn centre(model: &Robot) -> usize {
    let nb = model.bodies.len();
    let adj = adjacency(model);
    let mut best = (usize::MAX, 0);
    for r in 0..nb {
        let mut depth = vec![usize::MAX; nb];
        depth[r] = 0;
        let mut stack = vec![r];
        let mut sum = 0;
        while let Some(b) = stack.pop() {
            for &c in &adj[b] {
                if depth[c] == usize::MAX {
                    depth[c] = depth[b] + 1;
                    sum += depth[c];
                    stack.push(c);
                }
            }
        }
        if sum < best.0 {
            best = (sum, r);
        }
    }
    best.1
}

/// Bodies without children (in `model`'s order).
pub(crate) fn leaves(model: &Robot) -> Vec<usize> {
    (1..model.bodies.len())
        .filter(|&k| !model.bodies.iter().any(|b| b.parent == Some(k)))
        .collect()
}

fn adjacency(model: &Robot) -> Vec<Vec<usize>> {
    let nb = model.bodies.len();
    let mut adj = vec![Vec::new(); nb];
    for (k, b) in model.bodies.iter().enumerate() {
        if let Some(p) = b.parent {
            adj[p].push(k);
            adj[k].push(p);
        }
    }
    for a in &mut adj {
        a.sort_unstable();
    }
    adj
}

/// Re-root `model` (a free-floating tree) at body `root`.
pub(crate) fn reroot(model: &Robot, root: usize) -> Rerooted {
    let nb = model.bodies.len();
    let toward_root = path_to_root(model, root);
    // `offset[b]`: the original frame of body b in its new frame (identity off the path).
    let offset: Vec<Transform> = (0..nb)
        .map(|b| match toward_root[b] {
            Some(n) => {
                let j = model.bodies[n].joint.as_ref().expect("joint");
                Transform::inverse_of(&j.rotation, &j.translation)
            }
            None => Transform::identity(),
        })
        .collect();
    // New parent and joint of every body (old indices); none for the root.
    let links: Vec<Option<NewLink>> = (0..nb)
        .map(|b| (b != root).then(|| new_link(model, b, &toward_root, &offset)))
        .collect();
    let order = depth_first(root, &links);
    let mut new_index = vec![0; nb];
    for (k, &b) in order.iter().enumerate() {
        new_index[b] = k;
    }
    let mut coord = vec![usize::MAX; nb];
    let new_bodies: Vec<Body> = order
        .iter()
        .enumerate()
        .map(|(k, &b)| {
            let link = links[b].as_ref();
            if let Some(l) = link {
                coord[k] = l.coordinate;
            }
            Body {
                name: model.bodies[b].name.clone(),
                parent: link.map(|l| new_index[l.parent]),
                joint: link.map(|l| l.joint.clone()),
                parts: reframed_parts(&model.bodies[b], &offset[b]),
            }
        })
        .collect();
    let leaves = leaves(model).into_iter().map(|k| new_index[k]).collect();
    let mut rerooted = model.clone();
    rerooted.bodies = new_bodies;
    Rerooted {
        model: rerooted,
        coord,
        base_body: new_index[0],
        base_frame: offset[0].clone(),
        leaves,
    }
}

/// `toward_root[b]`: for each body on the path from `root` up to the original base
/// (except `root`), the path body below it, towards `root`; `None` off the path.
fn path_to_root(model: &Robot, root: usize) -> Vec<Option<usize>> {
    let mut toward_root = vec![None; model.bodies.len()];
    let mut b = root;
    while let Some(p) = model.bodies[b].parent {
        toward_root[p] = Some(b);
        b = p;
    }
    toward_root
}

/// A body's parent (old index), its joint to it, and the original coordinate the joint
/// moves, in the re-rooted tree.
struct NewLink {
    parent: usize,
    joint: MovableJoint,
    coordinate: usize,
}

/// Body `b`'s link to its new parent, in the tree rooted where the `toward_root` path
/// ends: on the path, the reversed joint to the path body below it; elsewhere its own joint,
/// re-expressed in its parent's new frame.
fn new_link(
    model: &Robot,
    b: usize,
    toward_root: &[Option<usize>],
    offset: &[Transform],
) -> NewLink {
    let bodies = &model.bodies;
    if let Some(n) = toward_root[b] {
        // Reversed joint: F_b = F'_n · O_n · R(−a, q) · O_b.
        let j = bodies[n].joint.as_ref().expect("joint");
        let origin = &offset[n];
        NewLink {
            parent: n,
            joint: MovableJoint {
                name: j.name.clone(),
                kind: j.kind,
                axis: j.axis.map(|x| -x),
                rotation: origin.rotation,
                translation: origin.translation.clone(),
                limits: j.limits,
            },
            coordinate: n - 1,
        }
    } else {
        let p = bodies[b].parent.expect("parent");
        let j = bodies[b].joint.as_ref().expect("joint");
        let origin = offset[p].then(&j.rotation, &j.translation);
        NewLink {
            parent: p,
            joint: MovableJoint {
                name: j.name.clone(),
                kind: j.kind,
                axis: j.axis,
                rotation: origin.rotation,
                translation: origin.translation,
                limits: j.limits,
            },
            coordinate: b - 1,
        }
    }
}

/// The bodies in depth-first order from `root` over the new parent links (children in
/// original index order).
fn depth_first(root: usize, links: &[Option<NewLink>]) -> Vec<usize> {
    let nb = links.len();
    let mut children = vec![Vec::new(); nb];
    for (b, link) in links.iter().enumerate() {
        if let Some(l) = link {
            children[l.parent].push(b);
        }
    }
    let mut order = Vec::with_capacity(nb);
    let mut stack = vec![root];
    while let Some(b) = stack.pop() {
        order.push(b);
        for &c in children[b].iter().rev() {
            stack.push(c);
        }
    }
    order
}

/// The links of `body` re-expressed in its new frame, `o` being its original frame there.
fn reframed_parts(body: &Body, o: &Transform) -> Vec<Part> {
    body.parts
        .iter()
        .map(|p| {
            let t = o.then(&p.rotation, &p.translation);
            Part {
                link: p.link.clone(),
                rotation: t.rotation,
                translation: t.translation,
                inertial: p.inertial.clone(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::derive::{derive_rooted, Derivation, Mode};
    use crate::expr::{Env, Id};
    use crate::model::{from_urdf_str, Attitude, Base};

    /// A branched tree on a free-floating base: a 3-joint chain (revolute, prismatic,
    /// revolute) with a 2-joint branch off its second link, general joint origins, and
    /// links merged through a fixed joint.
    const TREE: &str = r#"<?xml version="1.0"?>
<robot name="tree">
  <link name="base"><inertial><origin xyz="0.1 -0.05 0.02" rpy="0.1 0.2 -0.3"/><mass value="60"/><inertia ixx="9" ixy="0.3" ixz="-0.2" iyy="11" iyz="0.1" izz="10"/></inertial></link>
  <link name="a1"><inertial><origin xyz="0 0.05 0.2" rpy="0 0.4 0"/><mass value="5"/><inertia ixx="0.3" ixy="0.01" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial></link>
  <link name="a2"><inertial><origin xyz="0.3 0 0.02" rpy="0.3 0 0.1"/><mass value="4"/><inertia ixx="0.2" ixy="0" ixz="0.02" iyy="0.3" iyz="0" izz="0.2"/></inertial></link>
  <link name="a2_tool"><inertial><origin xyz="0.05 0.05 0" rpy="0 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial></link>
  <link name="a3"><inertial><origin xyz="0.1 0.02 0.2" rpy="0 0 0"/><mass value="3"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.15" iyz="0.01" izz="0.12"/></inertial></link>
  <link name="b1"><inertial><origin xyz="0 0.2 0" rpy="0 0 0"/><mass value="2"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="0.06"/></inertial></link>
  <link name="b2"><inertial><origin xyz="0.1 0.1 0" rpy="0.2 0 0"/><mass value="1.5"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.04"/></inertial></link>
  <joint name="ja1" type="revolute"><parent link="base"/><child link="a1"/><origin xyz="0.5 0 0.3" rpy="0.2 -0.5 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="ja2" type="prismatic"><parent link="a1"/><child link="a2"/><origin xyz="0 0.1 0.4" rpy="-0.3 0 0.7"/><axis xyz="0.6 0 0.8"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="tool" type="fixed"><parent link="a2"/><child link="a2_tool"/><origin xyz="0.2 0 0" rpy="0 0.3 0"/></joint>
  <joint name="ja3" type="revolute"><parent link="a2"/><child link="a3"/><origin xyz="0.6 0 0" rpy="0.4 0.1 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="jb1" type="revolute"><parent link="a2"/><child link="b1"/><origin xyz="0.1 0.3 0" rpy="0 0 0.5"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="jb2" type="revolute"><parent link="b1"/><child link="b2"/><origin xyz="0 0.4 0.1" rpy="0.1 0.2 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>"#;

    fn tree() -> Robot {
        from_urdf_str(
            "tree",
            TREE,
            std::path::Path::new("tree.urdf"),
            Base::FreeFloating {
                attitude: Attitude::Free,
            },
        )
        .unwrap()
    }

    /// Every output of the derivation, evaluated at one state.
    fn outputs(d: &Derivation, params: &[f64], x: &[[f64; 5]; 4]) -> Vec<f64> {
        let mut roots: Vec<Id> = d.mass.iter().flatten().copied().collect();
        roots.extend(d.coriolis.iter().flatten());
        roots.extend(&d.inverse);
        roots.extend(&d.forward);
        let (w, v) = d.base_twist.expect("base twist");
        roots.extend(w.iter().chain(v.iter()));
        for (_, rows) in &d.leaf_jacobians {
            roots.extend(rows.iter().flatten());
        }
        let env = Env {
            params,
            q: &x[0],
            qd: &x[1],
            qdd: &x[2],
            tau: &x[3],
        };
        d.graph.evaluate(&roots, &env)
    }

    /// Rooting the derivation at any body gives the same H, C, inverse and forward
    /// dynamics, base twist and generalized Jacobians (in the user's coordinate order and
    /// the original base frame) as rooting it at the base, for both modes.
    #[test]
    fn every_root_gives_the_same_dynamics() {
        let model = tree();
        assert_eq!(model.bodies.len(), 6);
        let params = model.default_values();
        let states = [
            [
                [0.3, -0.2, 0.7, 1.1, -0.4],
                [0.5, -1.0, 0.3, 0.8, -0.6],
                [0.2, 0.1, -0.3, 0.4, 0.9],
                [1.0, -2.0, 0.5, 0.3, -0.7],
            ],
            [
                [-1.2, 0.4, -0.9, 2.0, 0.6],
                [-0.3, 0.2, 1.4, -0.5, 0.1],
                [0.0, 0.5, 0.2, -0.1, 0.3],
                [-0.4, 0.6, 0.2, 1.5, 0.8],
            ],
        ];
        for mode in [Mode::Specialized, Mode::Parametric] {
            let base = derive_rooted(&model, mode, None).unwrap();
            for root in 1..model.bodies.len() {
                let rr = reroot(&model, root);
                assert_eq!(rr.model.bodies[0].name, model.bodies[root].name);
                let alt = derive_rooted(&rr.model, mode, Some(&rr)).unwrap();
                assert_eq!(alt.root.as_deref(), Some(model.bodies[root].name.as_str()));
                let names = |d: &Derivation| -> Vec<String> {
                    d.leaf_jacobians.iter().map(|(n, _)| n.clone()).collect()
                };
                assert_eq!(names(&alt), names(&base));
                for x in &states {
                    let (a, b) = (outputs(&base, &params, x), outputs(&alt, &params, x));
                    assert_eq!(a.len(), b.len());
                    for (k, (u, v)) in a.iter().zip(&b).enumerate() {
                        assert!(
                            (u - v).abs() <= 1e-10 * (1.0 + u.abs()),
                            "{mode:?}, root {}: output {k}: {u} vs {v}",
                            model.bodies[root].name
                        );
                    }
                }
            }
        }
    }

    /// The centre of a chain is its middle body; of a symmetric two-arm tree, the base.
    #[test]
    fn centre_minimises_the_depth_sum() {
        let model = tree();
        // Bodies: base, a1, a2 (with the branch), a3, b1, b2: a2 is 1–2 joints from all.
        assert_eq!(model.bodies[centre(&model)].name, "a2");
    }
}
