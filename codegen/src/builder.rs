//! The build-script API, in the manner of prost-build / tonic-build.
//!
//! ```no_run
//! // build.rs
//! fxt_codegen::Builder::new()
//!     .model("model/robot.toml")
//!     .compile()
//!     .unwrap_or_else(|e| { eprintln!("{e}"); std::process::exit(1) });
//! ```
//! and in the crate: `include!(concat!(env!("OUT_DIR"), "/robot.rs"));`, which defines
//! `pub mod robot { … }` (the module name is the manifest's file stem, sanitised).
//!
//! Each module has `DOF`, `COORDINATES` (names), `COORDINATE_INFO` (each coordinate's
//! unit and the URDF's `<limit>`, as `fxt_control::CoordinateInfo`), `PARAM_COUNT`,
//! `SOURCE_SHA256` (of the manifest, then the URDF), `LEAF_LINKS`, the `Params` struct
//! (default: the URDF's numbers), the parametrised `Model` and the constants-folded
//! `Specialized`, both implementing `fxt_control::Dynamics<DOF>`, and a `Generated` marker
//! implementing `fxt_control::GeneratedModel<DOF>` for code that is generic over models.
//! The golden files in `codegen/tests/golden/` are complete examples.

use crate::derive;
use crate::emit::{self, EmitOptions};
use crate::error::{Error, Result};
use crate::model;
use std::path::{Path, PathBuf};

/// Configures and runs code generation.
#[derive(Clone, Debug, Default)]
pub struct Builder {
    models: Vec<PathBuf>,
    dirs: Vec<PathBuf>,
    out_dir: Option<PathBuf>,
    options: EmitOptions,
    aggregate: Option<String>,
    quiet: bool,
}

/// What [`Builder::compile`] produced for one model.
#[derive(Clone, Debug)]
pub struct Generated {
    pub name: String,
    pub module: String,
    pub dof: usize,
    pub file: PathBuf,
}

impl Builder {
    pub fn new() -> Self {
        Self::default()
    }

    /// Add one model manifest (`<name>.toml`).
    pub fn model(mut self, manifest: impl AsRef<Path>) -> Self {
        self.models.push(manifest.as_ref().to_path_buf());
        self
    }

    /// Add every `*.toml` manifest in a directory (sorted by file name).
    pub fn models_in(mut self, dir: impl AsRef<Path>) -> Self {
        self.dirs.push(dir.as_ref().to_path_buf());
        self
    }

    /// Output directory (default: `$OUT_DIR`).
    pub fn out_dir(mut self, dir: impl AsRef<Path>) -> Self {
        self.out_dir = Some(dir.as_ref().to_path_buf());
        self
    }

    /// Path of the runtime crate that defines `Dynamics` (default `::fxt_control`).
    pub fn runtime_crate(mut self, path: &str) -> Self {
        self.options.runtime = path.to_string();
        self
    }

    /// Also write `<file>`, which `include!`s every model's module and defines
    ///
    /// - `MODELS: &[ModelInfo]`, one `ModelInfo { name, dof, coordinates }` per model (its
    ///   name, degrees of freedom and `COORDINATES`). `ModelInfo` is not generated: the
    ///   crate that includes the file defines it, with fields `name: &'static str`,
    ///   `dof: usize` and `coordinates: &'static [&'static str]` (as `fxt-generated` and
    ///   `fxt-tests` do);
    /// - `with_model!(name, m => body)`, exported at the including crate's root, which
    ///   evaluates `body` with `m` bound to the module of the model called `name` (a
    ///   `&str`): `Some(body)`, or `None` for an unknown name. The file must therefore be
    ///   included at the crate root.
    ///
    /// Code generic over models can use each module's `Generated` marker instead.
    pub fn aggregate(mut self, file: &str) -> Self {
        self.aggregate = Some(file.to_string());
        self
    }

    /// Do not print `cargo:rerun-if-changed` lines (when not run from a build script).
    pub fn quiet(mut self) -> Self {
        self.quiet = true;
        self
    }

    fn manifests(&self) -> Result<Vec<PathBuf>> {
        let mut all = self.models.clone();
        for d in &self.dirs {
            if !self.quiet {
                println!("cargo:rerun-if-changed={}", d.display());
            }
            let rd = std::fs::read_dir(d).map_err(|source| Error::Io {
                path: d.clone(),
                source,
            })?;
            let mut found: Vec<PathBuf> = rd
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect();
            found.sort();
            all.extend(found);
        }
        Ok(all)
    }

    /// Generate every model. Emits `cargo:rerun-if-changed` for each file read.
    pub fn compile(self) -> Result<Vec<Generated>> {
        let out_dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => PathBuf::from(std::env::var_os("OUT_DIR").ok_or_else(|| Error::Manifest {
                path: PathBuf::from("OUT_DIR"),
                message:
                    "OUT_DIR is not set: call Builder::out_dir when not in a build script".into(),
            })?),
        };
        let mut generated = Vec::new();
        let mut modules = std::collections::HashMap::new();
        for manifest in self.manifests()? {
            if !self.quiet {
                println!("cargo:rerun-if-changed={}", manifest.display());
            }
            let m = match model::load(&manifest) {
                Ok(m) => m,
                Err(e) => {
                    // The URDF may be the file that failed; watch it too.
                    if !self.quiet {
                        if let Some(p) = urdf_of(&manifest) {
                            println!("cargo:rerun-if-changed={}", p.display());
                        }
                    }
                    return Err(e);
                }
            };
            if !self.quiet {
                for f in &m.inputs {
                    println!("cargo:rerun-if-changed={}", f.display());
                }
            }
            if let Some(other) = modules.insert(m.module.clone(), manifest.clone()) {
                return Err(Error::Manifest {
                    path: manifest.clone(),
                    message: format!(
                        "model module name `{}` is already used by {}",
                        m.module,
                        other.display()
                    ),
                });
            }
            let source = generate_source(&m, &self.options)?;
            let file = out_dir.join(format!("{}.rs", m.module));
            std::fs::write(&file, source).map_err(|source| Error::Write {
                path: file.clone(),
                source,
            })?;
            generated.push(Generated {
                name: m.name.clone(),
                module: m.module.clone(),
                dof: m.dof(),
                file,
            });
        }
        if let Some(agg) = &self.aggregate {
            let file = out_dir.join(agg);
            let text = aggregate_source(&generated)?;
            std::fs::write(&file, text).map_err(|source| Error::Write {
                path: file.clone(),
                source,
            })?;
        }
        Ok(generated)
    }
}

fn urdf_of(manifest: &Path) -> Option<PathBuf> {
    let text = std::fs::read_to_string(manifest).ok()?;
    let v: toml::Value = toml::from_str(&text).ok()?;
    let u = v.get("urdf")?.as_str()?;
    Some(manifest.parent().unwrap_or(Path::new(".")).join(u))
}

/// Derive, check ([`crate::numeric::check`]) and emit one model as formatted Rust source.
pub fn generate_source(m: &model::Robot, options: &EmitOptions) -> Result<String> {
    let derived = derive::derive_all(m)?;
    crate::numeric::check(m, &derived.specialized)?;
    let tokens = emit::emit_module(m, &derived, options)?;
    let mut text = String::from(
        "// @generated by fxt-codegen. Do not edit: change the model files instead.\n",
    );
    text.push_str(&emit::format_file(tokens, &m.name)?);
    Ok(text)
}

fn aggregate_source(models: &[Generated]) -> Result<String> {
    use proc_macro2::{Ident, Literal, Span};
    use quote::quote;
    let files: Vec<Literal> = models
        .iter()
        .map(|g| Literal::string(&format!("/{}.rs", g.module)))
        .collect();
    let names: Vec<Literal> = models.iter().map(|g| Literal::string(&g.name)).collect();
    let mods: Vec<Ident> = models
        .iter()
        .map(|g| Ident::new(&g.module, Span::call_site()))
        .collect();
    let dofs: Vec<Literal> = models
        .iter()
        .map(|g| Literal::usize_unsuffixed(g.dof))
        .collect();
    let tokens = quote! {
        #( include!(concat!(env!("OUT_DIR"), #files)); )*

        /// Every generated model: its name, degrees of freedom and coordinate names.
        pub const MODELS: &[ModelInfo] = &[
            #( ModelInfo { name: #names, dof: #dofs, coordinates: &#mods::COORDINATES }, )*
        ];

        /// Run `$body` with `$m` bound to the module of the model named `$name`
        /// (a `&str`); evaluates to `Some(body)` or `None` for an unknown name.
        #[macro_export]
        macro_rules! with_model {
            ($name:expr, $m:ident => $body:expr) => {
                match $name {
                    #( #names => { use $crate::#mods as $m; Some($body) } )*
                    _ => None,
                }
            };
        }
    };
    emit::format_file(tokens, "models")
}
