//! The generated dynamics functions of one variant (`Model` or `Specialized`): the
//! `Dynamics` trait methods, the inherent methods of free-floating models, and the
//! baseline and AVX2 copies of the large ones.

use super::stats::{leaf_jacobian_entries, stats};
use super::straight_line::{body, matrix};
use super::{doc, ops_sentence};
use crate::derive::Derivation;
use crate::expr::Id;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use std::collections::HashMap;

pub(super) struct Functions {
    /// Items of the `Dynamics` impl.
    pub items: TokenStream,
    /// Inherent items: the bodies and AVX2 variants of dispatched functions.
    pub inherent: TokenStream,
}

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

/// One generated function: its name, what it computes (the first sentence of its doc
/// comment), parameters (declaration and forwarding), return type, body and operation
/// count.
struct Method<'a> {
    name: &'a str,
    summary: &'a str,
    params: TokenStream,
    args: TokenStream,
    ret: TokenStream,
    body: TokenStream,
    ops: usize,
}

/// The `Dynamics` method for `m`, plus (when dispatched) its inherent baseline body
/// `<name>_baseline` and AVX2 variant `<name>_avx2`.
fn method(m: Method, prelude: &TokenStream, runtime: &TokenStream) -> (TokenStream, TokenStream) {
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
    if ops < DISPATCH_MIN_OPS {
        let item = quote! {
            #doc_item
            #[inline]
            fn #ident(&self, #params) -> #ret {
                #prelude
                #body
            }
        };
        return (item, TokenStream::new());
    }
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

/// Emit the `Dynamics` impl body for one variant.
pub(super) fn functions(
    d: &Derivation,
    derived: &HashMap<Id, usize>,
    runtime: &TokenStream,
    prelude: TokenStream,
) -> Functions {
    let math = quote!(#runtime::math);
    let math = &math;
    let n = d.dof;
    let g = &d.graph;
    let st = stats(d);
    let hfull: Vec<Id> = d.mass.iter().flatten().copied().collect();
    let cfull: Vec<Id> = d.coriolis.iter().flatten().copied().collect();
    let mut methods = Vec::new();

    let (s, o) = body(g, &hfull, derived, math, true);
    let m = matrix(&o, n);
    methods.push(Method {
        name: "mass_matrix",
        summary: "H(q).",
        params: quote!(q: &[f64; DOF]),
        args: quote!(q),
        ret: quote!([[f64; DOF]; DOF]),
        body: quote! { #(#s)* #m },
        ops: st.mass_matrix,
    });
    let (s, o) = body(g, &cfull, derived, math, true);
    let m = matrix(&o, n);
    methods.push(Method {
        name: "coriolis_matrix",
        summary: "C(q, q̇).",
        params: quote!(q: &[f64; DOF], qd: &[f64; DOF]),
        args: quote!(q, qd),
        ret: quote!([[f64; DOF]; DOF]),
        body: quote! { #(#s)* #m },
        ops: st.coriolis_matrix,
    });
    let both: Vec<Id> = hfull.iter().chain(&cfull).copied().collect();
    let (s, o) = body(g, &both, derived, math, true);
    let mh = matrix(&o[..n * n], n);
    let mc = matrix(&o[n * n..], n);
    methods.push(Method {
        name: "mass_and_coriolis",
        summary: "H(q) and C(q, q̇), shared subexpressions computed once.",
        params: quote!(q: &[f64; DOF], qd: &[f64; DOF]),
        args: quote!(q, qd),
        ret: quote!(([[f64; DOF]; DOF], [[f64; DOF]; DOF])),
        body: quote! { #(#s)* (#mh, #mc) },
        ops: st.mass_and_coriolis,
    });
    let (s, o) = body(g, &d.gravity, derived, math, true);
    methods.push(Method {
        name: "gravity_torque",
        summary: "g(q).",
        params: quote!(q: &[f64; DOF]),
        args: quote!(q),
        ret: quote!([f64; DOF]),
        body: quote! { #(#s)* [#(#o),*] },
        ops: st.gravity_torque,
    });
    let (s, o) = body(g, &d.inverse, derived, math, true);
    methods.push(Method {
        name: "inverse_dynamics",
        summary: "τ = H q̈ + C q̇ + g, without forming H or C.",
        params: quote!(q: &[f64; DOF], qd: &[f64; DOF], qdd: &[f64; DOF]),
        args: quote!(q, qd, qdd),
        ret: quote!([f64; DOF]),
        body: quote! { #(#s)* [#(#o),*] },
        ops: st.inverse_dynamics,
    });
    let mut roots = d.forward.clone();
    roots.extend(&d.pivots);
    let (s, o) = body(g, &roots, derived, math, true);
    let (xs, ps) = o.split_at(n);
    let checks = ps.iter().enumerate().map(|(k, p)| {
        let k = Literal::usize_unsuffixed(k);
        quote! {
            let pivot = #p;
            if !(pivot > 0.0 && pivot.is_finite()) {
                return Err(SingularInertia { pivot: #k, value: pivot });
            }
        }
    });
    methods.push(Method {
        name: "forward_dynamics",
        summary: "q̈ = H⁻¹ (τ − C q̇ − g) by an unrolled LDLᵀ of H; `Err` on a non-positive pivot.",
        params: quote!(q: &[f64; DOF], qd: &[f64; DOF], tau: &[f64; DOF]),
        args: quote!(q, qd, tau),
        ret: quote!(Result<[f64; DOF], SingularInertia>),
        body: quote! { #(#s)* #(#checks)* Ok([#(#xs),*]) },
        ops: st.forward_dynamics,
    });
    let mut items = TokenStream::new();
    let mut inherent = TokenStream::new();
    for m in methods {
        let (item, inh) = method(m, &prelude, runtime);
        items.extend(item);
        inherent.extend(inh);
    }
    Functions { items, inherent }
}

/// Inherent methods of free-floating models: the momentum map and generalized Jacobians.
pub(super) fn inherent(
    d: &Derivation,
    derived: &HashMap<Id, usize>,
    math: &TokenStream,
    prelude: TokenStream,
) -> TokenStream {
    let g = &d.graph;
    let st = stats(d);
    let count = |n: Option<usize>| doc(&format!(" {}", ops_sentence(n.unwrap_or(0))));
    let mut items = TokenStream::new();
    if let Some((w, v)) = &d.base_twist {
        let roots: Vec<Id> = w.iter().chain(v.iter()).copied().collect();
        let (s, o) = body(g, &roots, derived, math, true);
        let (ow, ov) = o.split_at(3);
        let count = count(st.base_twist);
        items.extend(quote! {
            /// Momentum map: the base twist implied by the joint rates under zero
            /// momentum, `(ω₀, v₀)` — angular velocity of the base and velocity of the base
            /// frame origin, both in base-frame components.
            #count
            pub fn base_twist(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> ([f64; 3], [f64; 3]) {
                #prelude
                #(#s)*
                ([#(#ow),*], [#(#ov),*])
            }
        });
    }
    if !d.leaf_jacobians.is_empty() {
        let nl = d.leaf_jacobians.len();
        let roots = leaf_jacobian_entries(d);
        let (s, o) = body(g, &roots, derived, math, true);
        let n = d.dof;
        let leaves = o.chunks(6 * n).map(|leaf| {
            let rows = leaf.chunks(n).map(|r| quote!([#(#r),*]));
            quote!([#(#rows),*])
        });
        let nl_lit = Literal::usize_unsuffixed(nl);
        let count = count(st.generalized_jacobians);
        items.extend(quote! {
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
        });
    }
    items
}

/// `Dynamics::floating_base_twist` of a free-floating model: its inherent `base_twist`
/// (nothing for other models, which keep the trait's `None`).
pub(super) fn floating_base_twist(d: &Derivation, ty: TokenStream) -> TokenStream {
    if d.base_twist.is_none() {
        return TokenStream::new();
    }
    quote! {
        fn floating_base_twist(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> Option<([f64; 3], [f64; 3])> {
            Some(#ty::base_twist(self, q, qd))
        }
    }
}
