//! # fxt-proof
//!
//! What the paper proves, evaluated for one gain set: its conditions ([`check`]), the
//! fixed-time bounds with the misprints corrected ([`bounds`]), and the premise the bounds
//! rest on, estimated from runs ([`premise`]). Details: `docs/bounds.md`.

pub mod bounds;
pub mod check;
pub mod premise;
