//! The items of the emitted module: constants, `Params`, `Model`, `Specialized` and the
//! `Generated` marker.

use super::methods::{floating_base_twist, functions, inherent, Functions};
use super::stats::{leaf_jacobian_entries, stats};
use super::straight_line::{body, lit_f64};
use super::{doc, ops_sentence, EmitOptions};
use crate::derive::{Derivation, Derived, Strategy};
use crate::error::{Error, Result};
use crate::expr::{Id, Node};
use crate::model::{Base, JointKind, Robot};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use std::collections::HashMap;

/// Parameter-only nodes that stateful code reads: the `derived` cache of `Model`.
fn derived_nodes(d: &Derivation, roots: &[Id]) -> Vec<Id> {
    let g = &d.graph;
    let mut out = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let order = g.postorder(roots, |id| !g.is_stateful(id));
    let mut consider = |id: Id, out: &mut Vec<Id>| {
        if !g.is_stateful(id) && !matches!(g.node(id), Node::Const(_)) && seen.insert(id) {
            out.push(id);
        }
    };
    for &id in &order {
        for c in g.children(id) {
            consider(c, &mut out);
        }
    }
    for &r in roots {
        consider(r, &mut out);
    }
    out
}

/// Emit the Rust module for one model.
pub fn emit_module(model: &Robot, derived: &Derived, opts: &EmitOptions) -> Result<TokenStream> {
    let runtime: syn::Path = syn::parse_str(&opts.runtime).map_err(|e| Error::Emit {
        model: model.name.clone(),
        message: format!("runtime path {:?}: {e}", opts.runtime),
    })?;
    let math = quote!(#runtime::math);
    let n = derived.specialized.dof;
    let np = model.params.len();
    let mod_ident = Ident::new(&model.module, Span::call_site());
    let coords: Vec<Literal> = model
        .coordinate_names()
        .iter()
        .map(|s| Literal::string(s))
        .collect();
    let dof_lit = Literal::usize_unsuffixed(n);
    let np_lit = Literal::usize_unsuffixed(np);
    let coordinate_info = coordinate_info(model, &runtime);

    // Params struct.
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
    let values: Vec<TokenStream> = model.params.iter().map(|p| lit_f64(p.value)).collect();
    let field_names: Vec<Literal> = model
        .params
        .iter()
        .map(|p| Literal::string(&p.field))
        .collect();
    let idx: Vec<Literal> = (0..np).map(Literal::usize_unsuffixed).collect();
    // Mass and inertia fields are known from the model's tables, not from name suffixes.
    let scale_ids: Vec<usize> = inertial_param_ids(model);
    let scale_idx: Vec<Literal> = scale_ids
        .iter()
        .map(|&i| Literal::usize_unsuffixed(i))
        .collect();

    // Derived (parameter-only) cache for the parametric variant.
    let pd = &derived.parametric;
    let mut all_roots: Vec<Id> = pd.mass.iter().flatten().copied().collect();
    all_roots.extend(pd.coriolis.iter().flatten());
    all_roots.extend(&pd.gravity);
    all_roots.extend(&pd.inverse);
    all_roots.extend(&pd.forward);
    all_roots.extend(&pd.pivots);
    if let Some((w, v)) = &pd.base_twist {
        all_roots.extend(w.iter().chain(v.iter()));
    }
    all_roots.extend(leaf_jacobian_entries(pd));
    let dnodes = derived_nodes(pd, &all_roots);
    let dmap: HashMap<Id, usize> = dnodes.iter().enumerate().map(|(k, &id)| (id, k)).collect();
    let nd = dnodes.len();
    let nd_lit = Literal::usize_unsuffixed(nd);
    let empty = HashMap::new();
    let (dstmts, douts) = body(&pd.graph, &dnodes, &empty, &math, false);
    let new_doc = doc(&format!(
        " Precompute the parameter-only subexpressions. {}",
        ops_sentence(pd.graph.op_count(&dnodes, |_| false).total())
    ));
    let rt = quote!(#runtime);
    let Functions {
        items: par_funcs,
        inherent: par_dispatch,
    } = functions(pd, &dmap, &rt, quote!(let d = &self.derived;));
    let Functions {
        items: spec_funcs,
        inherent: spec_dispatch,
    } = functions(&derived.specialized, &empty, &rt, quote!());
    let par_inherent = inherent(pd, &dmap, &math, quote!(let d = &self.derived;));
    let spec_inherent = inherent(&derived.specialized, &empty, &math, quote!());
    let par_twist = floating_base_twist(pd, quote!(Model));
    let spec_twist = floating_base_twist(&derived.specialized, quote!(Specialized));
    let leaf_names: Vec<Literal> = derived
        .specialized
        .leaf_jacobians
        .iter()
        .map(|(n, _)| Literal::string(n))
        .collect();
    let nleaf = Literal::usize_unsuffixed(leaf_names.len());
    let sha = Literal::string(&model.source_sha256);
    let model_name = Literal::string(&model.name);

    let st = stats(&derived.specialized);
    let strategy = match derived.specialized.strategy {
        Strategy::Recursive => {
            "unrolled composite-rigid-body recursion (constants folded, zeros dropped)"
        }
        Strategy::Expanded => "fully expanded trigonometric (Fourier) form",
    };
    let base_desc = match model.base {
        Base::Fixed { gravity: None } => "fixed base, no gravity".to_string(),
        Base::Fixed { gravity: Some(g) } => format!("fixed base, gravity {:?} m/s²", g),
        Base::FreeFloating { attitude } => format!(
            "free-floating base ({}), zero momentum, attitude {}",
            if model.planar.is_some() {
                "planar"
            } else {
                "spatial"
            },
            match attitude {
                crate::model::Attitude::Actuated => "actuated (a coordinate)",
                crate::model::Attitude::Free => "free (eliminated)",
            }
        ),
    };
    let snapped = if model.snapped_angles.is_empty() {
        Vec::new()
    } else {
        let max = model
            .snapped_angles
            .iter()
            .map(|(_, a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        vec![format!(
            "- Angles: manifest `angle_tolerance` = {:e} rad took {} rpy angles as exact multiples of π/2 (largest change {:.2e} rad).",
            model.angle_tolerance,
            model.snapped_angles.len(),
            max
        )]
    };
    let module_doc = [
        format!("Dynamics of model `{}` (robot \"{}\"), generated by fxt-codegen.", model.name, model.robot_name),
        String::new(),
        format!("- Source: `{}`", model.urdf_path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default()),
        format!("- Base: {base_desc}."),
        format!("- Coordinates ({}): {}.", n, model.coordinate_names().join(", ")),
        format!("- Strategy for H: {strategy}."),
    ]
    .into_iter()
    .chain(derived.specialized.root.iter().map(|r| {
        format!("- Derivation rooted at body `{r}`, the tree's centre: the zero-momentum reduced model does not depend on the root, and this one needs fewer operations than the base.")
    }))
    .chain(snapped)
    .chain([
        format!(
            "- Operations (specialised): H {}, C {}, H+C {}, inverse dynamics {}, forward dynamics {}.",
            st.mass_matrix, st.coriolis_matrix, st.mass_and_coriolis, st.inverse_dynamics, st.forward_dynamics
        ),
        String::new(),
        "`Model` reads its link parameters from a `Params` value; `Specialized` has the URDF's values folded in.".into(),
    ])
    .collect::<Vec<String>>()
    .join("\n");
    let module_doc = doc(&module_doc);

    let tokens = quote! {
        #module_doc
        #[allow(clippy::all, clippy::pedantic, unused_variables, unused_parens, dead_code, non_snake_case, clippy::excessive_precision)]
        pub mod #mod_ident {
            use #runtime::{Dynamics, SingularInertia};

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

            /// The model with run-time parameters. Parameter-only subexpressions are
            /// computed once, in [`Model::new`].
            #[derive(Clone, Debug)]
            pub struct Model {
                params: Params,
                derived: [f64; #nd_lit],
            }

            impl Model {
                #new_doc
                pub fn new(params: Params) -> Self {
                    let p = &params.to_array();
                    #(#dstmts)*
                    Model { params, derived: [#(#douts),*] }
                }

                /// The parameters this model was built with.
                pub fn params(&self) -> &Params {
                    &self.params
                }

                #par_inherent
                #par_dispatch
            }

            impl Default for Model {
                fn default() -> Self {
                    Self::new(Params::URDF)
                }
            }

            impl Dynamics<DOF> for Model {
                fn coordinates(&self) -> [&'static str; DOF] {
                    COORDINATES
                }
                #par_funcs
                #par_twist
            }

            /// The model with the URDF's parameters folded into the code.
            #[derive(Clone, Copy, Debug, Default)]
            pub struct Specialized;

            impl Specialized {
                #spec_inherent
                #spec_dispatch
            }

            impl Dynamics<DOF> for Specialized {
                fn coordinates(&self) -> [&'static str; DOF] {
                    COORDINATES
                }
                #spec_funcs
                #spec_twist
            }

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
                fn parametric(values: &[f64], inertia_scale: f64) -> Option<Model> {
                    let a: [f64; PARAM_COUNT] = values.try_into().ok()?;
                    Some(Model::new(Params::from_array(a).with_inertia_scaled(inertia_scale)))
                }
            }
        }
    };
    Ok(tokens)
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
