//! Regenerates the dynamics of every model in `../model` on each build where a model
//! file changed. A bad model fails the build with a message naming the file, the
//! element and the value.
//!
//! `FXT_MODEL_DIR=/abs/path/to/models` builds the models of that folder instead (e.g.
//! `FXT_MODEL_DIR=$PWD/my_models pip install ./python`). It must be an absolute path:
//! build scripts run in this crate's folder, not where the command was typed.
use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=FXT_MODEL_DIR");
    let dir = match std::env::var_os("FXT_MODEL_DIR") {
        Some(d) if !d.is_empty() => {
            let d = PathBuf::from(d);
            if !d.is_absolute() {
                eprintln!(
                    "error: FXT_MODEL_DIR={}: must be an absolute path (the build runs in {}, not where the command was typed)",
                    d.display(),
                    env!("CARGO_MANIFEST_DIR")
                );
                std::process::exit(1);
            }
            d
        }
        _ => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../model"),
    };
    if let Err(e) = fxt_codegen::Builder::new()
        .models_in(&dir)
        .aggregate("models.rs")
        .compile()
    {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
