//! What the derivation passes share, split as in Pinocchio's model/data: [`Tree`] is the
//! structure (bodies, ancestry, which base directions are kept or eliminated, how
//! coordinates are numbered), computed once from the [`Robot`]; [`TreeData`] holds the
//! symbolic quantities computed once on the graph (parameters, base directions,
//! kinematics) that the later passes read.

use super::derivation::Mode;
use super::kinematics::{self, Kinematics};
use super::reroot::Rerooted;
use super::sym::{Sym, Twist};
use crate::error::{Error, Result};
use crate::expr::{Graph, Id};
use crate::model::{Attitude, Base, Robot};

/// The structure of the tree being derived (from `model.bodies[0]`, its root).
pub(super) struct Tree<'m> {
    pub model: &'m Robot,
    /// Base velocity directions kept as coordinates (the planar attitude when actuated).
    pub n_kept_base: usize,
    /// Base velocity directions eliminated by zero momentum (translations first).
    pub n_elim_base: usize,
    /// Reduced degrees of freedom: kept base directions, then joints.
    pub dof: usize,
    /// `coord[k]`: the coordinate moved by body k's joint (k ≥ 1), in the user's order.
    pub coord: Vec<usize>,
    /// The user's index of each reduced coordinate, in derivation order.
    pub user_index: Vec<usize>,
    /// `ancestors[b][a]`: body a is an ancestor of body b, or b itself.
    ancestors: Vec<Vec<bool>>,
}

impl<'m> Tree<'m> {
    /// The tree of `model`; with `rerooted`, `model` is a re-rooted copy whose joint
    /// coordinates map back to the original order.
    pub fn new(model: &'m Robot, rerooted: Option<&Rerooted>) -> Result<Self> {
        let nb = model.bodies.len();
        let (n_kept_base, n_elim_base) = match (model.base, &model.planar) {
            (Base::Fixed { .. }, _) => (0, 0),
            (Base::FreeFloating { attitude }, Some(_)) => match attitude {
                Attitude::Actuated => (1, 2),
                Attitude::Free => (0, 3),
            },
            (Base::FreeFloating { attitude }, None) => match attitude {
                Attitude::Actuated => return Err(spatial_actuated(model)),
                Attitude::Free => (0, 6),
            },
        };
        let dof = n_kept_base + nb - 1;
        let coord: Vec<usize> = match rerooted {
            Some(r) => r.coord.clone(),
            None => (0..nb)
                .map(|k| {
                    if k == 0 {
                        usize::MAX
                    } else {
                        n_kept_base + k - 1
                    }
                })
                .collect(),
        };
        let user_index: Vec<usize> = (0..n_kept_base).chain((1..nb).map(|k| coord[k])).collect();
        let mut ancestors: Vec<Vec<bool>> = vec![vec![false; nb]; nb];
        for b in 0..nb {
            let mut x = Some(b);
            while let Some(a) = x {
                ancestors[b][a] = true;
                x = model.bodies[a].parent;
            }
        }
        Ok(Tree {
            model,
            n_kept_base,
            n_elim_base,
            dof,
            coord,
            user_index,
            ancestors,
        })
    }

    /// Number of bodies, the root included.
    pub fn bodies(&self) -> usize {
        self.model.bodies.len()
    }

    /// All base velocity directions, kept and eliminated.
    pub fn n_base(&self) -> usize {
        self.n_kept_base + self.n_elim_base
    }

    /// The parent body of body `k ≥ 1`.
    pub fn parent(&self, k: usize) -> usize {
        self.model.bodies[k]
            .parent
            .expect("a non-root body has a parent")
    }

    /// Body `a` is an ancestor of body `b`, or `b` itself.
    pub fn is_ancestor(&self, a: usize, b: usize) -> bool {
        self.ancestors[b][a]
    }

    /// The two bodies lie on one branch (one is an ancestor of the other).
    pub fn on_one_branch(&self, a: usize, b: usize) -> bool {
        self.is_ancestor(a, b) || self.is_ancestor(b, a)
    }

    /// Coordinates of the full system: every base direction, then the joints.
    pub fn n_full(&self) -> usize {
        self.n_base() + self.bodies() - 1
    }

    /// The body whose subtree full coordinate `x` moves (the root for a base direction).
    pub fn moved_body(&self, x: usize) -> usize {
        if x < self.n_base() {
            0
        } else {
            x - self.n_base() + 1
        }
    }

    /// Full coordinates kept in the reduced model: the kept base directions, then the
    /// joints.
    pub fn kept(&self) -> Vec<usize> {
        (0..self.n_kept_base)
            .chain(self.n_base()..self.n_full())
            .collect()
    }

    /// Full coordinates eliminated by zero momentum.
    pub fn eliminated(&self) -> Vec<usize> {
        (self.n_kept_base..self.n_base()).collect()
    }
}

/// The symbolic quantities every later pass reads.
pub(super) struct TreeData {
    /// The parameters as graph nodes (leaves, or the URDF's values as constants).
    pub par: Vec<Id>,
    /// The base velocity basis as unit twists fixed in the base: kept directions, then
    /// eliminated ones.
    pub base: Vec<Twist>,
    /// Kinematics for H, C and the velocity terms (with a fixed base, the root joints
    /// held at zero).
    pub kin: Kinematics,
    /// The true kinematics, for gravity, when it differs from `kin` (fixed base with
    /// gravity).
    pub gravity_kin: Option<Kinematics>,
}

impl TreeData {
    /// The parameters as `mode` has them, the base velocity basis and the kinematics of
    /// `tree`, on `graph`.
    pub fn new(graph: &mut Graph, tree: &Tree, mode: Mode) -> Self {
        let model = tree.model;
        let par: Vec<Id> = match mode {
            Mode::Parametric => (0..model.params.len()).map(|i| graph.param(i)).collect(),
            Mode::Specialized => model
                .params
                .iter()
                .map(|p| graph.constant(p.value))
                .collect(),
        };
        let mut s = Sym { g: graph };
        let base = kinematics::base_directions(&mut s, tree);
        let fixed_base = matches!(model.base, Base::Fixed { .. });
        let kin = kinematics::kinematics(&mut s, tree, &par, fixed_base);
        let gravity_kin = matches!(model.base, Base::Fixed { gravity: Some(_) })
            .then(|| kinematics::kinematics(&mut s, tree, &par, false));
        TreeData {
            par,
            base,
            kin,
            gravity_kin,
        }
    }

    /// The unit twist of full coordinate `x` (a base direction, or a joint's `S_k`).
    pub fn coordinate_twist(&self, x: usize) -> Twist {
        match x.checked_sub(self.base.len()) {
            None => self.base[x],
            Some(j) => self.kin.twist[j + 1],
        }
    }
}

fn spatial_actuated(model: &Robot) -> Error {
    Error::Derivation {
        path: model.manifest_path.clone(),
        message: format!(
            "manifest key `attitude` = \"actuated\" is not supported for the spatial model \"{}\": a spatial base attitude is not one coordinate (it needs a parametrisation such as a quaternion, and the Christoffel-symbol C of this crate is defined for true coordinates only). Use attitude = \"free\" (zero total momentum; the generalized inertia H* of SpaceDyn/SPART).",
            model.name
        ),
    }
}
