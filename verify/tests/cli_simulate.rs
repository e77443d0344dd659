//! `verify simulate` and `verify reproduce` end to end: files written, errors reported with
//! a non-zero exit, and the reproduce JSON has the documented shape.

use std::process::Command;

fn verify(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(args)
        .output()
        .expect("run verify")
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("fxt-sim-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn simulate_writes_csv_png_and_svg() {
    let out_dir = tmp("simulate");
    let scen = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/case1.toml");
    let out = verify(&[
        "simulate",
        scen,
        "--duration",
        "0.5",
        "--set",
        "simulation.record_interval=0.01",
        "--out",
        out_dir.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["controller"], "FASMDOB-NFTSMC");
    assert_eq!(
        v["metrics"]["convergence_time"].as_array().unwrap().len(),
        3
    );
    let csv = std::fs::read_to_string(out_dir.join("case1.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "t",
        "q_1",
        "q_ref_3",
        "e_2",
        "tau_1",
        "T_3",
        "T_hat_1",
        "T_err_2",
        "chi_hat_3",
    ] {
        assert!(
            header.split(',').any(|c| c == col),
            "missing column {col}: {header}"
        );
    }
    assert_eq!(csv.lines().count(), 1 + 51);
    for fig in [
        "tracking",
        "errors",
        "torques",
        "estimation_errors",
        "adaptive_gains",
    ] {
        for ext in ["png", "svg"] {
            let p = out_dir.join(format!("case1_{fig}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            assert!(len > 1000, "{} ({len} bytes)", p.display());
        }
    }
    let png = std::fs::read(out_dir.join("case1_torques.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg = std::fs::read_to_string(out_dir.join("case1_torques.svg")).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("<polyline"),
        "svg without lines"
    );
    let _ = std::fs::remove_dir_all(&out_dir);
}

#[test]
fn figures_without_a_font_have_no_text() {
    let out_dir = tmp("nofont");
    let out = Command::new(env!("CARGO_BIN_EXE_verify"))
        .env("FXT_PLOT_FONT", "none")
        .args([
            "simulate",
            "--duration",
            "0.2",
            "--no-csv",
            "--out",
            out_dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(out_dir.join("simulation_errors.svg")).unwrap();
    assert!(!svg.contains("<text"), "text drawn without a font");
    let _ = std::fs::remove_dir_all(&out_dir);
}

#[test]
fn divergence_and_bad_files_exit_nonzero_with_a_report() {
    let out = verify(&[
        "simulate",
        "--duration",
        "0.5",
        "--no-plots",
        "--no-csv",
        "--set",
        "gains.reaching.K4=1e15",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("simulation stopped") && err.contains("t = ") && err.contains("q = ["),
        "{err}"
    );
    let bad = std::env::temp_dir().join(format!("fxt-bad-{}.toml", std::process::id()));
    std::fs::write(&bad, "[simulation]\ndt = 0\n").unwrap();
    let out = verify(&["simulate", bad.to_str().unwrap(), "--no-plots", "--no-csv"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("simulation.dt = 0") && err.contains(bad.to_str().unwrap()),
        "{err}"
    );
    let _ = std::fs::remove_file(&bad);
}

#[test]
fn reproduce_json_has_the_documented_shape() {
    // Short runs (the shape, not the numbers: means over 10–30 s are null for 1 s runs).
    let out = verify(&[
        "reproduce",
        "--json",
        "--set",
        "duration=1.0",
        "--set",
        "simulation.dt=5e-4",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cases = v["cases"].as_array().unwrap();
    assert_eq!(
        cases
            .iter()
            .map(|c| c["case"].as_u64().unwrap())
            .collect::<Vec<_>>(),
        vec![1, 2, 3, 4]
    );
    let keys = [
        "convergence_time",
        "mean_abs_error",
        "max_abs_torque",
        "mean_abs_torque",
        "observer_convergence_time",
        "mean_abs_estimation_error",
    ];
    let mut paper_nulls = 0;
    for c in cases {
        for row in c["rows"].as_array().unwrap() {
            for side in ["ours", "paper"] {
                let obj = row[side].as_object().unwrap_or_else(|| panic!("{row}"));
                for k in keys {
                    let val = obj
                        .get(k)
                        .unwrap_or_else(|| panic!("{side}.{k} missing in {row}"));
                    match val {
                        serde_json::Value::Null => paper_nulls += (side == "paper") as usize,
                        serde_json::Value::Array(a) => {
                            assert_eq!(a.len(), 3, "{side}.{k}");
                            assert!(a.iter().all(|x| x.is_number()), "{side}.{k}: {a:?}");
                        }
                        other => panic!("{side}.{k} = {other}"),
                    }
                }
            }
        }
    }
    assert!(paper_nulls > 0);
    let case1 = &cases[0]["rows"][0];
    assert_eq!(
        case1["paper"]["mean_abs_error"],
        serde_json::json!([5.59e-5, 5.63e-5, 6.44e-5])
    );
    assert!(case1["ours"]["convergence_time"].is_array());
    assert!(v["acceptance"]["checks"].as_array().unwrap().len() == 3);
    // --case filters.
    let out = verify(&[
        "reproduce",
        "--json",
        "--case",
        "3",
        "--set",
        "duration=0.2",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["cases"].as_array().unwrap().len(), 1);
    assert_eq!(v["cases"][0]["case"], 3);
}

/// `verify reproduce --model M` runs every case on M (the JSON names it, and the figures
/// differ); without `--model` it runs `paper_robot_l0`; an unknown name is an error that
/// lists the models.
#[test]
fn reproduce_runs_the_requested_model() {
    let run = |model: Option<&str>| {
        let mut args = vec![
            "reproduce",
            "--json",
            "--case",
            "3",
            "--set",
            "duration=0.2",
        ];
        if let Some(m) = model {
            args.extend(["--model", m]);
        }
        let out = verify(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let torque = |v: &serde_json::Value| v["cases"][0]["rows"][0]["ours"]["max_abs_torque"].clone();
    let (d0, l0, default) = (
        run(Some("paper_robot")),
        run(Some("paper_robot_l0")),
        run(None),
    );
    assert_eq!(d0["settings"]["model"], "paper_robot");
    assert_eq!(l0["settings"]["model"], "paper_robot_l0");
    assert_eq!(default["settings"]["model"], "paper_robot_l0");
    assert_eq!(torque(&l0), torque(&default));
    assert_ne!(
        torque(&d0),
        torque(&l0),
        "the two geometries need different torques"
    );
    let out = verify(&["reproduce", "--case", "3", "--model", "no_such_robot"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("no_such_robot") && err.contains("paper_robot_l0"),
        "{err}"
    );
}

/// Non-finite and negative numbers given as flags reach the scenario's validation (which
/// names the field and value), not the TOML parser or clap's flag parsing; `--gains`
/// loads a gain file.
#[test]
fn flags_are_validated_like_file_fields() {
    for (args, want) in [
        (&["--duration", "nan"][..], "duration = NaN: must be finite"),
        (&["--dt=inf"][..], "simulation.dt = inf: must be finite"),
        (&["--dt", "-1"][..], "simulation.dt = -1"),
        (&["--duration", "-2.5"][..], "duration = -2.5"),
        (&["--e0=0.1,nan,0"][..], "initial.e = NaN: must be finite"),
        (&["--gains", "no-such-gains.toml"][..], "gains.file: "),
    ] {
        let mut all = vec!["simulate", "--no-plots", "--no-csv"];
        all.extend_from_slice(args);
        let out = verify(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    let gains = concat!(env!("CARGO_MANIFEST_DIR"), "/gains/synthesized_3s.toml");
    let out_dir = tmp("gains-flag");
    let out = verify(&[
        "simulate",
        "--gains",
        gains,
        "--duration",
        "0.2",
        "--no-plots",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let copy = std::fs::read_to_string(out_dir.join("simulation.scenario.toml")).unwrap();
    assert!(copy.contains("synthesized_3s.toml"), "{copy}");
    let _ = std::fs::remove_dir_all(&out_dir);
}
