//! # fxt-sim
//!
//! The first stage of FXT's path from a request to a certificate: what to run and running
//! it. A model name resolves once into a [`model::ModelHandle`]; a scenario file (or
//! text) with its typed patch ([`request`]) becomes a [`scenario::Scenario`]; a gain file
//! is read once into a [`source::Loaded`] value that keeps its bytes, hash, label and
//! parsed contents ([`gains_file`]); [`scenario::Experiment`] builds the plant, the
//! nominal model and the controller for a generated model, and [`sim::simulate`]
//! integrates the closed loop. `docs/architecture.md` shows how the stages connect.

pub mod assumptions;
pub mod gains_file;
pub mod json;
pub mod model;
pub mod request;
pub mod rng;
pub mod scenario;
pub mod sim;
pub mod source;
