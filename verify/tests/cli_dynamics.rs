//! `verify dynamics` evaluates the compiled generated code and agrees with `codegen eval`
//! (the symbolic form, not compiled); `verify bench --json` has `ns_per_call`.

use std::process::Command;

fn run(bin: &str, args: &[&str]) -> std::process::Output {
    Command::new(bin).args(args).output().expect("run")
}

#[test]
fn dynamics_json_matches_the_check_values() {
    let out = run(
        env!("CARGO_BIN_EXE_verify"),
        &["dynamics", "--model", "paper_robot", "--json"],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dof"], 3);
    assert_eq!(
        v["coordinates"],
        serde_json::json!(["base:theta", "joint1", "joint2"])
    );
    let expected = [
        [33.5423, 12.6170, 4.1809],
        [12.6170, 9.8511, 3.5426],
        [4.1809, 3.5426, 2.2021],
    ];
    for i in 0..3 {
        for j in 0..3 {
            let h = v["H"][i][j].as_f64().unwrap();
            assert!((h - expected[i][j]).abs() < 5e-5, "H[{i}][{j}] = {h}");
        }
    }
}

#[test]
fn parametric_and_specialized_agree() {
    let args = [
        "dynamics",
        "--q",
        "0.1,0.3,-0.3",
        "--qd",
        "0.1,0.2,0.3",
        "--json",
    ];
    let a: serde_json::Value =
        serde_json::from_slice(&run(env!("CARGO_BIN_EXE_verify"), &args).stdout).unwrap();
    let mut pargs = args.to_vec();
    pargs.push("--parametric");
    let b: serde_json::Value =
        serde_json::from_slice(&run(env!("CARGO_BIN_EXE_verify"), &pargs).stdout).unwrap();
    for key in ["H", "C"] {
        for i in 0..3 {
            for j in 0..3 {
                let (x, y) = (
                    a[key][i][j].as_f64().unwrap(),
                    b[key][i][j].as_f64().unwrap(),
                );
                assert!(
                    (x - y).abs() <= 1e-12 * (1.0 + x.abs()),
                    "{key}[{i}][{j}]: {x} vs {y}"
                );
            }
        }
    }
}

#[test]
fn unknown_model_and_bad_vectors_are_errors() {
    let out = run(
        env!("CARGO_BIN_EXE_verify"),
        &["dynamics", "--model", "nope"],
    );
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("unknown model \"nope\"") && err.contains("paper_robot"),
        "{err}"
    );
    let out = run(env!("CARGO_BIN_EXE_verify"), &["dynamics", "--q", "1,2"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--q has 2 values"));
}

#[test]
fn bench_json_reports_ns_per_call() {
    let out = run(
        env!("CARGO_BIN_EXE_verify"),
        &[
            "bench",
            "--model",
            "paper_robot",
            "--seconds",
            "0.01",
            "--json",
        ],
    );
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["mass_matrix", "coriolis_matrix", "mass_and_coriolis"] {
        let ns = v["ns_per_call"][key].as_f64().unwrap_or(-1.0);
        assert!(ns > 0.0 && ns.is_finite(), "{key}: {ns}");
    }
}

/// `verify … | head`: a reader that closes the pipe early must not make `verify` panic
/// (it stops quietly, by SIGPIPE, like other Unix tools). The read end is closed before
/// the child writes; a child that happens to write first simply succeeds.
#[cfg(unix)]
#[test]
fn closed_stdout_pipe_is_not_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::{Command, Stdio};
    let mut child = Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(["dynamics", "--model", "paper_robot", "--q", "0,0,0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "verify panicked: {stderr}");
    assert!(
        out.status.success() || out.status.signal() == Some(libc::SIGPIPE),
        "unexpected exit {:?}: {stderr}",
        out.status
    );
}
