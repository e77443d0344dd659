//! Rust emission: syntax trees built with `quote`, checked by `syn`, formatted by
//! `prettyplease`.
//!
//! Nothing from a model file reaches the output except through [`crate::model::sanitize`]d
//! identifiers and string literals built by `proc_macro2::Literal::string` (which
//! escapes quotes, backslashes and control characters), so a hostile link name cannot
//! inject code.

use crate::derive::{self, Dynamics, Mode, Strategy};
use crate::error::{Error, Result};
use crate::expr::{Graph, Id, Node, Var};
use crate::model::{Base, JointKind, Model};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::HashMap;

/// Options for emission.
#[derive(Clone, Debug)]
pub struct EmitOptions {
    /// Path of the runtime crate that defines `Dynamics` (default `::fxt_control`).
    pub runtime: String,
}

impl Default for EmitOptions {
    fn default() -> Self {
        Self {
            runtime: "::fxt_control".into(),
        }
    }
}

/// Everything derived for one model: both variants.
pub struct Derived {
    pub parametric: Dynamics,
    pub specialized: Dynamics,
}

/// Derive both variants of a model.
pub fn derive_all(model: &Model) -> Result<Derived> {
    Ok(Derived {
        parametric: derive::derive(model, Mode::Parametric)?,
        specialized: derive::derive(model, Mode::Specialized)?,
    })
}

/// Operation counts of one variant, per generated function (what one call evaluates).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Stats {
    pub mass_matrix: usize,
    pub coriolis_matrix: usize,
    pub mass_and_coriolis: usize,
    pub gravity_torque: usize,
    pub inverse_dynamics: usize,
    /// The solve and the LDLᵀ pivots it checks.
    pub forward_dynamics: usize,
    /// Free-floating models only.
    pub base_twist: Option<usize>,
    /// Spatial free-floating models only.
    pub generalized_jacobians: Option<usize>,
}

/// Operation counts (add + mul + div + sqrt + sin/cos, shared subexpressions counted once;
/// parameter-only work is free: it is folded in, or precomputed by `Model::new`).
pub fn stats(d: &Dynamics) -> Stats {
    let g = &d.graph;
    let ops = |roots: &[Id]| g.op_count(roots, |id| !g.is_stateful(id)).total();
    let c: Vec<Id> = d.coriolis.iter().flatten().copied().collect();
    let mut fwd = d.forward.clone();
    fwd.extend(&d.pivots);
    Stats {
        mass_matrix: ops(&upper(&d.mass)),
        coriolis_matrix: ops(&c),
        mass_and_coriolis: d.mass_and_coriolis_ops(),
        gravity_torque: ops(&d.gravity),
        inverse_dynamics: ops(&d.inverse),
        forward_dynamics: ops(&fwd),
        base_twist: d.base_twist.map(|(w, v)| ops(&[w, v].concat())),
        generalized_jacobians: (!d.leaf_jacobians.is_empty())
            .then(|| ops(&leaf_jacobian_entries(d))),
    }
}

/// Every entry of the generalized Jacobians, leaf by leaf, row-major.
fn leaf_jacobian_entries(d: &Dynamics) -> Vec<Id> {
    d.leaf_jacobians
        .iter()
        .flat_map(|(_, rows)| rows.iter().flatten().copied())
        .collect()
}

/// `"N operations."` for a doc comment.
fn ops_sentence(n: usize) -> String {
    if n == 1 {
        "1 operation.".into()
    } else {
        format!("{n} operations.")
    }
}

fn upper(m: &[Vec<Id>]) -> Vec<Id> {
    let n = m.len();
    (0..n)
        .flat_map(|i| (i..n).map(move |j| (i, j)))
        .map(|(i, j)| m[i][j])
        .collect()
}

fn lit_f64(x: f64) -> TokenStream {
    // Shortest representation that round-trips, always with a decimal point or exponent.
    let s = format!("{:?}", x.abs());
    let lit: TokenStream = format!("{s}_f64").parse().expect("float literal");
    if x < 0.0 {
        quote!((-#lit))
    } else {
        lit
    }
}

/// Precedence levels for minimal parentheses.
const P_ADD: u8 = 1;
const P_MUL: u8 = 2;
const P_UNARY: u8 = 3;
const P_ATOM: u8 = 4;

struct Emitter<'a> {
    g: &'a Graph,
    /// Nodes that are read from `derived[k]` (parametric) instead of computed.
    derived: &'a HashMap<Id, usize>,
    /// Nodes already bound to a name, with their expression.
    bound: HashMap<Id, (TokenStream, u8)>,
    uses: HashMap<Id, usize>,
    stmts: Vec<TokenStream>,
    counter: usize,
    math: TokenStream,
    /// Treat parameter-only nodes as leaves (they are constants or `derived` entries).
    skip_stateless: bool,
}

impl<'a> Emitter<'a> {
    fn new(g: &'a Graph, derived: &'a HashMap<Id, usize>, math: TokenStream) -> Self {
        Self {
            g,
            derived,
            bound: HashMap::new(),
            uses: HashMap::new(),
            stmts: Vec::new(),
            counter: 0,
            math,
            skip_stateless: true,
        }
    }

    fn is_leaf(&self, id: Id) -> bool {
        matches!(
            self.g.node(id),
            Node::Const(_) | Node::Var(_) | Node::Param(_)
        ) || self.derived.contains_key(&id)
    }

    /// Prepare bindings for the nodes needed by `roots`.
    fn prepare(&mut self, roots: &[Id]) {
        let skip = self.skip_stateless;
        let order = self.g.postorder(roots, |id| {
            self.derived.contains_key(&id) || (skip && !self.g.is_stateful(id))
        });
        for &id in &order {
            for c in self.g.children(id) {
                *self.uses.entry(c).or_insert(0) += 1;
            }
        }
        for &r in roots {
            *self.uses.entry(r).or_insert(0) += 2;
        }
        for id in order {
            if self.is_leaf(id) || self.bound.contains_key(&id) {
                continue;
            }
            match self.g.node(id) {
                Node::Sin(x) | Node::Cos(x) => {
                    let (arg, _) = self.expr(x);
                    let n = self.counter;
                    self.counter += 1;
                    let s = format_ident!("s{}", n);
                    let c = format_ident!("c{}", n);
                    let math = &self.math;
                    self.stmts
                        .push(quote! { let (#s, #c) = #math::sin_cos(#arg); });
                    if let Some(sid) = self.g.find(Node::Sin(x)) {
                        self.bound.insert(sid, (quote!(#s), P_ATOM));
                    }
                    if let Some(cid) = self.g.find(Node::Cos(x)) {
                        self.bound.insert(cid, (quote!(#c), P_ATOM));
                    }
                }
                _ => {
                    if self.uses.get(&id).copied().unwrap_or(0) >= 2 {
                        let (e, _) = self.build(id);
                        let name = format_ident!("x{}", self.counter);
                        self.counter += 1;
                        self.stmts.push(quote! { let #name = #e; });
                        self.bound.insert(id, (quote!(#name), P_ATOM));
                    }
                }
            }
        }
    }

    /// Expression for a node (bound name, leaf, or inlined).
    fn expr(&self, id: Id) -> (TokenStream, u8) {
        if let Some(b) = self.bound.get(&id) {
            return b.clone();
        }
        if let Some(&k) = self.derived.get(&id) {
            let k = Literal::usize_unsuffixed(k);
            return (quote!(d[#k]), P_ATOM);
        }
        self.build(id)
    }

    fn build(&self, id: Id) -> (TokenStream, u8) {
        let paren = |(e, p): (TokenStream, u8), min: u8| -> TokenStream {
            if p < min {
                quote!((#e))
            } else {
                e
            }
        };
        match self.g.node(id) {
            Node::Const(b) => {
                let x = f64::from_bits(b);
                let p = if x < 0.0 { P_UNARY } else { P_ATOM };
                (lit_f64(x), p)
            }
            Node::Param(i) => {
                let i = Literal::usize_unsuffixed(i as usize);
                (quote!(p[#i]), P_ATOM)
            }
            Node::Var(v) => {
                let (name, i) = match v {
                    Var::Q(i) => ("q", i),
                    Var::Qd(i) => ("qd", i),
                    Var::Qdd(i) => ("qdd", i),
                    Var::Tau(i) => ("tau", i),
                };
                let name = Ident::new(name, Span::call_site());
                let i = Literal::usize_unsuffixed(i as usize);
                (quote!(#name[#i]), P_ATOM)
            }
            Node::Add(a, b) => {
                // a + (−x) → a − x
                let (x, neg) = match self.g.node(b) {
                    Node::Neg(x)
                        if !self.bound.contains_key(&b) && !self.derived.contains_key(&b) =>
                    {
                        (x, true)
                    }
                    _ => (b, false),
                };
                let (a, x) = if !neg {
                    match self.g.node(a) {
                        Node::Neg(y)
                            if !self.bound.contains_key(&a) && !self.derived.contains_key(&a) =>
                        {
                            let l = paren(self.expr(b), P_ADD);
                            let r = paren(self.expr(y), P_MUL);
                            return (quote!(#l - #r), P_ADD);
                        }
                        _ => (a, x),
                    }
                } else {
                    (a, x)
                };
                let l = paren(self.expr(a), P_ADD);
                if neg {
                    let r = paren(self.expr(x), P_MUL);
                    (quote!(#l - #r), P_ADD)
                } else {
                    let r = paren(self.expr(x), P_ADD);
                    (quote!(#l + #r), P_ADD)
                }
            }
            Node::Mul(a, b) => {
                let l = paren(self.expr(a), P_MUL);
                let r = paren(self.expr(b), P_UNARY);
                (quote!(#l * #r), P_MUL)
            }
            Node::Div(a, b) => {
                let l = paren(self.expr(a), P_MUL);
                let r = paren(self.expr(b), P_ATOM);
                (quote!(#l / #r), P_MUL)
            }
            Node::Neg(a) => {
                let e = paren(self.expr(a), P_UNARY);
                (quote!(-#e), P_UNARY)
            }
            Node::Sqrt(a) => {
                let e = self.expr(a).0;
                let math = &self.math;
                (quote!(#math::sqrt(#e)), P_ATOM)
            }
            Node::Sin(_) | Node::Cos(_) => unreachable!("trig nodes are bound in prepare"),
        }
    }
}

/// Straight-line body: statements plus one expression per root.
fn body(
    g: &Graph,
    roots: &[Id],
    derived: &HashMap<Id, usize>,
    math: &TokenStream,
    skip_stateless: bool,
) -> (Vec<TokenStream>, Vec<TokenStream>) {
    let mut e = Emitter::new(g, derived, math.clone());
    e.skip_stateless = skip_stateless;
    e.prepare(roots);
    let outs = roots.iter().map(|&r| e.expr(r).0).collect();
    (e.stmts, outs)
}

fn matrix(outs: &[TokenStream], n: usize) -> TokenStream {
    let rows = (0..n).map(|i| {
        let row = &outs[i * n..(i + 1) * n];
        quote!([#(#row),*])
    });
    quote!([#(#rows),*])
}

/// Parameter-only nodes that stateful code reads: the `derived` cache of `Model`.
fn derived_nodes(d: &Dynamics, roots: &[Id]) -> Vec<Id> {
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

struct Functions {
    /// Items of the `Dynamics` impl.
    items: TokenStream,
    /// Inherent items: the bodies and AVX2 variants of dispatched functions.
    inherent: TokenStream,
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
fn functions(
    d: &Dynamics,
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
fn inherent(
    d: &Dynamics,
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
fn floating_base_twist(d: &Dynamics, ty: TokenStream) -> TokenStream {
    if d.base_twist.is_none() {
        return TokenStream::new();
    }
    quote! {
        fn floating_base_twist(&self, q: &[f64; DOF], qd: &[f64; DOF]) -> Option<([f64; 3], [f64; 3])> {
            Some(#ty::base_twist(self, q, qd))
        }
    }
}

fn doc(s: &str) -> TokenStream {
    let lit = Literal::string(s);
    quote!(#[doc = #lit])
}

/// Emit the Rust module for one model.
pub fn emit_module(model: &Model, derived: &Derived, opts: &EmitOptions) -> Result<TokenStream> {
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
    crate::params_guard::check_urdf_params(model, pd, &dnodes)?;
    let ranges: Vec<TokenStream> = crate::params_guard::param_ranges(model)
        .into_iter()
        .map(|(lo, hi)| {
            let (lo, hi) = (lit_f64(lo), lit_f64(hi));
            quote!((#lo, #hi))
        })
        .collect();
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

            /// The model with run-time parameters. Parameter-only subexpressions are
            /// computed once, in [`Model::new`].
            #[derive(Clone, Debug)]
            pub struct Model {
                params: Params,
                derived: [f64; #nd_lit],
            }

            impl Model {
                #new_doc
                /// An error if a parameter is not finite or outside [`Params::RANGES`], or
                /// the parameters make a subexpression non-finite.
                pub fn new(params: Params) -> Result<Self, #runtime::ParamsError> {
                    params.check()?;
                    let p = &params.to_array();
                    #(#dstmts)*
                    let derived = [#(#douts),*];
                    #runtime::params::check_derived(&derived)?;
                    Ok(Model { params, derived })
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
                    Self::new(Params::URDF).expect("fxt-codegen checked the URDF's parameters")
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
                fn parametric(values: &[f64], inertia_scale: f64) -> Result<Model, #runtime::ParamsError> {
                    let a: [f64; PARAM_COUNT] = values.try_into().map_err(|_| #runtime::ParamsError::Count {
                        expected: PARAM_COUNT,
                        found: values.len(),
                    })?;
                    Model::new(Params::from_array(a).with_inertia_scaled(inertia_scale))
                }
            }
        }
    };
    Ok(tokens)
}

/// `CoordinateInfo` literals of every coordinate (names and numbers as data: escaped
/// string literals and f64 literals, never pasted tokens).
fn coordinate_info(model: &Model, runtime: &syn::Path) -> Vec<TokenStream> {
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
fn inertial_param_ids(model: &Model) -> Vec<usize> {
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

/// Format a token stream as a Rust file with prettyplease (after checking it parses).
pub fn format_file(tokens: TokenStream, model: &str) -> Result<String> {
    let file: syn::File = syn::parse2(tokens).map_err(|e| Error::Emit {
        model: model.to_string(),
        message: e.to_string(),
    })?;
    Ok(prettyplease::unparse(&file))
}

/// The straight-line evaluation of `roots` as readable text (`let` bindings, then the
/// outputs `out[k]`), for `codegen show` on models without a compact expanded form.
pub fn straight_line_text(g: &Graph, roots: &[Id]) -> String {
    let empty = HashMap::new();
    let math = quote!(math);
    let (stmts, outs) = body(g, roots, &empty, &math, true);
    let outs = outs.iter().enumerate().map(|(k, o)| {
        let k = Literal::usize_unsuffixed(k);
        quote!(out[#k] = #o;)
    });
    let tokens = quote! { fn straight_line() { #(#stmts)* #(#outs)* } };
    match syn::parse2::<syn::File>(tokens) {
        Ok(f) => {
            let text = prettyplease::unparse(&f);
            text.lines()
                .filter(|l| !l.starts_with("fn ") && *l != "}")
                .map(|l| format!("  {}\n", l.trim_start()))
                .collect()
        }
        Err(e) => format!("  (cannot format: {e})\n"),
    }
}
