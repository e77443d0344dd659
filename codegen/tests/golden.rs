//! Golden files of the generated code: each model below is generated exactly as a build
//! script does (`Builder` → `generate_source`: derivation, emission, prettyplease) and
//! compared with the module committed under `codegen/tests/golden/`. A generator change
//! that alters the emitted code fails here until the files are updated, so the change
//! shows up in review as a diff of the generated code.
//!
//! ```sh
//! UPDATE_EXPECT=1 cargo test -p fxt-codegen --test golden   # rewrite the golden files
//! ```
//!
//! The golden modules are data read by this test, not sources of any crate (cargo only
//! compiles `tests/*.rs` and `tests/*/main.rs`).

use fxt_codegen::builder::generate_source;
use fxt_codegen::emit::EmitOptions;
use fxt_codegen::model;
use std::path::{Path, PathBuf};

/// How to regenerate the golden files (printed with every mismatch).
const UPDATE: &str = "UPDATE_EXPECT=1 cargo test -p fxt-codegen --test golden";

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn update_requested() -> bool {
    std::env::var("UPDATE_EXPECT").is_ok_and(|v| !v.is_empty() && v != "0")
}

/// The first line where `expected` and `actual` differ: `(line number, expected, actual)`,
/// with `None` past the end of either text.
fn first_difference<'a>(
    expected: &'a str,
    actual: &'a str,
) -> Option<(usize, Option<&'a str>, Option<&'a str>)> {
    let (mut e, mut a) = (expected.lines(), actual.lines());
    for line in 1.. {
        match (e.next(), a.next()) {
            (None, None) => return None,
            (x, y) if x != y => return Some((line, x, y)),
            _ => {}
        }
    }
    unreachable!()
}

/// Generate the model of `manifest` and compare it with the golden file `golden` (relative
/// to `codegen/tests/golden/`), or rewrite the file when `UPDATE_EXPECT` is set.
fn check(manifest: &Path, golden: &str) {
    let model = model::load(manifest)
        .unwrap_or_else(|e| panic!("golden model {}: {e}", manifest.display()));
    let actual = generate_source(&model, &EmitOptions::default())
        .unwrap_or_else(|e| panic!("golden model {}: {e}", manifest.display()));
    let path = crate_dir().join("tests/golden").join(golden);
    let expected = std::fs::read_to_string(&path).ok();
    if expected.as_deref() == Some(actual.as_str()) {
        return;
    }
    if update_requested() {
        std::fs::write(&path, &actual)
            .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
        eprintln!("updated {}", path.display());
        return;
    }
    let Some(expected) = expected else {
        panic!(
            "golden file {} is missing (generated from {}); create it with\n    {UPDATE}",
            path.display(),
            manifest.display()
        );
    };
    let show = |l: Option<&str>| l.map_or("(end of file)".to_string(), |l| format!("{l:?}"));
    let difference = match first_difference(&expected, &actual) {
        Some((line, e, a)) => format!(
            "first difference at line {line}:\n    golden:    {}\n    generated: {}",
            show(e),
            show(a)
        ),
        None => "the lines agree: line endings or the final newline differ".to_string(),
    };
    panic!(
        "the code generated from {} differs from the golden file {}\n{difference}\n\
         If the change is intended, update the golden files and review their diff:\n    {UPDATE}",
        manifest.display(),
        path.display(),
    );
}

#[test]
fn paper_robot() {
    // The paper's planar free-floating robot (model/), as fxt-generated builds it.
    check(
        &crate_dir().join("../model/paper_robot.toml"),
        "paper_robot.rs",
    );
}

#[test]
fn free_arm() {
    // Spatial, free-floating, attitude free: re-rooted, momentum map, generalized Jacobians.
    check(
        &crate_dir().join("tests/golden/models/free_arm.toml"),
        "free_arm.rs",
    );
}

#[test]
fn fixed_arm() {
    // Fixed base with gravity, a prismatic joint and a tool merged by a fixed joint.
    check(
        &crate_dir().join("tests/golden/models/fixed_arm.toml"),
        "fixed_arm.rs",
    );
}

#[test]
fn first_difference_names_the_line() {
    assert_eq!(first_difference("a\nb\n", "a\nb\n"), None);
    assert_eq!(
        first_difference("a\nb\nc\n", "a\nx\nc\n"),
        Some((2, Some("b"), Some("x")))
    );
    assert_eq!(
        first_difference("a\n", "a\nb\n"),
        Some((2, None, Some("b")))
    );
}
