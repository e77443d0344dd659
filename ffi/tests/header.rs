//! The committed header equals the generated one, and compiles warning-free as C99 and
//! C++17 with the system compiler (skipped, with a note, where there is none).
//! `FXT_BLESS=1 cargo test -p fxt-ffi --test header` rewrites it.

use std::path::{Path, PathBuf};
use std::process::Command;

fn header_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("include/fxt_ffi.h")
}

#[test]
fn committed_header_is_the_generated_one() {
    let want = fxt_ffi::header::render();
    let path = header_path();
    if std::env::var_os("FXT_BLESS").is_some() {
        std::fs::write(&path, &want).expect("write the header");
    }
    let have = std::fs::read_to_string(&path).unwrap_or_default();
    if have != want {
        let line = have
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .map_or(have.lines().count().min(want.lines().count()), |i| i);
        panic!(
            "{} differs from the generated header from line {} on; regenerate with \
             `FXT_BLESS=1 cargo test -p fxt-ffi --test header`",
            path.display(),
            line + 1
        );
    }
}

/// Compiles a file including the header with `compiler args`; `None` if the compiler
/// cannot be run.
fn compile(compiler: &str, args: &[&str], source: &str, ext: &str) -> Option<(bool, String)> {
    let dir = std::env::temp_dir().join(format!("fxt-ffi-header-{}", std::process::id()));
    std::fs::create_dir_all(&dir).ok()?;
    let src = dir.join(format!("use_header.{ext}"));
    std::fs::write(&src, source).ok()?;
    let include = header_path().parent()?.to_path_buf();
    let out = Command::new(compiler)
        .args(args)
        .arg("-I")
        .arg(&include)
        .arg("-fsyntax-only")
        .arg(&src)
        .output()
        .ok()?;
    Some((
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    ))
}

const USE: &str =
    "#include \"fxt_ffi.h\"\nint main(void) { return fxt_status_message(FXT_OK) == 0; }\n";

#[test]
fn header_compiles_as_c99_and_cxx17_without_warnings() {
    let strict = ["-Wall", "-Wextra", "-Werror", "-pedantic"];
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let cxx = std::env::var("CXX").unwrap_or_else(|_| "c++".into());
    let c_args: Vec<&str> = ["-std=c99"].into_iter().chain(strict).collect();
    let cxx_args: Vec<&str> = ["-std=c++17"].into_iter().chain(strict).collect();
    for (compiler, args, ext) in [(&cc, &c_args, "c"), (&cxx, &cxx_args, "cpp")] {
        match compile(compiler, args, USE, ext) {
            None => eprintln!("note: {compiler} not found; header compile check skipped"),
            Some((ok, stderr)) => assert!(ok, "{compiler} {args:?} rejects the header:\n{stderr}"),
        }
    }
}
