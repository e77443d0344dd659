//! Generated models by name: a name is resolved once into a [`ModelHandle`]; an unknown
//! name is one error, [`UnknownModel`], that lists the models there are.

use fxt_control::GeneratedModel;
use fxt_generated::{ModelInfo, MODELS};

/// Names of the generated models, comma-separated.
pub fn model_names() -> String {
    MODELS.iter().map(|m| m.name).collect::<Vec<_>>().join(", ")
}

/// The model a command runs on when neither a flag nor a scenario file names one.
pub const DEFAULT_MODEL: &str = "paper_robot";

/// A name that is not a generated model.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown model \"{name}\"; generated models: {known}")]
pub struct UnknownModel {
    /// The name asked for.
    pub name: String,
    /// The generated models, comma-separated.
    pub known: String,
}

/// A generated model, resolved from its name once ([`ModelHandle::resolve`]).
#[derive(Clone, Copy, Debug)]
pub struct ModelHandle {
    info: &'static ModelInfo,
}

impl PartialEq for ModelHandle {
    fn eq(&self, other: &Self) -> bool {
        self.info.name == other.info.name
    }
}

impl Eq for ModelHandle {}

/// Code to run on one generated model, chosen at run time ([`ModelHandle::dispatch`]):
/// `visit` is instantiated for each model's type `G` and size `N`.
pub trait ModelVisitor {
    /// What the code returns.
    type Output;
    /// Runs the code on model `G` with `N` coordinates.
    fn visit<G: GeneratedModel<N>, const N: usize>(self) -> Self::Output;
}

impl ModelHandle {
    /// The generated model named `name`.
    pub fn resolve(name: &str) -> Result<Self, UnknownModel> {
        MODELS
            .iter()
            .find(|m| m.name == name)
            .map(|info| Self { info })
            .ok_or_else(|| UnknownModel {
                name: name.to_string(),
                known: model_names(),
            })
    }

    /// Its name (the manifest's file stem).
    pub fn name(&self) -> &'static str {
        self.info.name
    }

    /// Its degrees of freedom.
    pub fn dof(&self) -> usize {
        self.info.dof
    }

    /// Its coordinate names, in order.
    pub fn coordinates(&self) -> &'static [&'static str] {
        self.info.coordinates
    }

    /// Runs `v` on this model's generated type.
    pub fn dispatch<V: ModelVisitor>(&self, v: V) -> V::Output {
        match fxt_generated::with_model!(self.info.name, m => Some(v.visit::<m::Generated, { m::DOF }>()))
        {
            Some(Some(out)) => out,
            // A handle exists only for a name in `MODELS`, and `with_model!` covers every
            // entry of `MODELS` (both are generated from the same list).
            _ => unreachable!("model handle {} not in with_model!", self.info.name),
        }
    }
}
