//! Dynamics models as the controllers see them.
//!
//! * [`dynamics`]: the [`Dynamics`](crate::Dynamics) trait every generated model implements
//!   (`H`, `C`, `g`, inverse and forward dynamics, paper (1)).
//! * [`generated`]: [`GeneratedModel`](crate::GeneratedModel), what a generated module says
//!   about itself (name, coordinates, constructors), for code generic over models.
//! * [`nominal`]: [`Scaled`](crate::Scaled), the nominal model `H₀ = kH`, `C₀ = kC` of the
//!   paper's Section 5.
//! * [`stage_cache`]: [`Shared`](crate::Shared) and [`StageCache`](crate::StageCache), one
//!   evaluation of `H` and `Cq̇ + g` per state shared by plant, controller and observer.

pub mod dynamics;
pub mod generated;
pub mod nominal;
pub mod stage_cache;
