//! `codegen`: inspect what fxt-codegen derives from a model file.
//!
//! - `codegen show <manifest>`: the closed form of H and C in readable math.
//! - `codegen emit <manifest>`: the generated Rust source.
//! - `codegen eval <manifest> --q … --qd … [--json]`: H, C (and g) evaluated straight
//!   from the symbolic form, without compiling anything. The model passes the numeric
//!   check of generation first ([`fxt_codegen::numeric::check`]); a value that is not
//!   finite at the given state is an error, never `inf`, `NaN` or a JSON `null`.
//!
//! Exit status: 0 on success, 2 for every error (a bad model, a bad flag value, a value
//! that is not finite), as clap exits for a malformed command line and as `verify` exits
//! for an error; the message on stderr says which.

use clap::{Parser, Subcommand};
use fxt_codegen::derive::{self, fourier};
use fxt_codegen::{emit, expr, model, numeric};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "codegen", version, about = "FXT dynamics code generator")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print H(q) and C(q, q̇) in closed form.
    Show { manifest: PathBuf },
    /// Print the generated Rust module.
    Emit { manifest: PathBuf },
    /// Evaluate H, C and g from the symbolic form.
    Eval {
        manifest: PathBuf,
        /// Coordinates, comma-separated (default: zeros).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        q: Option<Vec<f64>>,
        /// Velocities, comma-separated (default: zeros).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        qd: Option<Vec<f64>>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// `codegen eval` computed a value that is not finite: nothing is printed
/// but this message, which names the model, the state and the entry.
#[derive(Debug, thiserror::Error)]
#[error("model {model}: {entry} = {value} at q = {q:?}, q̇ = {qd:?} is not finite (the state is outside what double precision can evaluate for this model)")]
struct NonFinite {
    model: String,
    entry: String,
    value: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
}

/// The first non-finite entry of `H`, `C` or `g` at `(q, qd)`, as an error.
fn check_finite(
    model: &str,
    e: &numeric::Evaluated,
    n: usize,
    q: &[f64],
    qd: &[f64],
) -> Result<(), NonFinite> {
    let matrices = [("H", &e.mass), ("C", &e.coriolis)];
    let entries = matrices
        .iter()
        .flat_map(|(name, m)| {
            m.iter()
                .enumerate()
                .map(move |(k, &x)| (format!("{name}[{}][{}]", k / n, k % n), x))
        })
        .chain(
            e.gravity
                .iter()
                .enumerate()
                .map(|(i, &x)| (format!("g[{i}]"), x)),
        );
    for (entry, value) in entries {
        if !value.is_finite() {
            return Err(NonFinite {
                model: model.to_string(),
                entry,
                value,
                q: q.to_vec(),
                qd: qd.to_vec(),
            });
        }
    }
    Ok(())
}

/// Write to stdout; a closed pipe (`codegen show … | head`) ends output quietly instead
/// of panicking.
fn out(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}

fn vector(name: &str, v: Option<Vec<f64>>, n: usize) -> Result<Vec<f64>, String> {
    let v = v.unwrap_or_else(|| vec![0.0; n]);
    if v.len() != n {
        return Err(format!(
            "--{name} has {} values; the model has {n} coordinates",
            v.len()
        ));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(format!("--{name} contains a non-finite value {x}"));
    }
    Ok(v)
}

fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Command::Show { manifest } => {
            let m = model::load(&manifest)?;
            out(&show(&m)?);
        }
        Command::Emit { manifest } => {
            let m = model::load(&manifest)?;
            out(&fxt_codegen::builder::generate_source(
                &m,
                &emit::EmitOptions::default(),
            )?);
        }
        Command::Eval {
            manifest,
            q,
            qd,
            json,
        } => {
            let m = model::load(&manifest)?;
            let d = derive::derive(&m, derive::Mode::Specialized)?;
            numeric::check(&m, &d)?;
            let n = d.dof;
            let q = vector("q", q, n)?;
            let qd = vector("qd", qd, n)?;
            let e = numeric::evaluate(&m, &d, &q, &qd);
            check_finite(&m.name, &e, n, &q, &qd)?;
            let (hv, cv, gv) = (e.mass, e.coriolis, e.gravity);
            let rows = |v: &[f64]| -> Vec<Vec<f64>> { v.chunks(n).map(|r| r.to_vec()).collect() };
            let names = m.coordinate_names();
            if json {
                let value = serde_json::json!({
                    "model": m.name,
                    "dof": n,
                    "coordinates": names,
                    "q": q,
                    "qd": qd,
                    "H": rows(&hv),
                    "C": rows(&cv),
                    "g": gv,
                });
                out(&format!("{}\n", serde_json::to_string_pretty(&value)?));
            } else {
                let mut text = format!(
                    "model {} ({} coordinates: {})\n",
                    m.name,
                    n,
                    names.join(", ")
                );
                text += &matrix_text("H", &rows(&hv));
                text += &matrix_text("C", &rows(&cv));
                text += &format!("g = {gv:?}\n");
                out(&text);
            }
        }
    }
    Ok(())
}

fn matrix_text(name: &str, m: &[Vec<f64>]) -> String {
    let mut s = format!("{name} =\n");
    for r in m {
        let cells: Vec<String> = r.iter().map(|x| format!("{x:>14.8}")).collect();
        s += &format!("  [{}]\n", cells.join(" "));
    }
    s
}

/// The closed form of H and C as text.
fn show(m: &model::Robot) -> Result<String, fxt_codegen::Error> {
    let mut d = derive::derive(m, derive::Mode::Specialized)?;
    let mut out = show_header(m, &d);
    // H first: expanding it adds nodes to the graph that C's straight-line form then sees.
    out.push_str(&show_mass_matrix(&mut d));
    out.push_str(&show_coriolis_matrix(&mut d));
    Ok(out)
}

/// The model, its coordinates, the strategy kept for H and the operation counts.
fn show_header(m: &model::Robot, d: &derive::Derivation) -> String {
    use std::fmt::Write;
    let names = m.coordinate_names();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "model {} (robot \"{}\", {})",
        m.name,
        m.robot_name,
        m.urdf_path.display()
    );
    let _ = writeln!(
        out,
        "coordinates: {}",
        names
            .iter()
            .enumerate()
            .map(|(i, s)| format!("q{i} = {s}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let st = emit::stats(d);
    let _ = writeln!(
        out,
        "strategy: {:?}; operations: H {}, C {}, H+C {}, H+bias {} ({:?}), inverse dynamics {}",
        d.strategy,
        st.mass_matrix,
        st.coriolis_matrix,
        st.mass_and_coriolis,
        st.mass_and_bias,
        d.mass_bias_form,
        st.inverse_dynamics
    );
    out
}

/// Coordinate symbols `q0, q1, …` and rate symbols `q̇0, q̇1, …`.
fn symbols(n: usize) -> (Vec<String>, Vec<String>) {
    (
        (0..n).map(|i| format!("q{i}")).collect(),
        (0..n).map(|i| format!("q̇{i}")).collect(),
    )
}

/// Each entry of `roots` in its expanded (Fourier) form, or `None` when it has none.
fn expanded_text(d: &mut derive::Derivation, roots: &[expr::Id]) -> Option<Vec<String>> {
    let (sym, dsym) = symbols(d.dof);
    let atom = |_: expr::Id| "?".to_string();
    let mut polys = fourier::expand(&mut d.graph, roots, d.dof)?;
    polys.iter_mut().for_each(trig_prune);
    Some(
        polys
            .iter()
            .map(|p| fourier::render(p, &d.graph, &sym, &dsym, &atom))
            .collect(),
    )
}

/// The upper triangle of H, expanded, or its straight-line form.
fn show_mass_matrix(d: &mut derive::Derivation) -> String {
    use std::fmt::Write;
    let n = d.dof;
    let upper: Vec<expr::Id> = (0..n)
        .flat_map(|i| (i..n).map(move |j| (i, j)))
        .map(|(i, j)| d.mass[i][j])
        .collect();
    let mut out = String::new();
    match expanded_text(d, &upper) {
        Some(entries) => {
            let _ = writeln!(out, "\nH(q) (symmetric; upper triangle):");
            let pairs = (0..n).flat_map(|i| (i..n).map(move |j| (i, j)));
            for ((i, j), text) in pairs.zip(&entries) {
                let _ = writeln!(out, "  H[{i}][{j}] = {text}");
            }
        }
        None => {
            let _ = writeln!(
                out,
                "\nH(q) has no compact expanded form within the expansion limit; straight-line form:"
            );
            out.push_str(&straight_line(d, &upper));
        }
    }
    out
}

/// Every entry of C, expanded, or its straight-line form.
fn show_coriolis_matrix(d: &mut derive::Derivation) -> String {
    use std::fmt::Write;
    let n = d.dof;
    let cflat: Vec<expr::Id> = d.coriolis.iter().flatten().copied().collect();
    let mut out = String::new();
    match expanded_text(d, &cflat) {
        Some(entries) => {
            let _ = writeln!(out, "\nC(q, q̇) (Christoffel symbols of H):");
            for (k, text) in entries.iter().enumerate() {
                let _ = writeln!(out, "  C[{}][{}] = {text}", k / n, k % n);
            }
        }
        None => {
            let _ = writeln!(out, "\nC(q, q̇), straight-line form:");
            out.push_str(&straight_line(d, &cflat));
        }
    }
    out
}

fn trig_prune(p: &mut fourier::TrigPoly) {
    p.prune_public(fourier::PRUNE_RELATIVE);
}

fn straight_line(d: &derive::Derivation, roots: &[expr::Id]) -> String {
    emit::straight_line_text(&d.graph, roots)
}
