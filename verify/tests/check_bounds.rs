//! `verify check`: constraints (Table 2 fails exactly the B1 bound and its consequence),
//! bounds (printed / corrected / exact), regions, and the JSON shape.

use fxt_control::paper::PaperGains;
use fxt_verify::bounds::{self, DisturbanceBounds, ProofConstants};
use fxt_verify::check::{self, CheckOptions};
use std::path::Path;
use std::process::Command;

fn table2_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("gains/paper_table2.toml")
}

/// Fixed disturbance bounds keep these tests fast and independent of the estimate.
fn options() -> CheckOptions {
    CheckOptions {
        disturbance: Some(DisturbanceBounds {
            t_max: vec![10.0],
            t_rate_max: vec![2.0],
        }),
        ..CheckOptions::default()
    }
}

#[test]
fn table2_fails_exactly_the_b1_bound_and_its_consequence() {
    let r = check::check_file("paper_robot", &table2_path(), &options()).unwrap();
    assert!(!r.ok);
    let failed: Vec<(&str, &str, usize)> = r
        .constraints
        .iter()
        .filter(|c| !c.ok)
        .map(|c| (c.group, c.field.as_str(), c.index))
        .collect();
    let expected: Vec<(&str, &str, usize)> = (0..3)
        .map(|i| ("surface", "B1", i))
        .chain((0..3).map(|i| ("surface", "K1+K3*H1", i)))
        .collect();
    assert_eq!(failed, expected);
    let b1 = r.constraints.iter().find(|c| !c.ok).unwrap();
    assert_eq!(b1.value, 0.3);
    assert!(b1.name.contains("2(g2-1)/pi"), "{}", b1.name);
    assert!(
        b1.detail.contains("H1 = -1.8471") && b1.detail.contains("repelling"),
        "{}",
        b1.detail
    );
    // L3 > 2/pi passes, and is reported with its threshold.
    let l3: Vec<_> = r
        .constraints
        .iter()
        .filter(|c| c.name.contains("L3 > 2/pi"))
        .collect();
    assert_eq!(l3.len(), 3);
    assert!(l3.iter().all(|c| c.ok && c.detail.contains("0.636620")));
    // The derived check carries K1 + K3*H1.
    let d = r
        .constraints
        .iter()
        .find(|c| c.field == "K1+K3*H1")
        .unwrap();
    assert!((d.value - (1.0 - 1.8471036)).abs() < 1e-6, "{}", d.value);
    // Consequence: e* ≈ 5.10e-5, and the simulated sliding motion ends there.
    assert_eq!(r.sliding_equilibria.len(), 3);
    for e in &r.sliding_equilibria {
        let es = e.e_star.unwrap();
        assert!((es - 5.10e-5).abs() < 0.01e-5, "e* = {es}");
        assert!(
            (e.e_after_40s - es).abs() < 1e-7,
            "{} vs {es}",
            e.e_after_40s
        );
        assert!(e.h1 < 0.0 && e.origin_slope < 0.0);
        assert!(!e.reproduce.is_empty());
    }
}

#[test]
fn table2_with_b1_inside_the_bound_passes_everything() {
    let mut g = PaperGains::paper_table2();
    g.surface.big_b1 = [0.1; 3];
    let c = check::constraints(&g, &ProofConstants::default());
    assert!(
        c.iter().all(|c| c.ok),
        "{:?}",
        c.iter().filter(|c| !c.ok).collect::<Vec<_>>()
    );
    // And a bad proof constant is reported.
    let k = ProofConstants {
        gamma0: 1.0,
        ..Default::default()
    };
    let bad: Vec<_> = check::constraints(&g, &k)
        .into_iter()
        .filter(|c| !c.ok)
        .collect();
    assert_eq!(bad.len(), 1);
    assert_eq!(
        (bad[0].group, bad[0].field.as_str()),
        ("constants", "gamma0")
    );
}

#[test]
fn table2_bounds_printed_negative_corrected_dominate_exact() {
    let b = bounds::bounds(&PaperGains::paper_table2(), &ProofConstants::default());
    for i in 0..3 {
        assert!(b.observer.as_printed[i] < 0.0);
        assert!(b.reaching.as_printed[i] < 0.0);
        assert!(b.sliding_e2.as_printed[i] < 0.0);
        for p in [&b.observer, &b.reaching, &b.sliding_e1, &b.sliding_e2] {
            assert!(p.corrected[i] >= p.exact[i] && p.exact[i] > 0.0);
        }
    }
    // Values in BOUNDS.md (coordinate 0).
    let close = |a: f64, b: f64| (a - b).abs() < 5e-5 * b;
    assert!(
        close(b.observer.corrected[0], 22.45031),
        "{}",
        b.observer.corrected[0]
    );
    assert!(
        close(b.reaching.corrected[0], 16.76328),
        "{}",
        b.reaching.corrected[0]
    );
    assert!(close(b.sliding_e1.corrected[0], 7.15344));
    assert!(close(b.sliding_e2.corrected[0], 16.72746));
    assert!(
        close(b.observer.exact[0], 3.96915),
        "{}",
        b.observer.exact[0]
    );
    assert!(
        close(b.reaching.exact[0], 8.37543),
        "{}",
        b.reaching.exact[0]
    );
}

#[test]
fn lumped_disturbance_estimate_is_positive_and_reported() {
    let opts = CheckOptions {
        estimate: check::EstimateOptions {
            dt: 0.5,
            ..Default::default()
        },
        ..CheckOptions::default()
    };
    let r = check::check_file("paper_robot", &table2_path(), &opts).unwrap();
    assert_eq!(r.disturbance.source, "estimated");
    let e = r.disturbance.estimate.as_ref().unwrap();
    assert!(e.samples > 1000);
    assert!(e.method.contains("not a proof"));
    for i in 0..3 {
        let (t, rt) = (
            r.disturbance.bounds.t_max[i],
            r.disturbance.bounds.t_rate_max[i],
        );
        assert!(
            t > 0.0 && t.is_finite() && rt > 0.0 && rt.is_finite(),
            "{t} {rt}"
        );
        assert!(r.regions.observer_sigma[i] > 0.0 && r.regions.reaching_s[i] > 0.0);
        assert!(r.regions.sliding_e[i] <= 0.05 + 1e-15);
    }
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(args)
        .output()
        .expect("run verify")
}

#[test]
fn cli_json_has_the_documented_shape() {
    let p = table2_path();
    let out = run(&[
        "check",
        "--model",
        "paper_robot",
        "--gains",
        p.to_str().unwrap(),
        "--json",
        "--t-bound",
        "10",
        "--t-rate-bound",
        "2,2,2",
    ]);
    // Table 2 fails a constraint: non-zero exit, JSON still printed.
    assert!(!out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["ok"], false);
    let cs = v["constraints"].as_array().unwrap();
    assert!(cs.len() > 100);
    for c in cs {
        assert!(
            c["name"].is_string()
                && c["ok"].is_boolean()
                && c["value"].is_number()
                && c["detail"].is_string()
        );
    }
    for phase in ["observer", "reaching", "sliding_e1", "sliding_e2"] {
        for kind in ["as_printed", "corrected", "exact"] {
            let a = v["bounds"][phase][kind]
                .as_array()
                .unwrap_or_else(|| panic!("{phase}.{kind}"));
            assert_eq!(a.len(), 3);
            assert!(a.iter().all(|x| x.is_number()));
        }
    }
    assert_eq!(v["disturbance"]["source"], "given");
    assert!(v["regions"]["observer_sigma"].as_array().unwrap().len() == 3);
    assert!(String::from_utf8_lossy(&out.stderr).contains("6 constraint(s) violated"));
}

#[test]
fn cli_bad_gain_file_stops_with_field_and_value() {
    let dir = std::env::temp_dir().join(format!("fxt-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.toml");
    let text = std::fs::read_to_string(table2_path())
        .unwrap()
        .replace("g1 = 0.7", "g1 = nan");
    std::fs::write(&f, text).unwrap();
    let out = run(&["check", "--gains", f.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("g1[0] = NaN is not finite"), "{err}");
    assert!(out.stdout.is_empty());
    let out = run(&["check", "--model", "nope", "--gains", f.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown model"));
}

/// Negative numbers given as flag values reach the range checks, which name the flag,
/// the position and the value, instead of being read as unknown flags by the parser.
#[test]
fn cli_negative_flag_values_get_range_errors() {
    let p = table2_path();
    let p = p.to_str().unwrap();
    for (args, want) in [
        (
            &["--t-bound", "-1,2,3"][..],
            "--t-bound: value 1 is -1; disturbance bounds must be finite and >= 0",
        ),
        (
            &["--t-rate-bound", "2,-0.5,1"][..],
            "--t-rate-bound: value 2 is -0.5",
        ),
        (
            &["--t-rate-bound", "2,1"][..],
            "--t-rate-bound has 2 values; the model has 3 coordinates",
        ),
        (
            &["--nominal-factor", "-2"][..],
            "--nominal-factor -2 must be in (0, 1]",
        ),
    ] {
        let mut all = vec!["check", "--gains", p];
        all.extend_from_slice(args);
        let out = run(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(want), "{args:?}: {err}");
    }
    // A negative proof constant is not a parse error either: it is reported as the
    // violated condition it is.
    let out = run(&["check", "--gains", p, "--gamma0", "-0.5"]);
    assert!(!out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("[FAIL] constants.gamma0"),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
