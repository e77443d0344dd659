//! What a generated model module says about itself, for code that is generic over models
//! (simulators, synthesis, certificates, bindings).
//!
//! Every module that `fxt-codegen` emits has a marker type `Generated` implementing
//! [`GeneratedModel`]: its name, coordinates (with units and the URDF's joint limits),
//! the SHA-256 of its model files, its parameters, and constructors of its two dynamics
//! variants. A library function written as `fn f<G: GeneratedModel<N>, const N: usize>()`
//! then works on any model, whichever crate generated it (`fxt-generated`'s `model/`
//! folder, or a user crate calling `fxt_codegen::Builder` from its own build.rs).

use crate::model::dynamics::Dynamics;

/// Physical kind of a coordinate, which fixes its unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CoordinateKind {
    /// An angle (rad): a revolute or continuous joint, or a planar base attitude.
    Angle,
    /// A length (m): a prismatic joint.
    Length,
}

impl CoordinateKind {
    /// `"rad"` or `"m"`.
    pub const fn unit(self) -> &'static str {
        match self {
            CoordinateKind::Angle => "rad",
            CoordinateKind::Length => "m",
        }
    }
}

/// One generalized coordinate of a generated model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoordinateInfo {
    /// Name (joint name, or `<base link>:theta` for a planar base attitude).
    pub name: &'static str,
    /// Angle or length.
    pub kind: CoordinateKind,
    /// `(lower, upper)` position limits from the URDF's `<limit>`, if it states them
    /// (revolute and prismatic joints with `lower < upper`; never for continuous joints or
    /// base coordinates).
    pub limits: Option<(f64, f64)>,
    /// `<limit effort>` (N·m or N), if positive.
    pub effort: Option<f64>,
    /// `<limit velocity>` (rad/s or m/s), if positive.
    pub velocity: Option<f64>,
}

/// A generated model: implemented by the `Generated` marker of every emitted module.
pub trait GeneratedModel<const N: usize>: 'static {
    /// Model name (the manifest's file stem).
    const NAME: &'static str;
    /// Coordinates, in order.
    const COORDINATES: [CoordinateInfo; N];
    /// SHA-256 of the model files (manifest, then URDF).
    const SOURCE_SHA256: &'static str;
    /// Names of the URDF numbers (`Params` fields), in `Params::to_array` order.
    const PARAM_NAMES: &'static [&'static str];
    /// Their values as written in the URDF.
    const URDF_PARAMS: &'static [f64];
    /// The URDF's numbers folded into the code.
    type Specialized: Dynamics<N> + Copy + Default + Send + Sync + 'static;
    /// Numbers read at run time.
    type Parametric: Dynamics<N> + Clone + Send + Sync + 'static;
    /// The specialised model.
    fn specialized() -> Self::Specialized {
        Self::Specialized::default()
    }
    /// The parametrised model with the URDF numbers `values` (in [`Self::PARAM_NAMES`]
    /// order) and every mass and inertia multiplied by `inertia_scale` (the paper's
    /// nominal model `H₀ = 0.8H` is `inertia_scale = 0.8`). An error if `values` does not
    /// have one entry per parameter, or a value (after scaling) is not finite or outside
    /// its range ([`crate::params`]).
    fn parametric(
        values: &[f64],
        inertia_scale: f64,
    ) -> Result<Self::Parametric, crate::ParamsError>;
}
