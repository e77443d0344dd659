//! The generated dynamics functions of one variant (`Model` or `Specialized`): one
//! emitter per function, each returning its tokens and its operation count ([`Method`]);
//! the `Dynamics` trait methods, the inherent methods of free-floating models, and the
//! baseline and AVX2 copies of the large ones.

use super::literals::{doc, ops_sentence};
use super::stats::{leaf_jacobian_entries, stats, Stats};
use super::straight_line::{body, matrix};
use crate::derive::{BiasForm, Derivation};
use crate::expr::Id;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use std::collections::HashMap;

/// Functions with at least this many operations are compiled twice on x86-64 — for the
/// target's baseline and with AVX2 and FMA enabled — and pick one at run time with
/// `fxt_control::cpu::has_avx2_fma`.
///
/// Decision and evidence: large straight-line functions are limited by instruction
/// fetch and decode, not arithmetic. In the SSE2 build of the 7-DOF free-floating H+C
/// (measured before re-rooting, with `angle_tolerance`: 6 398 operations, 72 kB of code)
/// 48 % of the 11 251 instructions are `movapd` register copies and spills, which the
/// three-operand VEX encoding of AVX removes; with AVX2 the same source ran in 0.82 µs
/// instead of 1.81 µs (`cargo bench -p fxt-tests --bench dynamics`). The results are
/// bit-identical, because Rust does not contract multiply-adds into FMAs
/// (`tests/tests/dispatch.rs`). Below the threshold the gain is in the noise (the paper
/// robot's H+C took 26–27 ns either way), and the second copy would only add compile time.
pub const DISPATCH_MIN_OPS: usize = 1500;

/// One variant being emitted: its derivation, the parameter-only nodes its code reads from
/// the `derived` cache (parametric only; empty when constants are folded in), the path of
/// the runtime crate, the statement every body starts with, and its operation counts.
pub(super) struct Variant<'a> {
    pub d: &'a Derivation,
    cache: &'a HashMap<Id, usize>,
    runtime: TokenStream,
    math: TokenStream,
    prelude: TokenStream,
    pub stats: Stats,
}

impl<'a> Variant<'a> {
    pub fn new(
        d: &'a Derivation,
        cache: &'a HashMap<Id, usize>,
        runtime: &syn::Path,
        prelude: TokenStream,
    ) -> Self {
        Variant {
            d,
            cache,
            runtime: quote!(#runtime),
            math: quote!(#runtime::math),
            prelude,
            stats: stats(d),
        }
    }

    /// The straight-line evaluation of `roots`: statements, then one expression per root.
    fn body(&self, roots: &[Id]) -> (Vec<TokenStream>, Vec<TokenStream>) {
        body(&self.d.graph, roots, self.cache, &self.math, true)
    }
}

/// What one variant's type gets.
pub(super) struct VariantCode {
    /// Inherent methods: the free-floating ones, then the baseline and AVX2 copies of the
    /// dispatched functions.
    pub inherent: TokenStream,
    /// `impl Dynamics<DOF> for <ty>`.
    pub dynamics_impl: TokenStream,
}

/// The methods of one variant's type `ty` (`Model` or `Specialized`).
pub(super) fn variant_code(v: &Variant, ty: TokenStream) -> VariantCode {
    let methods = [
        mass_matrix(v),
        coriolis_matrix(v),
        mass_and_coriolis(v),
        mass_and_bias(v),
        gravity_torque(v),
        inverse_dynamics(v),
        forward_dynamics(v),
    ];
    let mut trait_items = TokenStream::new();
    let mut inherent = free_floating_methods(v);
    for m in methods {
        let (item, copies) = method(m, &v.prelude, &v.runtime);
        trait_items.extend(item);
        inherent.extend(copies);
    }
    let twist = floating_base_twist(v.d, &ty);
    let dynamics_impl = quote! {
        impl Dynamics<DOF> for #ty {
            fn coordinates(&self) -> [&'static str; DOF] {
                COORDINATES
            }
            #trait_items
            #twist
        }
    };
    VariantCode {
        inherent,
        dynamics_impl,
    }
}

/// One generated function: its name, what it computes (the first sentence of its doc
/// comment), parameters (declaration and forwarding), return type, body and operation
/// count.
struct Method {
    name: &'static str,
    summary: String,
    params: TokenStream,
    args: TokenStream,
    ret: TokenStream,
    body: TokenStream,
    ops: usize,
}

/// The `Dynamics` method for `m`, plus (when dispatched) its inherent baseline body
/// `<name>_baseline` and AVX2 variant `<name>_avx2`.
fn method(m: Method, prelude: &TokenStream, runtime: &TokenStream) -> (TokenStream, TokenStream) {
    if m.ops >= DISPATCH_MIN_OPS {
        return dispatched_method(m, prelude, runtime);
    }
    let Method {
        name,
        summary,
        params,
        ret,
        body,
        ops,
        ..
    } = m;
    let ident = Ident::new(name, Span::call_site());
    let doc_item = doc(&format!(" {summary} {}", ops_sentence(ops)));
    let item = quote! {
        #doc_item
        #[inline]
        fn #ident(&self, #params) -> #ret {
            #prelude
            #body
        }
    };
    (item, TokenStream::new())
}

/// A method with at least [`DISPATCH_MIN_OPS`] operations: the `Dynamics` method picks the
/// inherent `<name>_avx2` or `<name>_baseline` copy at run time.
fn dispatched_method(
    m: Method,
    prelude: &TokenStream,
    runtime: &TokenStream,
) -> (TokenStream, TokenStream) {
    let Method {
        name,
        summary,
        params,
        args,
        ret,
        body,
        ops,
    } = m;
    let ident = Ident::new(name, Span::call_site());
    let count = ops_sentence(ops);
    let doc_item = doc(&format!(" {summary} {count}"));
    let baseline = Ident::new(&format!("{name}_baseline"), Span::call_site());
    let avx2 = Ident::new(&format!("{name}_avx2"), Span::call_site());
    let item = quote! {
        #doc_item
        #[inline]
        fn #ident(&self, #params) -> #ret {
            #[cfg(target_arch = "x86_64")]
            {
                if #runtime::cpu::has_avx2_fma() {
                    // SAFETY: the CPU supports AVX2 and FMA (checked just above).
                    return unsafe { self.#avx2(#args) };
                }
            }
            self.#baseline(#args)
        }
    };
    let doc_base = doc(&format!(
        " [`Dynamics::{name}`] compiled for the target's baseline instruction set. {count}"
    ));
    let doc_avx: Vec<TokenStream> = [
        format!(" [`Dynamics::{name}`] compiled with AVX2 and FMA enabled: the same source as"),
        format!(" [`Self::{name}_baseline`], with bit-identical results."),
        String::new(),
        " # Safety".to_string(),
        String::new(),
        " The CPU must support AVX2 and FMA (`fxt_control::cpu::has_avx2_fma`).".to_string(),
    ]
    .iter()
    .map(|l| doc(l))
    .collect();
    let inherent = quote! {
        #doc_base
        #[doc(hidden)]
        #[inline(always)]
        pub fn #baseline(&self, #params) -> #ret {
            #prelude
            #body
        }
        #(#doc_avx)*
        #[doc(hidden)]
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx,avx2,fma")]
        pub unsafe fn #avx2(&self, #params) -> #ret {
            self.#baseline(#args)
        }
    };
    (item, inherent)
}

/// Every entry of `m`, row-major.
fn entries(m: &[Vec<Id>]) -> Vec<Id> {
    m.iter().flatten().copied().collect()
}

/// `mass_matrix`: H(q).
fn mass_matrix(v: &Variant) -> Method {
    let (s, o) = v.body(&entries(&v.d.mass));
    let m = matrix(&o, v.d.dof);
    Method {
        name: "mass_matrix",
        summary: "H(q).".into(),
        params: quote!(q: &[f64; DOF]),
        args: quote!(q),
        ret: quote!([[f64; DOF]; DOF]),
        body: quote! { #(#s)* #m },
        ops: v.stats.mass_matrix,
    }
}

/// `coriolis_matrix`: C(q, q̇).
fn coriolis_matrix(v: &Variant) -> Method {
    let (s, o) = v.body(&entries(&v.d.coriolis));
    let m = matrix(&o, v.d.dof);
    Method {
        name: "coriolis_matrix",
        summary: "C(q, q̇).".into(),
        params: quote!(q: &[f64; DOF], qd: &[f64; DOF]),
        args: quote!(q, qd),
        ret: quote!([[f64; DOF]; DOF]),
        body: quote! { #(#s)* #m },
        ops: v.stats.coriolis_matrix,
    }
}

/// `mass_and_coriolis`: H and C in one body.
fn mass_and_coriolis(v: &Variant) -> Method {
    let n = v.d.dof;
    let mut both = entries(&v.d.mass);
    both.extend(entries(&v.d.coriolis));
    let (s, o) = v.body(&both);
    let mh = matrix(&o[..n * n], n);
    let mc = matrix(&o[n * n..], n);
    Method {
        name: "mass_and_coriolis",
        summary: "H(q) and C(q, q̇), shared subexpressions computed once.".into(),
        params: quote!(q: &[f64; DOF], qd: &[f64; DOF]),
        args: quote!(q, qd),
        ret: quote!(([[f64; DOF]; DOF], [[f64; DOF]; DOF])),
        body: quote! { #(#s)* (#mh, #mc) },
        ops: v.stats.mass_and_coriolis,
    }
}

/// `mass_and_bias`: H and the bias `C q̇ + g` in one body, without forming `C`.
fn mass_and_bias(v: &Variant) -> Method {
    let n = v.d.dof;
    let mut roots = entries(&v.d.mass);
    roots.extend(&v.d.mass_bias);
    let (s, o) = v.body(&roots);
    let mh = matrix(&o[..n * n], n);
    let b = &o[n * n..];
    let summary = mass_and_bias_summary(v.d);
    Method {
        name: "mass_and_bias",
        summary,
        params: quote!(q: &[f64; DOF], qd: &[f64; DOF]),
        args: quote!(q, qd),
        ret: quote!(([[f64; DOF]; DOF], [f64; DOF])),
        body: quote! { #(#s)* (#mh, [#(#b),*]) },
        ops: v.stats.mass_and_bias,
    }
}

/// The doc comment's first sentence of `mass_and_bias`: what it computes and which form of
/// the bias was kept (the one with fewest operations together with `H`).
fn mass_and_bias_summary(d: &Derivation) -> String {
    let form = match d.mass_bias_form {
        BiasForm::Rnea => "the Newton–Euler recursion at q̈ = 0",
        BiasForm::CoriolisRows => "the rows of C dotted with q̇",
        BiasForm::Lagrange => "Lagrange's equation without q̈, Ḣ q̇ − ∂T/∂q + g",
    };
    let expanded = if d.mass_bias_expanded {
        ", in its expanded (Fourier) form"
    } else {
        ""
    };
    format!(
        "H(q) and the bias C(q, q̇) q̇ + g(q) of eq. (1) in one body, shared subexpressions computed once, without forming C; the bias by {form}{expanded}, the form with the fewest operations together with H."
    )
}

/// `gravity_torque`: g(q).
fn gravity_torque(v: &Variant) -> Method {
    let (s, o) = v.body(&v.d.gravity);
    Method {
        name: "gravity_torque",
        summary: "g(q).".into(),
        params: quote!(q: &[f64; DOF]),
        args: quote!(q),
        ret: quote!([f64; DOF]),
        body: quote! { #(#s)* [#(#o),*] },
        ops: v.stats.gravity_torque,
    }
}

/// `inverse_dynamics`: the fused τ = H q̈ + C q̇ + g.
fn inverse_dynamics(v: &Variant) -> Method {
    let (s, o) = v.body(&v.d.inverse);
    Method {
        name: "inverse_dynamics",
        summary: "τ = H q̈ + C q̇ + g, without forming H or C.".into(),
        params: quote!(q: &[f64; DOF], qd: &[f64; DOF], qdd: &[f64; DOF]),
        args: quote!(q, qd, qdd),
        ret: quote!([f64; DOF]),
        body: quote! { #(#s)* [#(#o),*] },
        ops: v.stats.inverse_dynamics,
    }
}

/// `forward_dynamics`: the unrolled LDLᵀ solve, returning `SingularInertia` on the first
/// pivot that is not positive and finite.
fn forward_dynamics(v: &Variant) -> Method {
    let mut roots = v.d.forward.clone();
    roots.extend(&v.d.pivots);
    let (s, o) = v.body(&roots);
    let (xs, ps) = o.split_at(v.d.dof);
    let checks = ps.iter().enumerate().map(|(k, p)| {
        let k = Literal::usize_unsuffixed(k);
        quote! {
            let pivot = #p;
            if !(pivot > 0.0 && pivot.is_finite()) {
                return Err(SingularInertia { pivot: #k, value: pivot });
            }
        }
    });
    Method {
        name: "forward_dynamics",
        summary: "q̈ = H⁻¹ (τ − C q̇ − g) by an unrolled LDLᵀ of H; `Err` on a non-positive pivot."
            .into(),
        params: quote!(q: &[f64; DOF], qd: &[f64; DOF], tau: &[f64; DOF]),
        args: quote!(q, qd, tau),
        ret: quote!(Result<[f64; DOF], SingularInertia>),
        body: quote! { #(#s)* #(#checks)* Ok([#(#xs),*]) },
        ops: v.stats.forward_dynamics,
    }
}

/// `" N operations."` as a doc attribute, for the inherent methods of free-floating models.
fn ops_doc(ops: Option<usize>) -> TokenStream {
    doc(&format!(" {}", ops_sentence(ops.unwrap_or(0))))
}

/// Inherent methods of free-floating models: the momentum map and generalized Jacobians.
fn free_floating_methods(v: &Variant) -> TokenStream {
    let mut items = TokenStream::new();
    items.extend(base_twist(v));
    items.extend(generalized_jacobians(v));
    items
}

/// `base_twist` (free-floating models): the momentum map.
fn base_twist(v: &Variant) -> Option<TokenStream> {
    let (w, b) = v.d.base_twist.as_ref()?;
    let roots: Vec<Id> = w.iter().chain(b.iter()).copied().collect();
    let (s, o) = v.body(&roots);
    let (ow, ov) = o.split_at(3);
    let count = ops_doc(v.stats.base_twist);
    let prelude = &v.prelude;
    Some(quote! {
        /// Momentum map: the base twist implied by the joint rates under zero
        /// momentum, `(ω₀, v₀)` — angular velocity of the base and velocity of the base
        /// frame origin, both in base-frame components.
        #count
        pub fn base_twist(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> ([f64; 3], [f64; 3]) {
            #prelude
            #(#s)*
            ([#(#ow),*], [#(#ov),*])
        }
    })
}

/// `generalized_jacobians` (spatial free-floating models): `J*` of every leaf link.
fn generalized_jacobians(v: &Variant) -> Option<TokenStream> {
    let d = v.d;
    if d.leaf_jacobians.is_empty() {
        return None;
    }
    let nl = d.leaf_jacobians.len();
    let (s, o) = v.body(&leaf_jacobian_entries(d));
    let n = d.dof;
    let leaves = o.chunks(6 * n).map(|leaf| {
        let rows = leaf.chunks(n).map(|r| quote!([#(#r),*]));
        quote!([#(#rows),*])
    });
    let nl_lit = Literal::usize_unsuffixed(nl);
    let count = ops_doc(v.stats.generalized_jacobians);
    let prelude = &v.prelude;
    Some(quote! {
        /// Generalized Jacobians `J*` of the leaf links ([`LEAF_LINKS`] order): rows
        /// `(ω; v)` of each leaf link's frame origin in base-frame components, such that
        /// `twist = J*(q) q̇` under zero momentum (Umetani & Yoshida's generalized
        /// Jacobian, SPART's `J*`).
        #count
        pub fn generalized_jacobians(&self, q: &[f64; DOF]) -> [[[f64; DOF]; 6]; #nl_lit] {
            #prelude
            #(#s)*
            [#(#leaves),*]
        }
    })
}

/// `Dynamics::floating_base_twist` of a free-floating model: its inherent `base_twist`
/// (nothing for other models, which keep the trait's `None`).
fn floating_base_twist(d: &Derivation, ty: &TokenStream) -> TokenStream {
    if d.base_twist.is_none() {
        return TokenStream::new();
    }
    quote! {
        fn floating_base_twist(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> Option<([f64; 3], [f64; 3])> {
            Some(#ty::base_twist(self, q, qd))
        }
    }
}
