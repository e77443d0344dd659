//! Exact trigonometric simplification: the Fourier (multiple-angle) canonical form.
//!
//! Every entry of `H` that is a polynomial in `sin qᵢ`, `cos qᵢ`, parameters and
//! prismatic coordinates has a unique expansion
//!
//! ```text
//! Σ_k  a_k(params) · cos(k · q)  +  b_k(params) · sin(k · q),   k ∈ ℤⁿ, first non-zero kᵢ > 0
//! ```
//!
//! obtained with the product-to-sum identities. The form is canonical, so identities
//! such as `sin² + cos² = 1` are applied exactly and nothing like them is left over: the
//! paper's robot comes out as `H₁₁ = c + a cos θ₁ + b cos θ₂ + d cos(θ₁ + θ₂)`.
//!
//! Coefficients are polynomials over *atoms*: parameters, prismatic coordinates, and any
//! parameter-only subexpression that is not a polynomial (such as `1 / total mass`).
//! Expansion is attempted with a size limit and abandoned (the recursive form is kept)
//! when an entry would grow past it or is not polynomial in the trigonometric terms
//! (e.g. a free-attitude base, whose reduction divides by a configuration-dependent
//! pivot).

use super::derivation::{Derivation, Mode};
use crate::expr::{Graph, Id, Node, Var};
use std::collections::{BTreeMap, HashMap};
use std::fmt::Write;

/// Monomial over atoms: sorted `(atom, power)` pairs.
pub type Monomial = Vec<(Id, u32)>;
/// Polynomial over atoms.
pub type Coeff = BTreeMap<Monomial, f64>;

/// `(frequency vector, is_sin)`.
pub type Harmonic = (Vec<i32>, bool);

/// A trigonometric polynomial in canonical form.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrigPoly {
    pub terms: BTreeMap<Harmonic, Coeff>,
}

/// Upper bound on stored monomials in one polynomial during expansion.
pub const MAX_TERMS: usize = 4096;

fn mono_mul(a: &Monomial, b: &Monomial) -> Monomial {
    let mut out: Monomial = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        if j == b.len() || (i < a.len() && a[i].0 < b[j].0) {
            out.push(a[i]);
            i += 1;
        } else if i == a.len() || b[j].0 < a[i].0 {
            out.push(b[j]);
            j += 1;
        } else {
            out.push((a[i].0, a[i].1 + b[j].1));
            i += 1;
            j += 1;
        }
    }
    out
}

fn coeff_add(into: &mut Coeff, from: &Coeff, scale: f64) {
    for (m, &c) in from {
        let e = into.entry(m.clone()).or_insert(0.0);
        *e += scale * c;
        if *e == 0.0 {
            into.remove(m);
        }
    }
}

fn coeff_mul(a: &Coeff, b: &Coeff, scale: f64) -> Coeff {
    let mut out = Coeff::new();
    for (ma, &ca) in a {
        for (mb, &cb) in b {
            let m = mono_mul(ma, mb);
            let e = out.entry(m.clone()).or_insert(0.0);
            *e += scale * ca * cb;
            if *e == 0.0 {
                out.remove(&m);
            }
        }
    }
    out
}

impl TrigPoly {
    fn constant(c: f64, n: usize) -> Self {
        let mut p = TrigPoly::default();
        if c != 0.0 {
            let mut coeff = Coeff::new();
            coeff.insert(Vec::new(), c);
            p.terms.insert((vec![0; n], false), coeff);
        }
        p
    }

    fn atom(id: Id, n: usize) -> Self {
        let mut p = TrigPoly::default();
        let mut coeff = Coeff::new();
        coeff.insert(vec![(id, 1)], 1.0);
        p.terms.insert((vec![0; n], false), coeff);
        p
    }

    fn harmonic(i: usize, is_sin: bool, n: usize) -> Self {
        let mut f = vec![0; n];
        f[i] = 1;
        let mut p = TrigPoly::default();
        let mut coeff = Coeff::new();
        coeff.insert(Vec::new(), 1.0);
        p.terms.insert((f, is_sin), coeff);
        p
    }

    /// Number of stored monomials.
    pub fn size(&self) -> usize {
        self.terms.values().map(|c| c.len()).sum()
    }

    fn add_term(&mut self, mut f: Vec<i32>, is_sin: bool, c: &Coeff, scale: f64) {
        let first = f.iter().copied().find(|&x| x != 0);
        let mut scale = scale;
        match first {
            None if is_sin => return, // sin 0 = 0
            None => {}
            Some(x) if x < 0 => {
                f.iter_mut().for_each(|x| *x = -*x);
                if is_sin {
                    scale = -scale;
                }
            }
            _ => {}
        }
        let key = (f, is_sin);
        let entry = self.terms.entry(key.clone()).or_default();
        coeff_add(entry, c, scale);
        if entry.is_empty() {
            self.terms.remove(&key);
        }
    }

    fn add(&self, other: &TrigPoly, scale: f64) -> TrigPoly {
        let mut out = self.clone();
        for ((f, s), c) in &other.terms {
            out.add_term(f.clone(), *s, c, scale);
        }
        out
    }

    fn mul(&self, other: &TrigPoly) -> TrigPoly {
        let mut out = TrigPoly::default();
        for ((f1, s1), c1) in &self.terms {
            for ((f2, s2), c2) in &other.terms {
                let zero1 = f1.iter().all(|&x| x == 0);
                let zero2 = f2.iter().all(|&x| x == 0);
                if zero1 || zero2 {
                    // 1 · term: no product-to-sum needed.
                    let c = coeff_mul(c1, c2, 1.0);
                    let (f, s) = if zero1 { (f2, *s2) } else { (f1, *s1) };
                    out.add_term(f.clone(), s, &c, 1.0);
                    continue;
                }
                let c = coeff_mul(c1, c2, 0.5);
                let sum: Vec<i32> = f1.iter().zip(f2).map(|(a, b)| a + b).collect();
                let diff: Vec<i32> = f1.iter().zip(f2).map(|(a, b)| a - b).collect();
                match (s1, s2) {
                    (false, false) => {
                        out.add_term(diff, false, &c, 1.0);
                        out.add_term(sum, false, &c, 1.0);
                    }
                    (true, true) => {
                        out.add_term(diff, false, &c, 1.0);
                        out.add_term(sum, false, &c, -1.0);
                    }
                    (true, false) => {
                        // sin a cos b = ½ [sin(a+b) + sin(a−b)]
                        out.add_term(sum, true, &c, 1.0);
                        out.add_term(diff, true, &c, 1.0);
                    }
                    (false, true) => {
                        // cos a sin b = ½ [sin(a+b) − sin(a−b)]
                        out.add_term(sum, true, &c, 1.0);
                        out.add_term(diff, true, &c, -1.0);
                    }
                }
            }
        }
        out
    }

    /// `TrigPoly::prune` for callers outside the crate.
    pub fn prune_public(&mut self, rel: f64) {
        self.prune(rel)
    }

    /// Drop numerically cancelled terms: constants whose magnitude is below `rel` times
    /// the largest constant in the polynomial (only meaningful for folded constants).
    fn prune(&mut self, rel: f64) {
        let max = self
            .terms
            .values()
            .flat_map(|c| c.values())
            .fold(0.0f64, |m, c| m.max(c.abs()));
        let tol = rel * max;
        for c in self.terms.values_mut() {
            c.retain(|_, v| v.abs() > tol);
        }
        self.terms.retain(|_, c| !c.is_empty());
    }
}

/// Expand graph nodes into trigonometric polynomials over `n` angle coordinates.
/// Returns `None` when a node is not polynomial in `sin`/`cos` of coordinates or grows too
/// large.
pub fn expand(graph: &mut Graph, roots: &[Id], n: usize) -> Option<Vec<TrigPoly>> {
    let order = graph.postorder(roots, |_| false);
    let mut memo: HashMap<Id, TrigPoly> = HashMap::new();
    for id in order {
        let p = if !graph.is_stateful(id) {
            match graph.node(id) {
                Node::Const(b) => TrigPoly::constant(f64::from_bits(b), n),
                _ => TrigPoly::atom(id, n),
            }
        } else {
            match graph.node(id) {
                Node::Var(Var::Q(_)) | Node::Var(Var::Qd(_)) | Node::Var(Var::Qdd(_)) => {
                    TrigPoly::atom(id, n)
                }
                Node::Add(a, b) => memo[&a].add(&memo[&b], 1.0),
                Node::Neg(a) => TrigPoly::default().add(&memo[&a], -1.0),
                Node::Mul(a, b) => memo[&a].mul(&memo[&b]),
                Node::Div(a, b) if !graph.is_stateful(b) => {
                    let one = graph.one();
                    let inv = graph.div(one, b);
                    memo[&a].mul(&TrigPoly::atom(inv, n))
                }
                Node::Sin(a) | Node::Cos(a) => match graph.node(a) {
                    Node::Var(Var::Q(i)) => {
                        TrigPoly::harmonic(i as usize, matches!(graph.node(id), Node::Sin(_)), n)
                    }
                    _ => return None,
                },
                _ => return None,
            }
        };
        if p.size() > MAX_TERMS {
            return None;
        }
        memo.insert(id, p);
    }
    Some(roots.iter().map(|r| memo[r].clone()).collect())
}

/// Rebuild a trigonometric polynomial as graph nodes. `cs` memoises `(cos k·q, sin k·q)`
/// built from `sin qᵢ`, `cos qᵢ` by the angle-addition formulas.
pub fn rebuild(graph: &mut Graph, p: &TrigPoly, cs: &mut HashMap<Vec<i32>, (Id, Id)>) -> Id {
    let mut total = graph.zero();
    for ((f, is_sin), coeff) in &p.terms {
        let mut c = graph.zero();
        for (mono, &v) in coeff {
            let mut t = graph.constant(v);
            for &(atom, pow) in mono {
                for _ in 0..pow {
                    t = graph.mul(t, atom);
                }
            }
            c = graph.add(c, t);
        }
        let (cosf, sinf) = cos_sin(graph, f, cs);
        let h = if *is_sin { sinf } else { cosf };
        let term = graph.mul(c, h);
        total = graph.add(total, term);
    }
    total
}

fn cos_sin(graph: &mut Graph, f: &[i32], cs: &mut HashMap<Vec<i32>, (Id, Id)>) -> (Id, Id) {
    if let Some(&v) = cs.get(f) {
        return v;
    }
    let Some(i) = f.iter().position(|&x| x != 0) else {
        let one = graph.one();
        let zero = graph.zero();
        return (one, zero);
    };
    let sign = f[i].signum();
    let mut rest = f.to_vec();
    rest[i] -= sign;
    let (cr, sr) = cos_sin(graph, &rest, cs);
    let q = graph.var(Var::Q(i as u32));
    let (ci, si) = (graph.cos(q), graph.sin(q));
    let si = if sign < 0 { graph.neg(si) } else { si };
    // cos(r + x) = cos r cos x − sin r sin x ; sin(r + x) = sin r cos x + cos r sin x
    let a = graph.mul(cr, ci);
    let b = graph.mul(sr, si);
    let cosf = graph.sub(a, b);
    let c = graph.mul(sr, ci);
    let d = graph.mul(cr, si);
    let sinf = graph.add(c, d);
    cs.insert(f.to_vec(), (cosf, sinf));
    (cosf, sinf)
}

/// Relative size below which a folded coefficient is numerical cancellation noise.
///
/// Decision: with the URDF's numbers folded in, exact cancellations can leave residues of
/// a few ulps (e.g. `0.1·3 − 0.3`). Coefficients below 1e-13 of the entry's largest are
/// dropped; a real term that small would change H by less than 1e-13 relative, far
/// inside the 1e-9 the tests require.
pub const PRUNE_RELATIVE: f64 = 1e-13;

/// Try to replace `H` by its expanded form. Returns the new upper-and-lower entries.
pub fn expand_mass_matrix(d: &mut Derivation, mode: Mode) -> Option<Vec<Vec<Id>>> {
    let n = d.dof;
    let upper: Vec<Id> = (0..n)
        .flat_map(|i| (i..n).map(move |j| (i, j)))
        .map(|(i, j)| d.mass[i][j])
        .collect();
    let mut polys = expand(&mut d.graph, &upper, n)?;
    if mode == Mode::Specialized {
        polys.iter_mut().for_each(|p| p.prune(PRUNE_RELATIVE));
    }
    let mut cs = HashMap::new();
    let mut out = vec![vec![d.graph.zero(); n]; n];
    let pairs = (0..n).flat_map(|i| (i..n).map(move |j| (i, j)));
    for ((i, j), p) in pairs.zip(&polys) {
        let id = rebuild(&mut d.graph, p, &mut cs);
        out[i][j] = id;
        out[j][i] = id;
    }
    Some(out)
}

/// Format a number compactly with `sig` significant digits.
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-4..1e6).contains(&a) {
        let s = format!("{:.6}", x);
        let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
        if s == "-0" || s == "0" {
            format!("{x:.6e}")
        } else {
            s
        }
    } else {
        format!("{x:.6e}")
    }
}

/// Render a polynomial with coordinate symbols `names` (for `q`) and `dnames` (for `q̇`),
/// atoms rendered by `atom`.
pub fn render(
    p: &TrigPoly,
    graph: &Graph,
    names: &[String],
    dnames: &[String],
    atom: &dyn Fn(Id) -> String,
) -> String {
    let mut out = String::new();
    // Constant term first, then by harmonic.
    let mut keys: Vec<&Harmonic> = p.terms.keys().collect();
    keys.sort_by_key(|(f, s)| {
        (
            f.iter().map(|x| x.unsigned_abs()).sum::<u32>(),
            *s,
            std::cmp::Reverse(f.iter().map(|x| x.abs()).collect::<Vec<_>>()),
        )
    });
    for key in keys {
        let (f, is_sin) = key;
        let harmonic = harmonic_text(f, *is_sin, names);
        for (m, &c) in &p.terms[key] {
            let neg = c < 0.0;
            let sep = if out.is_empty() {
                if neg {
                    "−"
                } else {
                    ""
                }
            } else if neg {
                " − "
            } else {
                " + "
            };
            let monomial = monomial_text(m, graph, names, dnames, atom);
            let body = term_text(c.abs(), &monomial, &harmonic);
            let _ = write!(out, "{sep}{body}");
        }
    }
    if out.is_empty() {
        out.push('0');
    }
    out
}

/// `cos(…)` or `sin(…)` of the frequency vector `f` over the coordinates `names`, such as
/// `cos(θ₁ − 2θ₂)`; empty for the constant harmonic.
fn harmonic_text(f: &[i32], is_sin: bool, names: &[String]) -> String {
    if f.iter().all(|&x| x == 0) {
        return String::new();
    }
    let mut arg = String::new();
    for (i, &k) in f.iter().enumerate() {
        if k == 0 {
            continue;
        }
        let sign = if k < 0 {
            " − "
        } else if arg.is_empty() {
            ""
        } else {
            " + "
        };
        let mag = k.unsigned_abs();
        let _ = write!(
            arg,
            "{}{}{}",
            if arg.is_empty() && k < 0 { "−" } else { sign },
            if mag == 1 {
                String::new()
            } else {
                format!("{mag}")
            },
            names[i]
        );
    }
    format!("{}({})", if is_sin { "sin" } else { "cos" }, arg)
}

/// A monomial as `a·b^2`: coordinates by `names`, rates by `dnames`, other atoms by `atom`.
fn monomial_text(
    m: &Monomial,
    graph: &Graph,
    names: &[String],
    dnames: &[String],
    atom: &dyn Fn(Id) -> String,
) -> String {
    m.iter()
        .map(|&(a, pw)| {
            let s = match graph.node(a) {
                Node::Var(Var::Q(i)) => names[i as usize].clone(),
                Node::Var(Var::Qd(i)) => dnames[i as usize].clone(),
                _ => atom(a),
            };
            if pw == 1 {
                s
            } else {
                format!("{s}^{pw}")
            }
        })
        .collect::<Vec<_>>()
        .join("·")
}

/// One term without its sign: the magnitude `mag` (omitted when 1 and there is a
/// monomial), the monomial, then the harmonic, joined by `·`.
fn term_text(mag: f64, monomial: &str, harmonic: &str) -> String {
    let mut body = String::new();
    if monomial.is_empty() || mag != 1.0 {
        body.push_str(&fmt_num(mag));
    }
    if !monomial.is_empty() {
        if !body.is_empty() {
            body.push('·');
        }
        body.push_str(monomial);
    }
    if !harmonic.is_empty() {
        if body == "1" {
            body.clear();
        } else {
            body.push('·');
        }
        body.push_str(harmonic);
    }
    body
}

/// Replace `C` by its expanded form when that needs fewer operations.
pub fn expand_coriolis(d: &mut Derivation, mode: Mode) {
    let n = d.dof;
    let flat: Vec<Id> = d.coriolis.iter().flatten().copied().collect();
    if let Some(better) = expand_if_cheaper(d, &flat, mode) {
        d.coriolis = better.chunks(n).map(|r| r.to_vec()).collect();
    }
}

/// The expanded form of `roots`, if it exists and needs fewer operations.
pub fn expand_if_cheaper(d: &mut Derivation, flat: &[Id], mode: Mode) -> Option<Vec<Id>> {
    expand_if_cheaper_with(d, flat, &[], mode)
}

/// The expanded form of `flat`, if it exists and needs fewer operations evaluated together
/// with `with` (e.g. the bias of the fused `mass_and_bias` with the entries of `H`).
pub fn expand_if_cheaper_with(
    d: &mut Derivation,
    flat: &[Id],
    with: &[Id],
    mode: Mode,
) -> Option<Vec<Id>> {
    let n = d.dof;
    let mut polys = expand(&mut d.graph, flat, n)?;
    if mode == Mode::Specialized {
        polys.iter_mut().for_each(|p| p.prune(PRUNE_RELATIVE));
    }
    let mut cs = HashMap::new();
    let rebuilt: Vec<Id> = polys
        .iter()
        .map(|p| rebuild(&mut d.graph, p, &mut cs))
        .collect();
    let g = &d.graph;
    let free = |id: Id| !g.is_stateful(id);
    let ops = |roots: &[Id]| g.op_count(&[with, roots].concat(), free).total();
    (ops(&rebuilt) <= ops(flat)).then_some(rebuilt)
}
