//! Emits one set of `extern "C"` functions per model of `fxt-generated` (the model folder
//! `../model`, or `FXT_MODEL_DIR` as in `generated/build.rs`), so that a model added to
//! `model/` appears in the C ABI without an edit here. Each model becomes a call of the
//! `c_model!` macro of `src/lib.rs` with its module name, the tag of its controller state
//! and the names `fxt_<module>_<function>` of its functions; `c_model_list.rs` lists the
//! models' descriptions for the header.
use std::fmt::Write as _;
use std::path::PathBuf;

fn model_dir() -> PathBuf {
    match std::env::var_os("FXT_MODEL_DIR") {
        Some(d) if !d.is_empty() => PathBuf::from(d),
        _ => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../model"),
    }
}

/// FNV-1a of `text`: the tag an initialised controller state carries.
fn fnv1a(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The per-model functions, in the order `c_model!` takes them.
const FUNCTIONS: &[&str] = &[
    "mass_matrix",
    "coriolis_matrix",
    "mass_and_coriolis",
    "gravity",
    "inverse_dynamics",
    "forward_dynamics",
    "base_twist",
    "params_default",
    "params_mass_matrix",
    "params_coriolis_matrix",
    "params_gravity",
    "params_inverse_dynamics",
    "params_forward_dynamics",
    "params_base_twist",
    "gains_check",
    "controller_init",
    "controller_torque",
    "controller_derivative",
    "controller_step",
];

fn main() {
    println!("cargo:rerun-if-env-changed=FXT_MODEL_DIR");
    let dir = model_dir();
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut stems: Vec<String> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
            .collect(),
        Err(e) => {
            eprintln!("error: {}: {e}", dir.display());
            std::process::exit(1);
        }
    };
    stems.sort();
    let mut out = String::new();
    for stem in &stems {
        let module = fxt_codegen::model::module_ident(stem);
        let tag = fnv1a(&format!("fxt-ffi controller {module}"));
        write!(out, "c_model!({module}, {tag:#018x}").expect("write to a String");
        for f in FUNCTIONS {
            write!(out, ", {f} = fxt_{module}_{f}").expect("write to a String");
        }
        writeln!(out, ");").expect("write to a String");
    }
    let list: String = stems
        .iter()
        .map(|s| {
            let module = fxt_codegen::model::module_ident(s);
            format!("{module}::describe as fn() -> crate::ModelDesc, ")
        })
        .collect();
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    for (file, text) in [
        ("c_models.rs", out),
        ("c_model_list.rs", format!("[{list}]")),
    ] {
        let path = out_dir.join(file);
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("error: {}: {e}", path.display());
            std::process::exit(1);
        }
    }
}
