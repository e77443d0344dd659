//! # fxt-paper
//!
//! The paper harness: its Cases 1–4 run next to the figures it reports ([`reproduce`]),
//! and the figures of a run ([`plot`]) and of `verify tradeoff` ([`tradeoff_plot`]). Details: `docs/paper-reproduction.md`.

pub mod plot;
pub mod reproduce;
pub mod tradeoff_plot;
