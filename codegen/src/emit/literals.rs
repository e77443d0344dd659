//! Data as tokens: `f64` literals, doc attributes and their operation-count sentences.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

/// `x` as an `f64` literal.
pub(super) fn lit_f64(x: f64) -> TokenStream {
    // Shortest representation that round-trips, always with a decimal point or exponent.
    let s = format!("{:?}", x.abs());
    let lit: TokenStream = format!("{s}_f64").parse().expect("float literal");
    if x < 0.0 {
        quote!((-#lit))
    } else {
        lit
    }
}

/// `"N operations."` for a doc comment.
pub(super) fn ops_sentence(n: usize) -> String {
    if n == 1 {
        "1 operation.".into()
    } else {
        format!("{n} operations.")
    }
}

/// `#[doc = s]`, with `s` an escaped string literal.
pub(super) fn doc(s: &str) -> TokenStream {
    let lit = Literal::string(s);
    quote!(#[doc = #lit])
}
