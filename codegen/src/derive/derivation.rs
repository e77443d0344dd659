//! What the derivation produces: the [`Derivation`] of one model (node ids on its graph),
//! in the [`Mode`] it was derived in, with the [`Strategy`] kept for `H`. Every pass reads
//! and fills these types; they depend on the expression graph only.

use crate::expr::{Graph, Id};

/// How parameters enter the expressions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Parameters are leaves `Param(i)`, read from a `Params` value at run time.
    Parametric,
    /// Parameters are the URDF's numbers, folded into constants.
    Specialized,
}

/// The derived dynamics of one model, as node ids on its graph: what the generated code
/// evaluates (the generated `Model` and `Specialized` implement the runtime's
/// `fxt_control::Dynamics` trait with it).
pub struct Derivation {
    pub graph: Graph,
    pub dof: usize,
    /// `H` row-major, `n × n` (symmetric: `h[i][j] == h[j][i]` as node ids).
    pub mass: Vec<Vec<Id>>,
    /// `C` row-major.
    pub coriolis: Vec<Vec<Id>>,
    /// `g(q)`.
    pub gravity: Vec<Id>,
    /// `H q̈ + C q̇ + g` (uses `Qdd` leaves).
    pub inverse: Vec<Id>,
    /// `C q̇ + g` on its own (the forward dynamics' right-hand side), the cheapest
    /// candidate by itself.
    pub bias: Vec<Id>,
    /// `C q̇ + g` for the fused `mass_and_bias`: the candidate that needs the fewest
    /// operations evaluated together with `H` (see `finish::finish`).
    pub mass_bias: Vec<Id>,
    /// Which candidate [`Self::mass_bias`] is.
    pub mass_bias_form: BiasForm,
    /// Whether [`Self::mass_bias`] was then replaced by its expanded (Fourier) form
    /// (expanded strategy, when that shares more with `H`).
    pub mass_bias_expanded: bool,
    /// Forward dynamics `q̈ = H⁻¹ (τ − C q̇ − g)` by LDLᵀ (uses `Tau` leaves).
    pub forward: Vec<Id>,
    /// The LDLᵀ pivots `D_jj` of `H`, in order; all must be > 0.
    pub pivots: Vec<Id>,
    /// Free-floating bases: the base twist implied by the joint rates (momentum map),
    /// `(ω₀, v₀)` of the base frame origin, in base-frame components.
    pub base_twist: Option<([Id; 3], [Id; 3])>,
    /// Free-floating spatial bases: the generalized Jacobian `J*` of each leaf link,
    /// rows `(ω; v)` of the link frame origin in base-frame components, columns the
    /// reduced coordinates.
    pub leaf_jacobians: Vec<(String, Vec<Vec<Id>>)>,
    /// Which representation of `H` was kept (see [`super::fourier`]).
    pub strategy: Strategy,
    /// The body the derivation was rooted at, when it is not the base (spatial
    /// free-floating models, see `super::reroot`).
    pub root: Option<String>,
}

impl Derivation {
    /// Operations of `H` and `C` evaluated together (shared subexpressions once,
    /// parameter-only work free).
    pub fn mass_and_coriolis_ops(&self) -> usize {
        let g = &self.graph;
        let mut roots: Vec<Id> = self.mass.iter().flatten().copied().collect();
        roots.extend(self.coriolis.iter().flatten());
        g.op_count(&roots, |id| !g.is_stateful(id)).total()
    }

    /// Operations of `H` and the bias `C q̇ + g` of [`Self::mass_bias`] evaluated
    /// together (shared subexpressions once, parameter-only work free).
    pub fn mass_and_bias_ops(&self) -> usize {
        let g = &self.graph;
        let mut roots: Vec<Id> = self.mass.iter().flatten().copied().collect();
        roots.extend(&self.mass_bias);
        g.op_count(&roots, |id| !g.is_stateful(id)).total()
    }
}

/// How a bias `b = C(q, q̇) q̇ + g(q)` (paper eq. (1)) was derived.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum BiasForm {
    /// The recursive Newton–Euler algorithm at zero accelerations, projected onto the
    /// reduced coordinates (`recursion::reduced_bias`).
    Rnea,
    /// The rows of the Coriolis matrix (Christoffel factorisation, or the Christoffel
    /// symbols of `H` for the expanded strategy) dotted with `q̇`, plus `g`.
    CoriolisRows,
    /// Lagrange's equation without the acceleration term, `Ḣ q̇ − ∂T/∂q + g`
    /// (expanded strategy only).
    Lagrange,
}

/// Derivation strategy for `H` (chosen per model by operation count).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// Unrolled composite-rigid-body recursion with constants folded and zeros dropped.
    Recursive,
    /// Fully expanded trigonometric polynomial (exact Fourier form, see [`super::fourier`]).
    Expanded,
}
