//! Rust emission: syntax trees built with `quote`, checked by `syn`, formatted by
//! `prettyplease`.
//!
//! Nothing from a model file reaches the output except through [`crate::model::sanitize`]d
//! identifiers and string literals built by `proc_macro2::Literal::string` (which
//! escapes quotes, backslashes and control characters), so a hostile link name cannot
//! inject code.

mod items;
mod methods;
mod stats;
mod straight_line;

use crate::error::{Error, Result};
use crate::expr::{Graph, Id};
use proc_macro2::{Literal, TokenStream};
use quote::quote;
use std::collections::HashMap;
use straight_line::body;

pub use items::emit_module;
pub use methods::DISPATCH_MIN_OPS;
pub use stats::{stats, Stats};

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

/// `"N operations."` for a doc comment.
fn ops_sentence(n: usize) -> String {
    if n == 1 {
        "1 operation.".into()
    } else {
        format!("{n} operations.")
    }
}

fn doc(s: &str) -> TokenStream {
    let lit = Literal::string(s);
    quote!(#[doc = #lit])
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
