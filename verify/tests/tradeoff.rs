//! `verify tradeoff`: the least certified budget per torque limit, its files, and a search
//! result bracketed by a budget that failed.

use std::path::PathBuf;
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fxt-tradeoff-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn tradeoff_writes_its_table_figure_and_certified_gain_files() {
    let dir = tmp("cli");
    let tolerance = 0.5;
    let out = Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(["tradeoff", "--model", "paper_robot", "--budget", "4"])
        .args(["--accuracy", "1e-3", "--control-rate", "1000"])
        .args(["--initial-error", "0.5", "--initial-rate", "0.1"])
        .args([
            "--torque-limits",
            "300,3000",
            "--samples",
            "4",
            "--no-search",
        ])
        .args(["--tolerance", &tolerance.to_string()])
        .args(["--set", "duration=5.0", "--set", "simulation.dt=5e-4"])
        .args(["--json", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for f in ["tradeoff.json", "tradeoff.csv", "tradeoff.png"] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let csv = std::fs::read_to_string(dir.join("tradeoff.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("tradeoff.json")).unwrap()).unwrap();
    assert!(file["command"]
        .as_str()
        .unwrap()
        .contains("--torque-limits"));
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["torque_limit"], 300.0);
    assert_eq!(rows[1]["torque_limit"], 3000.0);
    for r in rows {
        for key in [
            "certified",
            "least_budget",
            "failed_below",
            "settling_bound",
            "saturation_end",
            "certified_settle_by",
            "measured_settling",
            "peak_torque",
            "saturated_fraction",
            "proof",
            "runs",
            "random_draws",
            "trials",
            "syntheses",
            "synthesis_seconds",
        ] {
            assert!(r.get(key).is_some(), "row lacks {key}: {r}");
        }
        assert_eq!(r["control_rate"], 1000.0);
        if r["certified"] == true {
            check_certified_row(r, tolerance, &dir);
        } else {
            assert!(r["reason"].as_str().is_some_and(|s| !s.is_empty()), "{r}");
        }
    }
    assert!(
        rows.iter().any(|r| r["certified"] == true),
        "{stderr}\n{rows:?}"
    );
}

/// A certified row: its least budget bracketed by a failing trial (or the floor) within the
/// tolerance, its gain file and certificate on disk and matching, its columns consistent.
fn check_certified_row(r: &serde_json::Value, tolerance: f64, dir: &std::path::Path) {
    let f = |k: &str| r[k].as_f64().unwrap_or_else(|| panic!("{k}: {r}"));
    let least = f("least_budget");
    let trials = r["trials"].as_array().unwrap();
    assert_eq!(trials.len() as u64, r["syntheses"].as_u64().unwrap());
    assert_eq!(trials[0]["budget"], 4.0, "the upper end is tried first");
    let lower = match r["failed_below"].as_f64() {
        Some(b) => {
            assert!(
                trials
                    .iter()
                    .any(|t| t["budget"] == b && t["certified"] == false),
                "{r}"
            );
            b
        }
        None => f("search_floor"),
    };
    assert!(
        lower < least && least <= lower * (1.0 + tolerance) * (1.0 + 1e-12),
        "{r}"
    );
    assert!(trials
        .iter()
        .any(|t| t["budget"] == least && t["certified"] == true));
    assert!(f("settling_bound") <= least * (1.0 + 1e-9), "{r}");
    let settle_by = f("saturation_end") + f("settling_bound");
    assert!((f("certified_settle_by") - settle_by).abs() < 1e-9);
    assert!(f("measured_settling") <= least, "{r}");
    assert_eq!(r["runs"], 4);
    let proof = r["proof"].as_str().unwrap();
    assert!(["unsaturated", "after_saturation"].contains(&proof));
    let gains = PathBuf::from(r["gains_file"].as_str().unwrap());
    assert_eq!(gains.parent().unwrap(), dir);
    let cert: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(gains.with_extension("certificate.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(cert["ok"], true);
    assert_eq!(
        cert["gains_sha256"],
        fxt_verify::certify::sha256_file(&gains).unwrap()
    );
    assert_eq!(cert["requirement"]["budget"].as_f64(), Some(least));
    assert!(!gains.with_extension("candidate.toml").exists());
}

#[test]
fn bad_torque_limits_are_refused_with_the_flag_named() {
    for (limits, text) in [("0", "--torque-limits 0"), ("nan", "--torque-limits NaN")] {
        let out = Command::new(env!("CARGO_BIN_EXE_verify"))
            .args(["tradeoff", "--budget", "4", "--torque-limits", limits])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2));
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains(text) && e.contains("> 0"), "{e}");
    }
}
