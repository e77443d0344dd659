//! Rust emission: syntax trees built with `quote`, checked by `syn`, formatted by
//! `prettyplease`.
//!
//! Nothing from a model file reaches the output except through [`crate::model::sanitize`]d
//! identifiers and string literals built by `proc_macro2::Literal::string` (which
//! escapes quotes, backslashes and control characters), so a hostile link name cannot
//! inject code.
//!
//! One emitter per item of the module, each in its submodule: the module doc
//! (`module_doc`), the constants, `Params` and `Generated` (`items`), `Model` and
//! `Specialized` (`variants`), and each of their dynamics functions with its operation
//! count (`methods`, counts from `stats`), whose straight-line bodies come from
//! `straight_line`; [`emit_module`] assembles them.

mod items;
mod literals;
mod methods;
mod module_doc;
mod stats;
mod straight_line;
mod variants;

use crate::derive::Derived;
use crate::error::{Error, Result};
use crate::expr::{Graph, Id};
use crate::model::Robot;
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;
use std::collections::HashMap;
use straight_line::body;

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

/// Emit the Rust module for one model: its doc, constants, `Params`, `Model`,
/// `Specialized` and `Generated`, each from its own emitter.
pub fn emit_module(model: &Robot, derived: &Derived, opts: &EmitOptions) -> Result<TokenStream> {
    let runtime: syn::Path = syn::parse_str(&opts.runtime).map_err(|e| Error::Emit {
        model: model.name.clone(),
        message: format!("runtime path {:?}: {e}", opts.runtime),
    })?;
    let mod_ident = Ident::new(&model.module, Span::call_site());
    let constants = items::constants(model, derived, &runtime);
    let params = items::params_struct(model, &runtime);
    let parametric = variants::parametric_model(model, &derived.parametric, &runtime)?.tokens;
    let specialized = variants::specialized_model(&derived.specialized, &runtime);
    let generated = items::generated_marker(model, &runtime);
    let module_doc = module_doc::module_doc(model, &derived.specialized, &specialized.ops);
    let specialized = specialized.tokens;
    Ok(quote! {
        #module_doc
        #[allow(clippy::all, clippy::pedantic, unused_variables, unused_parens, dead_code, non_snake_case, clippy::excessive_precision)]
        pub mod #mod_ident {
            use #runtime::{Dynamics, SingularInertia};

            #constants
            #params
            #parametric
            #specialized
            #generated
        }
    })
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
