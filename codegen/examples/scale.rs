//! How the generator scales: generation time, operation counts, code size, release build
//! time of the generated code and ns per call, for planar free-floating chains of
//! n = 2, 4, 8, 12, 20 links and the SPART 7-DOF and 14-DOF (dual iiwa) spatial models.
//!
//! ```sh
//! cargo run --release -p fxt-codegen --example scale            # markdown table
//! cargo run --release -p fxt-codegen --example scale -- --json    # the same as JSON
//! ```
//!
//! Each model is emitted into a scratch crate under `target/scale/` that depends on
//! `fxt-control`; the crate is built with `cargo build --release` (dependencies built once
//! beforehand, so the figure is the generated code's own compile time) and its binary
//! times `mass_matrix`, `coriolis_matrix` and `mass_and_coriolis` on 64 pseudo-random
//! states (median of batches).

use fxt_codegen::{derive, emit, model};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn chain_urdf(n: usize) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<robot name=\"chain\">\n<link name=\"base\"><inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"40\"/><inertia ixx=\"16\" ixy=\"0\" ixz=\"0\" iyy=\"16\" iyz=\"0\" izz=\"16\"/></inertial></link>\n",
    );
    for i in 1..=n {
        let parent = if i == 1 {
            "base".to_string()
        } else {
            format!("l{}", i - 1)
        };
        let x = if i == 1 { 0.5 } else { 1.0 };
        s.push_str(&format!(
            "<joint name=\"j{i}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"l{i}\"/><origin xyz=\"{x} 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>\n<link name=\"l{i}\"><inertial><origin xyz=\"0.5 0.01 0\" rpy=\"0 0 0\"/><mass value=\"{m}\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"1.2\" iyz=\"0\" izz=\"1.2\"/></inertial></link>\n",
            m = 4.0 - 0.1 * i as f64
        ));
    }
    s.push_str("</robot>\n");
    s
}

struct Row {
    name: String,
    dof: usize,
    strategy: String,
    gen_s: f64,
    ops_h: usize,
    ops_c: usize,
    ops_hc: usize,
    bytes: usize,
    lines: usize,
    build_s: f64,
    ns_h: f64,
    ns_c: f64,
    ns_hc: f64,
}

fn main() {
    let json = std::env::args().any(|a| a == "--json");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let work = root.join("target/scale");
    std::fs::create_dir_all(&work).expect("create target/scale");
    let spart = root.join("tests/models/spart");

    let mut manifests: Vec<(String, PathBuf)> = Vec::new();
    for n in [2usize, 4, 8, 12, 20] {
        let dir = work.join(format!("chain{n}"));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("chain.urdf"), chain_urdf(n)).unwrap();
        let m = dir.join(format!("chain{n}.toml"));
        std::fs::write(
            &m,
            "urdf = \"chain.urdf\"\nbase = \"free-floating\"\nattitude = \"actuated\"\n",
        )
        .unwrap();
        manifests.push((format!("planar chain n={n}"), m));
    }
    for (label, file) in [
        (
            "7-DOF spatial (floating_7dof)",
            "floating_7dof_manipulator.urdf",
        ),
        ("14-DOF dual iiwa (2_iiwa_base)", "2_iiwa_base.urdf"),
        ("iiwa, fixed base", "kuka_iiwa.urdf"),
    ] {
        let urdf = spart.join(file);
        if !urdf.is_file() {
            eprintln!("error: {label}: {} not found", urdf.display());
            std::process::exit(1);
        }
        let stem = file.trim_end_matches(".urdf").replace('-', "_");
        let m = work.join(format!("{stem}.toml"));
        let base = if file == "kuka_iiwa.urdf" {
            "base = \"fixed\"\n".to_string()
        } else {
            "base = \"free-floating\"\nattitude = \"free\"\n".to_string()
        };
        std::fs::write(
            &m,
            format!("urdf = {:?}\n{base}", urdf.display().to_string()),
        )
        .unwrap();
        manifests.push((label.to_string(), m));
    }

    // Scratch crate; build dependencies once.
    let krate = work.join("crate");
    std::fs::create_dir_all(krate.join("src")).unwrap();
    std::fs::write(
        krate.join("Cargo.toml"),
        format!(
            "[package]\nname = \"fxt-scale\"\nversion = \"0.0.0\"\nedition = \"2021\"\n[dependencies]\nfxt-control = {{ path = {:?} }}\n[profile.release]\ndebug = false\n[workspace]\n",
            root.join("control").display().to_string()
        ),
    )
    .unwrap();

    let mut rows = Vec::new();
    for (label, manifest) in &manifests {
        let t = Instant::now();
        let m = match model::load(manifest) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{label}: {e}");
                continue;
            }
        };
        let derived = derive::derive_all(&m).expect("derive");
        let tokens = emit::emit_module(&m, &derived, &emit::EmitOptions::default()).expect("emit");
        let source = emit::format_file(tokens, &m.name).expect("format");
        let gen_s = t.elapsed().as_secs_f64();
        let st = emit::stats(&derived.specialized);
        let module = m.module.clone();
        let dof = derived.specialized.dof;
        std::fs::write(krate.join("src/model.rs"), &source).unwrap();
        std::fs::write(krate.join("src/main.rs"), timing_main(&module, dof)).unwrap();
        let (build_s, ok) = build(&krate);
        let (ns_h, ns_c, ns_hc) = if ok {
            run(&krate)
        } else {
            (f64::NAN, f64::NAN, f64::NAN)
        };
        rows.push(Row {
            name: label.clone(),
            dof,
            strategy: format!("{:?}", derived.specialized.strategy),
            gen_s,
            ops_h: st.mass_matrix,
            ops_c: st.coriolis_matrix,
            ops_hc: st.mass_and_coriolis,
            bytes: source.len(),
            lines: source.lines().count(),
            build_s,
            ns_h,
            ns_c,
            ns_hc,
        });
        eprintln!("done: {label}");
    }
    if json {
        let v: Vec<serde_json::Value> = rows
            .iter()
            .map(|r| {
                serde_json::json!({
                    "model": r.name, "dof": r.dof, "strategy": r.strategy,
                    "generation_s": r.gen_s, "ops": {"H": r.ops_h, "C": r.ops_c, "H+C": r.ops_hc},
                    "code_bytes": r.bytes, "code_lines": r.lines, "release_build_s": r.build_s,
                    "ns_per_call": {"mass_matrix": r.ns_h, "coriolis_matrix": r.ns_c, "mass_and_coriolis": r.ns_hc},
                })
            })
            .collect();
        println!("{}", serde_json::to_string_pretty(&v).unwrap());
    } else {
        println!("| model | DOF | H strategy | generation | ops H | ops C | ops H+C | code | release build | H ns | C ns | H+C ns |");
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
        for r in &rows {
            println!(
                "| {} | {} | {} | {:.2} s | {} | {} | {} | {} lines, {:.0} kB | {:.1} s | {:.0} | {:.0} | {:.0} |",
                r.name, r.dof, r.strategy, r.gen_s, r.ops_h, r.ops_c, r.ops_hc, r.lines,
                r.bytes as f64 / 1e3, r.build_s, r.ns_h, r.ns_c, r.ns_hc
            );
        }
    }
}

fn cargo(krate: &Path) -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(krate)
        .env("CARGO_TARGET_DIR", krate.join("target"));
    c
}

fn build(krate: &Path) -> (f64, bool) {
    // Dependencies first (not timed), then the generated crate alone.
    let _ = cargo(krate)
        .args(["build", "--release", "-q", "-p", "fxt-control"])
        .status();
    let t = Instant::now();
    let ok = cargo(krate)
        .args(["build", "--release", "-q"])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    (t.elapsed().as_secs_f64(), ok)
}

fn run(krate: &Path) -> (f64, f64, f64) {
    let out = Command::new(krate.join("target/release/fxt-scale"))
        .output()
        .expect("run timing binary");
    let text = String::from_utf8_lossy(&out.stdout);
    let v: Vec<f64> = text
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    (
        v.first().copied().unwrap_or(f64::NAN),
        v.get(1).copied().unwrap_or(f64::NAN),
        v.get(2).copied().unwrap_or(f64::NAN),
    )
}

fn timing_main(module: &str, dof: usize) -> String {
    format!(
        r#"mod model;
use fxt_control::Dynamics;
use model::{module} as m;
use std::hint::black_box;
use std::time::{{Duration, Instant}};

fn states() -> Vec<([f64; {dof}], [f64; {dof}])> {{
    let mut s: u64 = 0x9e3779b97f4a7c15;
    let mut next = move || {{ s ^= s << 13; s ^= s >> 7; s ^= s << 17; (s >> 11) as f64 / (1u64 << 53) as f64 }};
    (0..64).map(|_| {{
        let q = std::array::from_fn(|_| (2.0 * next() - 1.0) * 3.14159);
        let qd = std::array::from_fn(|_| 2.0 * next() - 1.0);
        (q, qd)
    }}).collect()
}}

fn median_ns(mut f: impl FnMut(usize)) -> f64 {{
    let mut batch = 64usize;
    loop {{
        let t = Instant::now();
        for i in 0..batch {{ f(i); }}
        if t.elapsed() > Duration::from_millis(5) {{ break; }}
        batch *= 2;
    }}
    let mut v: Vec<f64> = (0..25).map(|_| {{
        let t = Instant::now();
        for i in 0..batch {{ f(i); }}
        t.elapsed().as_secs_f64() * 1e9 / batch as f64
    }}).collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}}

fn main() {{
    let st = states();
    let model = m::Specialized;
    let h = median_ns(|i| {{ black_box(model.mass_matrix(black_box(&st[i % 64].0))); }});
    let c = median_ns(|i| {{ let (q, qd) = &st[i % 64]; black_box(model.coriolis_matrix(black_box(q), black_box(qd))); }});
    let hc = median_ns(|i| {{ let (q, qd) = &st[i % 64]; black_box(model.mass_and_coriolis(black_box(q), black_box(qd))); }});
    println!("{{h}} {{c}} {{hc}}");
}}
"#
    )
}
