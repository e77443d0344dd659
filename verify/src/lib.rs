//! # fxt-verify
//!
//! The `verify` command line and the text it prints. The computing stages are their own
//! crates, re-exported here under the module names the binary and the tests use:
//!
//! | module | crate | stage |
//! |---|---|---|
//! | [`scenario`], [`sim`], [`gains_file`], [`json`], [`model`], [`request`], [`source`], [`rng`] | `fxt-sim` | what to run, and running it |
//! | [`bounds`], [`check`], [`premise`] | `fxt-proof` | the paper's conditions, bounds and premise |
//! | [`certify`] | `fxt-certify` | the sweep, the guarantee, the certificate |
//! | [`synth`] | `fxt-synth` | gains for a requirement (Clarabel) |
//! | [`reproduce`], [`plot`] | `fxt-paper` | the paper's cases and the figures |
//!
//! Here: [`render`] (text reports and the progress bar) and [`timing`] (`verify bench`).
//! `docs/architecture.md` shows how the crates connect.

pub use fxt_certify as certify;
pub use fxt_paper::{plot, reproduce};
pub use fxt_proof::{bounds, check, premise};
pub use fxt_sim::{assumptions, gains_file, json, model, request, rng, scenario, sim, source};
pub use fxt_synth as synth;

pub mod render;
pub mod timing;
