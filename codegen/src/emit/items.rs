//! The declarations of the emitted module: its constants, the `Params` struct and the
//! `Generated` marker.

use super::literals::{doc, lit_f64};
use crate::derive::Derived;
use crate::model::{JointKind, Robot};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

/// `DOF`, `COORDINATES`, `PARAM_COUNT`, `SOURCE_SHA256`, `LEAF_LINKS` and
/// `COORDINATE_INFO`.
pub(super) fn constants(model: &Robot, derived: &Derived, runtime: &syn::Path) -> TokenStream {
    let coords: Vec<Literal> = model
        .coordinate_names()
        .iter()
        .map(|s| Literal::string(s))
        .collect();
    let dof_lit = Literal::usize_unsuffixed(derived.specialized.dof);
    let np_lit = Literal::usize_unsuffixed(model.params.len());
    let coordinate_info = coordinate_info(model, runtime);
    let leaf_names: Vec<Literal> = derived
        .specialized
        .leaf_jacobians
        .iter()
        .map(|(n, _)| Literal::string(n))
        .collect();
    let nleaf = Literal::usize_unsuffixed(leaf_names.len());
    let sha = Literal::string(&model.source_sha256);
    quote! {
        /// Degrees of freedom.
        pub const DOF: usize = #dof_lit;
        /// Coordinate names, in order.
        pub const COORDINATES: [&str; DOF] = [#(#coords),*];
        /// Number of parameters.
        pub const PARAM_COUNT: usize = #np_lit;
        /// SHA-256 of the model files (manifest, then URDF) this module was generated from.
        pub const SOURCE_SHA256: &str = #sha;
        /// Leaf links with a generalized Jacobian (spatial free-floating models).
        pub const LEAF_LINKS: [&str; #nleaf] = [#(#leaf_names),*];
        /// Each coordinate's unit and the URDF's `<limit>` for it.
        pub const COORDINATE_INFO: [#runtime::CoordinateInfo; DOF] = [#(#coordinate_info),*];
    }
}

/// The URDF's parameter values as `f64` literals, in `Params` field order.
fn urdf_values(model: &Robot) -> Vec<TokenStream> {
    model.params.iter().map(|p| lit_f64(p.value)).collect()
}

/// The `Params` struct, its methods and its `Default` (the URDF).
pub(super) fn params_struct(model: &Robot, runtime: &syn::Path) -> TokenStream {
    let fields: Vec<Ident> = model
        .params
        .iter()
        .map(|p| Ident::new(&p.field, Span::call_site()))
        .collect();
    let field_docs: Vec<TokenStream> = model
        .params
        .iter()
        .map(|p| doc(&format!(" {}", p.doc)))
        .collect();
    let values = urdf_values(model);
    let field_names: Vec<Literal> = model
        .params
        .iter()
        .map(|p| Literal::string(&p.field))
        .collect();
    let ranges: Vec<TokenStream> = crate::params_guard::param_ranges(model)
        .into_iter()
        .map(|(lo, hi)| {
            let (lo, hi) = (lit_f64(lo), lit_f64(hi));
            quote!((#lo, #hi))
        })
        .collect();
    let idx: Vec<Literal> = (0..model.params.len())
        .map(Literal::usize_unsuffixed)
        .collect();
    // Mass and inertia fields are known from the model's tables, not from name suffixes.
    let scale_idx: Vec<Literal> = inertial_param_ids(model)
        .iter()
        .map(|&i| Literal::usize_unsuffixed(i))
        .collect();
    quote! {
        /// Every inertial and geometric number of the model (orientations are
        /// structural and folded in). `Params::default()` is the URDF.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params {
            #( #field_docs pub #fields: f64, )*
        }

        impl Params {
            /// The values written in the URDF.
            pub const URDF: Params = Params { #( #fields: #values, )* };
            /// Field names, in [`Params::to_array`] order.
            pub const FIELD_NAMES: [&str; PARAM_COUNT] = [#(#field_names),*];
            /// `(min, max)` of each field, in [`Params::to_array`] order: masses
            /// `[0, 1e7]` kg, inertia components `±1e15` kg·m², lengths `±1e4` m.
            pub const RANGES: [(f64, f64); PARAM_COUNT] = [#(#ranges),*];

            /// Every field finite and within [`Params::RANGES`].
            pub fn check(&self) -> Result<(), #runtime::ParamsError> {
                #runtime::params::check_values(&self.to_array(), &Self::FIELD_NAMES, &Self::RANGES)
            }

            /// All fields as an array, in declaration order.
            pub fn to_array(&self) -> [f64; PARAM_COUNT] {
                [#(self.#fields),*]
            }

            /// Build from an array in [`Params::FIELD_NAMES`] order.
            pub fn from_array(a: [f64; PARAM_COUNT]) -> Self {
                Params { #( #fields: a[#idx], )* }
            }

            /// Every mass and inertia component multiplied by `factor`; centres of mass
            /// and offsets unchanged. H, C and g scale by exactly `factor` (the paper's
            /// nominal model H0 = 0.8 H is `with_inertia_scaled(0.8)`).
            pub fn with_inertia_scaled(&self, factor: f64) -> Self {
                let mut a = self.to_array();
                #( a[#scale_idx] *= factor; )*
                Self::from_array(a)
            }
        }

        impl Default for Params {
            fn default() -> Self {
                Self::URDF
            }
        }
    }
}

/// The `Generated` marker and its `GeneratedModel<DOF>` impl.
pub(super) fn generated_marker(model: &Robot, runtime: &syn::Path) -> TokenStream {
    let model_name = Literal::string(&model.name);
    let values = urdf_values(model);
    quote! {
        /// This module as a `GeneratedModel` (of the runtime crate), for code that is
        /// generic over models.
        #[derive(Clone, Copy, Debug, Default)]
        pub struct Generated;

        impl #runtime::GeneratedModel<DOF> for Generated {
            const NAME: &'static str = #model_name;
            const COORDINATES: [#runtime::CoordinateInfo; DOF] = COORDINATE_INFO;
            const SOURCE_SHA256: &'static str = SOURCE_SHA256;
            const PARAM_NAMES: &'static [&'static str] = &Params::FIELD_NAMES;
            const URDF_PARAMS: &'static [f64] = &[#(#values),*];
            type Specialized = Specialized;
            type Parametric = Model;
            fn parametric(values: &[f64], inertia_scale: f64) -> Result<Model, #runtime::ParamsError> {
                let a: [f64; PARAM_COUNT] = values.try_into().map_err(|_| #runtime::ParamsError::Count {
                    expected: PARAM_COUNT,
                    found: values.len(),
                })?;
                Model::new(Params::from_array(a).with_inertia_scaled(inertia_scale))
            }
        }
    }
}

/// `CoordinateInfo` literals of every coordinate (names and numbers as data: escaped
/// string literals and f64 literals, never pasted tokens).
fn coordinate_info(model: &Robot, runtime: &syn::Path) -> Vec<TokenStream> {
    let opt = |v: Option<f64>| match v {
        Some(x) => {
            let x = lit_f64(x);
            quote!(Some(#x))
        }
        None => quote!(None),
    };
    model
        .coordinate_names()
        .iter()
        .zip(model.coordinate_limits())
        .map(|(name, (kind, lim))| {
            let name = Literal::string(name);
            let kind = match kind {
                JointKind::Revolute => quote!(#runtime::CoordinateKind::Angle),
                JointKind::Prismatic => quote!(#runtime::CoordinateKind::Length),
            };
            let limits = match lim.position {
                Some((lo, hi)) => {
                    let (lo, hi) = (lit_f64(lo), lit_f64(hi));
                    quote!(Some((#lo, #hi)))
                }
                None => quote!(None),
            };
            let (effort, velocity) = (opt(lim.effort), opt(lim.velocity));
            quote!(#runtime::CoordinateInfo {
                name: #name,
                kind: #kind,
                limits: #limits,
                effort: #effort,
                velocity: #velocity,
            })
        })
        .collect()
}

/// Indices of mass and inertia-tensor parameters (for `with_inertia_scaled`).
fn inertial_param_ids(model: &Robot) -> Vec<usize> {
    let mut ids = Vec::new();
    for b in &model.bodies {
        for part in &b.parts {
            if let Some(inr) = &part.inertial {
                ids.push(inr.mass.0);
                ids.extend(inr.inertia.iter().map(|p| p.0));
            }
        }
    }
    ids.sort_unstable();
    ids
}
