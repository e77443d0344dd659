//! The C programs of `ffi/examples`, compiled with the system C compiler against the
//! static library of this build (skipped, with a note, where there is no compiler):
//!
//! - `tests/bad_input.c`: every status code from C (NULL, NaN, wrong model, bad gain …);
//! - `case1.c`: Case 1's mean errors equal `verify simulate`'s (the `fxt_verify` library
//!   on `verify/scenarios/case1.toml`) to 1e-9 relative, on a shortened run (10.2 s: the
//!   error window starts at 10 s; `ffi/ci.sh` compares the full 30 s in release).

use std::path::{Path, PathBuf};
use std::process::Command;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples")
}

/// `libfxt_ffi.a` of the build that made this test: `target/<profile>/deps/`, where
/// `cargo test` writes the library's crate types (`target/<profile>/` holds the one of
/// the last `cargo build`, which may be older).
fn static_lib() -> Option<PathBuf> {
    let deps = std::env::current_exe().ok()?.parent()?.to_path_buf();
    [
        deps.join("libfxt_ffi.a"),
        deps.parent()?.join("libfxt_ffi.a"),
    ]
    .into_iter()
    .find(|p| p.exists())
}

/// Compiles `source` into an executable; `None` (with a note) without a compiler or library.
fn build(source: &Path, name: &str) -> Option<PathBuf> {
    let Some(lib) = static_lib() else {
        eprintln!("note: libfxt_ffi.a not found next to the test binary; C test skipped");
        return None;
    };
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = std::env::temp_dir().join(format!("fxt-ffi-{name}-{}", std::process::id()));
    let include = Path::new(env!("CARGO_MANIFEST_DIR")).join("include");
    let result = Command::new(&cc)
        .args([
            "-std=c99",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
        ])
        .arg("-ffp-contract=off")
        .arg("-I")
        .arg(&include)
        .arg("-I")
        .arg(examples())
        .arg(source)
        .arg(&lib)
        .args(["-lpthread", "-ldl", "-lm", "-o"])
        .arg(&out)
        .output();
    match result {
        Err(e) => {
            eprintln!("note: {cc} cannot be run ({e}); C test skipped");
            None
        }
        Ok(o) => {
            assert!(
                o.status.success(),
                "{cc} {}:\n{}",
                source.display(),
                String::from_utf8_lossy(&o.stderr)
            );
            Some(out)
        }
    }
}

#[test]
fn bad_input_gives_every_status_code_from_c() {
    let Some(exe) = build(&examples().join("tests/bad_input.c"), "bad_input") else {
        return;
    };
    let o = Command::new(&exe).output().expect("run bad_input");
    assert!(
        o.status.success(),
        "bad_input failed (status {:?}):\n{}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn case1_matches_verify_simulate() {
    const DURATION: &str = "10.2";
    let Some(exe) = build(&examples().join("case1.c"), "case1") else {
        return;
    };
    let o = Command::new(&exe)
        .arg(DURATION)
        .output()
        .expect("run case1");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let c: Vec<f64> = stdout
        .split_whitespace()
        .skip(1)
        .map(|v| v.parse().expect("a number"))
        .collect();

    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../verify/scenarios/case1.toml");
    let sc = fxt_verify::scenario::Scenario::load_with(&path, &[format!("duration={DURATION}")])
        .expect("case1.toml");
    let run = fxt_verify::scenario::run(&sc, &path.display().to_string(), false).expect("run");
    let rust = run
        .metrics
        .mean_abs_error
        .expect("the run reaches the error window");
    assert_eq!(c.len(), rust.len(), "case1 printed {stdout}");
    for (i, (a, b)) in c.iter().zip(&rust).enumerate() {
        let rel = (a - b).abs() / b.abs();
        assert!(
            rel <= 1e-9,
            "coordinate {i}: C {a:e} vs verify {b:e} (relative {rel:e})"
        );
    }
}
