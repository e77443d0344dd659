//! # fxt-verify
//!
//! Everything that checks FXT's numbers: an independent numeric
//! [`reference`](mod@reference) for the generated dynamics, [`timing`] helpers, closed-loop
//! simulation ([`sim`]) of [`scenario`]s with figures ([`plot`]) and the paper's cases ([`reproduce`]), gain files
//! ([`gains_file`]), the paper's conditions and fixed-time bounds ([`check`], [`bounds`],
//! [`premise`]), gain synthesis ([`synth`]) and certificates ([`certify`]). The `verify`
//! binary is the front end; `docs/architecture.md` shows how the pieces connect.

pub mod bounds;
pub mod certify;
pub mod check;
pub mod gains_file;
pub mod plot;
pub mod premise;
pub mod reference;
pub mod reproduce;
pub mod rng;
pub mod scenario;
pub mod sim;
pub mod synth;
pub mod timing;
