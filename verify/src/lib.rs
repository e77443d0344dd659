//! # fxt-verify
//!
//! Everything that checks FXT's numbers: an independent numeric [`reference`] for the
//! generated dynamics, timing helpers, and (in later modules) gain checks, fixed-time
//! bounds, synthesis, simulation and certificates. The `verify` binary is the front end.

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
