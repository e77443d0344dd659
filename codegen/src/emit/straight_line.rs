//! Straight-line function bodies: `let` bindings for shared subexpressions and `sin_cos`
//! pairs, then one expression per output, with minimal parentheses.

use super::literals::lit_f64;
use crate::expr::{Graph, Id, Node, Var};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};
use std::collections::HashMap;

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
            Node::Add(a, b) => self.build_add(a, b),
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

    /// `a + b`, written `a − x` when `b` is an unbound `−x` (or `b − y` when `a` is an
    /// unbound `−y`).
    fn build_add(&self, a: Id, b: Id) -> (TokenStream, u8) {
        // a + (−x) → a − x
        let (x, neg) = match self.g.node(b) {
            Node::Neg(x) if !self.bound.contains_key(&b) && !self.derived.contains_key(&b) => {
                (x, true)
            }
            _ => (b, false),
        };
        let (a, x) = if !neg {
            match self.g.node(a) {
                Node::Neg(y) if !self.bound.contains_key(&a) && !self.derived.contains_key(&a) => {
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
}

/// `e` (of precedence `p`) in parentheses when an operand position needs at least `min`.
fn paren((e, p): (TokenStream, u8), min: u8) -> TokenStream {
    if p < min {
        quote!((#e))
    } else {
        e
    }
}

/// Straight-line body: statements plus one expression per root.
pub(super) fn body(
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

pub(super) fn matrix(outs: &[TokenStream], n: usize) -> TokenStream {
    let rows = (0..n).map(|i| {
        let row = &outs[i * n..(i + 1) * n];
        quote!([#(#row),*])
    });
    quote!([#(#rows),*])
}
