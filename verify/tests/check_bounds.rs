//! `verify check`: constraints (Table 2 fails exactly the B1 bound and its consequence),
//! bounds (printed / corrected / tightest / exact), the premise, the accuracy chain, and
//! the JSON shape.

use fxt_control::paper::PaperGains;
use fxt_verify::bounds::{self, ProofConstants};
use fxt_verify::check::{self, CheckOptions, CheckReport};
use std::path::Path;
use std::process::Command;

mod common;
use common::paper_scenario;

fn table2_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("gains/paper_table2.toml")
}

/// A given premise keeps these tests fast and independent of the estimate.
fn options() -> CheckOptions {
    CheckOptions {
        t_max: Some(vec![10.0]),
        t_rate_max: Some(vec![2.0]),
        t_jump: Some(vec![0.0]),
        ..CheckOptions::default()
    }
}

fn check_table2(sets: &[&str], o: &CheckOptions) -> CheckReport {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let (sc, label) = paper_scenario(&sets);
    check::check(
        &sc,
        &label,
        &fxt_verify::source::Source::File(table2_path().to_path_buf()),
        o,
    )
    .unwrap()
}

#[test]
fn table2_fails_exactly_the_b1_bound_and_its_consequence() {
    let r = check_table2(&["requirement.accuracy=0.05"], &options());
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
fn table2_bounds_as_printed_corrected_tightest_exact() {
    let b = bounds::bounds(&PaperGains::paper_table2(), &ProofConstants::default());
    for i in 0..3 {
        assert!(b.observer.as_printed[i] < 0.0);
        assert!(b.reaching.as_printed[i] < 0.0);
        assert!(b.sliding_e2.as_printed[i] < 0.0);
        for p in [
            &b.observer,
            &b.observer_paper_system,
            &b.reaching,
            &b.sliding_e1,
            &b.sliding_e2,
        ] {
            assert!(
                p.corrected[i] >= p.tightest[i] && p.tightest[i] >= p.exact[i] && p.exact[i] > 0.0
            );
        }
    }
    // docs/bounds.md values (coordinate 0).
    let close = |a: f64, b: f64| (a - b).abs() < 5e-5 * b;
    assert!(
        close(b.observer.corrected[0], 22.45031),
        "{}",
        b.observer.corrected[0]
    );
    assert!(
        close(b.reaching.corrected[0], 11.98419),
        "{}",
        b.reaching.corrected[0]
    );
    assert!(
        close(b.reaching.corrected[1], 5.99210),
        "{}",
        b.reaching.corrected[1]
    );
    assert!(close(b.sliding_e1.corrected[0], 7.15344));
    assert!(close(b.sliding_e2.corrected[0], 16.72746));
    assert!(
        close(b.observer_paper_system.exact[0], 3.96915),
        "{}",
        b.observer_paper_system.exact[0]
    );
    assert!(
        close(b.observer_paper_system.tightest[0], 4.05962),
        "{}",
        b.observer_paper_system.tightest[0]
    );
    assert!(
        close(b.reaching.exact[0], 8.37543),
        "{}",
        b.reaching.exact[0]
    );
}

#[test]
fn the_premise_estimate_covers_the_window_and_feeds_the_chain() {
    let r = check_table2(&["duration=10"], &CheckOptions::default());
    assert_eq!(r.premise.source, "estimated");
    let e = r.premise.estimate.as_ref().unwrap();
    assert!(e.samples > 1000);
    assert!(e.method.contains("not a proof"));
    assert_eq!(e.safety_factor, fxt_verify::premise::SAFETY_FACTOR);
    for i in 0..3 {
        let b = &r.premise.bounds;
        assert!(
            b.t_max[i] > 0.0 && b.t_rate_max[i] > 0.0 && b.t_jump[i] > 0.0,
            "{b:?}"
        );
        assert_eq!(b.t_rate_max[i], e.sampled.t_rate_max[i] * e.safety_factor);
        let c = &r.chain.coordinates[i];
        // The window starts after T_v + T_m and the settling bound adds T_v + T_m + T_e.
        assert!((c.window_start - c.observer_time[0] - c.reaching_time[0]).abs() < 1e-12);
        assert!(
            (c.settling_bound
                - c.window_start
                - c.observer_time[0]
                - c.reaching_time[0]
                - c.sliding_time[0])
                .abs()
                < 1e-9
        );
        assert!(c.settling_bound_exact < c.settling_bound);
        // Regions chain: the reaching region is (34) with Pi = |s| observer_sigma.
        assert!(c.observer_region > 0.0 && c.reaching_region > 0.0 && c.sliding_region > 0.0);
    }
    // Table 2 misses 1e-3 (its B1 gives e* = 5.1e-5, but the chain's regions are larger).
    assert!(
        !r.ok && r.failures.iter().any(|f| f.contains("accuracy target")),
        "{:?}",
        r.failures
    );
}

#[test]
fn a_budget_below_the_settling_bound_fails_and_is_named() {
    let r = check_table2(
        &["requirement.budget=5", "requirement.accuracy=0.05"],
        &options(),
    );
    assert_eq!(r.budget_met.as_ref().map(|v| v.len()), Some(3));
    assert!(
        r.failures
            .iter()
            .any(|f| f.contains("exceeds the budget 5 s")),
        "{:?}",
        r.failures
    );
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
        "--t-max",
        "10",
        "--t-rate-max",
        "2,2,2",
        "--t-jump",
        "0",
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
    for phase in [
        "observer",
        "observer_paper_system",
        "reaching",
        "sliding_e1",
        "sliding_e2",
    ] {
        for kind in ["as_printed", "corrected", "tightest", "exact"] {
            let a = v["bounds"][phase][kind]
                .as_array()
                .unwrap_or_else(|| panic!("{phase}.{kind}"));
            assert_eq!(a.len(), 3);
            assert!(a.iter().all(|x| x.is_number()));
        }
    }
    assert_eq!(v["premise"]["source"], "given");
    assert_eq!(v["regions"]["observer_sigma"].as_array().unwrap().len(), 3);
    assert_eq!(v["chain"]["coordinates"].as_array().unwrap().len(), 3);
    assert!(v["chain"]["coordinates"][0]["settling_bound"].is_number());
    let failures = v["failures"].as_array().unwrap();
    assert_eq!(
        failures
            .iter()
            .filter(|f| f.as_str().unwrap().starts_with("constraint"))
            .count(),
        6
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("failure(s)"));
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
            &["--t-max", "-1,2,3"][..],
            "--t-max: value 1 is -1; it must be finite and >= 0",
        ),
        (
            &["--t-rate-max", "2,-0.5,1"][..],
            "--t-rate-max: value 2 is -0.5",
        ),
        (
            &["--t-rate-max", "2,1"][..],
            "--t-rate-max has 2 values; the model has 3 coordinates",
        ),
        (
            &["--set", "uncertainty.nominal_factor_range=[-1.0, 1.0]"][..],
            "uncertainty.nominal_factor_range = [-1, 1]: must be [lo, hi] with 0 < lo <= hi",
        ),
        (&["--gamma0", "-0.5"][..], "gamma0 = -0.5: 0 < gamma0 < 1"),
    ] {
        let mut all = vec!["check", "--gains", p];
        all.extend_from_slice(args);
        let out = run(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

/// `--model` never silently replaces the model a scenario file names: a contradiction is
/// an error (exit 2) naming both; without `--model` the file's model is used, and a file
/// that names none takes the flag's.
#[test]
fn cli_model_flag_must_agree_with_the_scenario_file() {
    let dir = std::env::temp_dir().join(format!("fxt-model-agree-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let gains = table2_path();
    let g = gains.to_str().unwrap();
    let other = dir.join("other.toml");
    std::fs::write(&other, "model = \"some_other_arm\"\n").unwrap();
    let out = run(&[
        "check",
        "--model",
        "paper_robot",
        "--scenario",
        other.to_str().unwrap(),
        "--gains",
        g,
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--model paper_robot contradicts")
            && err.contains("model = \"some_other_arm\""),
        "{err}"
    );
    // Without the flag, the file's model is the one looked up.
    let out = run(&["check", "--scenario", other.to_str().unwrap(), "--gains", g]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("model = \"some_other_arm\": unknown model"),
        "{err}"
    );
    for (text, flag) in [
        ("model = \"paper_robot\"\n", None),
        ("duration = 5.0\n", Some("paper_robot")),
    ] {
        let f = dir.join("same.toml");
        std::fs::write(&f, text).unwrap();
        let mut args = vec![
            "check",
            "--scenario",
            f.to_str().unwrap(),
            "--gains",
            g,
            "--json",
        ];
        args.extend(flag.iter().flat_map(|m| ["--model", *m]));
        let out = run(&args);
        let json: serde_json::Value = serde_json::from_slice(&out.stdout)
            .unwrap_or_else(|e| panic!("{text}: {e}: {}", String::from_utf8_lossy(&out.stderr)));
        assert_eq!(json["model"], "paper_robot", "{text}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
