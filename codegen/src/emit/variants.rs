//! The two dynamics types of the emitted module: `Model` (run-time parameters, with its
//! cache of parameter-only subexpressions) and `Specialized` (the URDF's values folded in).

use super::literals::{doc, ops_sentence};
use super::methods::{variant_code, Variant, VariantCode};
use super::stats::{leaf_jacobian_entries, Stats};
use super::straight_line::body;
use crate::derive::Derivation;
use crate::error::Result;
use crate::expr::{Id, Node};
use crate::model::Robot;
use proc_macro2::{Literal, TokenStream};
use quote::quote;
use std::collections::HashMap;

/// An emitted dynamics type: its items, and the operation counts of its functions.
pub(super) struct TypeItems {
    pub tokens: TokenStream,
    pub ops: Stats,
}

/// `Model`: the parametric derivation `pd`, reading parameter-only subexpressions from the
/// cache that `Model::new` fills; an error if the URDF's own values would make
/// `Model::new(Params::URDF)` fail.
pub(super) fn parametric_model(
    model: &Robot,
    pd: &Derivation,
    runtime: &syn::Path,
) -> Result<TypeItems> {
    let cache = DerivedCache::new(pd, runtime);
    crate::params_guard::check_urdf_params(model, pd, &cache.nodes)?;
    let variant = Variant::new(pd, &cache.index, runtime, quote!(let d = &self.derived;));
    let VariantCode {
        inherent,
        dynamics_impl,
    } = variant_code(&variant, quote!(Model));
    let len = Literal::usize_unsuffixed(cache.index.len());
    let new_fn = &cache.new_fn;
    let tokens = quote! {
        /// The model with run-time parameters. Parameter-only subexpressions are
        /// computed once, in [`Model::new`].
        #[derive(Clone, Debug)]
        pub struct Model {
            params: Params,
            derived: [f64; #len],
        }

        impl Model {
            #new_fn

            /// The parameters this model was built with.
            pub fn params(&self) -> &Params {
                &self.params
            }

            #inherent
        }

        impl Default for Model {
            fn default() -> Self {
                Self::new(Params::URDF).expect("fxt-codegen checked the URDF's parameters")
            }
        }

        #dynamics_impl
    };
    Ok(TypeItems {
        tokens,
        ops: variant.stats,
    })
}

/// `Specialized`: the derivation `sd` with the URDF's values folded in.
pub(super) fn specialized_model(sd: &Derivation, runtime: &syn::Path) -> TypeItems {
    let no_cache = HashMap::new();
    let variant = Variant::new(sd, &no_cache, runtime, quote!());
    let VariantCode {
        inherent,
        dynamics_impl,
    } = variant_code(&variant, quote!(Specialized));
    let tokens = quote! {
        /// The model with the URDF's parameters folded into the code.
        #[derive(Clone, Copy, Debug, Default)]
        pub struct Specialized;

        impl Specialized {
            #inherent
        }

        #dynamics_impl
    };
    TypeItems {
        tokens,
        ops: variant.stats,
    }
}

/// The `derived` cache of `Model`: the parameter-only nodes its functions read, each
/// computed once by `Model::new`.
struct DerivedCache {
    /// The cached nodes, in `derived` order.
    nodes: Vec<Id>,
    /// Position of each cached node in `derived`.
    index: HashMap<Id, usize>,
    /// `Model::new`, which fills the cache (its doc gives its operation count).
    new_fn: TokenStream,
}

impl DerivedCache {
    fn new(pd: &Derivation, runtime: &syn::Path) -> Self {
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
        let nodes = derived_nodes(pd, &all_roots);
        let index = nodes.iter().enumerate().map(|(k, &id)| (id, k)).collect();
        let math = quote!(#runtime::math);
        let (stmts, outs) = body(&pd.graph, &nodes, &HashMap::new(), &math, false);
        let ops = pd.graph.op_count(&nodes, |_| false).total();
        let new_doc = doc(&format!(
            " Precompute the parameter-only subexpressions. {}",
            ops_sentence(ops)
        ));
        let new_fn = quote! {
            #new_doc
            /// An error if a parameter is not finite or outside [`Params::RANGES`], or
            /// the parameters make a subexpression non-finite.
            pub fn new(params: Params) -> Result<Self, #runtime::ParamsError> {
                params.check()?;
                let p = &params.to_array();
                #(#stmts)*
                let derived = [#(#outs),*];
                #runtime::params::check_derived(&derived)?;
                Ok(Model { params, derived })
            }
        };
        DerivedCache {
            nodes,
            index,
            new_fn,
        }
    }
}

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
