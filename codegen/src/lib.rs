//! # fxt-codegen
//!
//! Turns a model file (a `<name>.toml` manifest plus its URDF) into specialised,
//! allocation-free Rust for the model's joint-space inertia `H(q)`, Coriolis matrix
//! `C(q, q̇)` (the Christoffel-symbol form, by a tree recursion), gravity, fused inverse
//! dynamics and an unrolled LDLᵀ forward dynamics.
//!
//! ```no_run
//! // build.rs of a user crate, in the manner of prost-build:
//! fn main() -> Result<(), Box<dyn std::error::Error>> {
//!     fxt_codegen::Builder::new().model("robot.toml").compile()?;
//!     Ok(())
//! }
//! ```
//!
//! Pipeline: [`model::load`] (parse + validate) → [`derive::derive`] (symbolic
//! derivation on a hash-consed [`expr::Graph`], optional exact Fourier simplification in
//! [`derive::fourier`]) → [`emit`] (syn/quote syntax trees, formatted by prettyplease);
//! [`builder::generate_source`] runs the last two for one model, as [`Builder`] does,
//! after [`numeric::check`] (the derived dynamics finite and well conditioned at sampled
//! states).

pub mod builder;
pub mod derive;
pub mod emit;
pub mod error;
pub mod expr;
pub mod linalg;
pub mod model;
pub mod numeric;
mod params_guard;

pub use builder::Builder;
pub use error::{Error, Result};
