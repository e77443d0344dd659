//! `verify synthesize`: gains that meet a settling budget and an accuracy under the
//! tightest bounds and the accuracy chain (re-checked by `verify check`), a confirming
//! certificate written next to them, the closest budget when a requirement cannot be met,
//! and effort weights that move the design.

use fxt_verify::check::{self, CheckOptions};
use fxt_verify::scenario::{Experiment, Scenario};
use fxt_verify::synth::{self, program::GAINS, SynthOptions};
use std::path::PathBuf;
use std::process::Command;

mod common;
use common::paper_scenario;

type Model = fxt_generated::paper_robot::Generated;

fn scenario(budget: f64) -> (Scenario, String) {
    let sets = [
        format!("requirement.budget={budget}"),
        "requirement.accuracy=1e-3".into(),
        "duration=4.0".into(),
        "simulation.dt=5e-4".into(),
    ];
    paper_scenario(&sets)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fxt-synth-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// No confirming certificate and no grid search: the program alone (fast in tests).
fn quick() -> SynthOptions {
    SynthOptions {
        samples: 0,
        search_exponents: false,
        search_constants: false,
        ..SynthOptions::default()
    }
}

#[test]
fn synthesized_gains_meet_the_requirement_under_verify_check() {
    let (sc, label) = scenario(3.0);
    let experiment = Experiment::<3>::new::<Model>(&sc, &label).unwrap();
    let t = fxt_verify::scenario::default_gains::<3>();
    let work = tmp("check").join("g.toml");
    let s = synth::synthesize::<Model, 3>(
        &experiment,
        &t,
        &quick(),
        &work,
        &fxt_verify::certify::Silent,
    )
    .unwrap();
    let f = s.file.expect("3 s and 1e-3 are feasible");
    for c in &s.coordinates {
        assert!(
            c.solved.settling <= 3.0 && c.solved.settling > 2.5,
            "{:?}",
            c.solved
        );
        assert!(c.solved.region <= 1e-3);
    }
    // omega_e at the accuracy, B1 inside its bound.
    assert!(f.gains.surface.omega_e.iter().all(|w| *w == 1e-3));
    // Through the file: verify check agrees (constraints, accuracy, budget), with the
    // constants and the premise the file carries.
    std::fs::write(
        &work,
        fxt_verify::gains_file::file_to_toml(&f, &["test".into()]),
    )
    .unwrap();
    let r = check::check(
        &sc,
        &label,
        &fxt_verify::source::Source::File(work.to_path_buf()),
        &CheckOptions::default(),
    )
    .unwrap();
    assert!(r.ok, "{:?}", r.failures);
    assert_eq!(r.constants_source, "gain file");
    assert_eq!(r.premise.source, "gain file");
    assert!(r
        .chain
        .coordinates
        .iter()
        .all(|c| c.settling_bound <= 3.0 && c.meets_accuracy));
    // The effort is the weighted sum of the decision gains.
    let sum: f64 = s
        .coordinates
        .iter()
        .flat_map(|c| c.solved.gains.iter())
        .sum();
    let eff: f64 = s.coordinates.iter().map(|c| c.solved.effort).sum();
    assert!((eff - sum).abs() < 1e-9 * sum);
}

#[test]
fn an_impossible_budget_reports_the_closest_one() {
    let (mut sc, label) = scenario(0.02);
    let t = fxt_verify::scenario::default_gains::<3>();
    let o = SynthOptions {
        gain_box: [1e-3, 1e3],
        ..quick()
    };
    // With the URDF's 500 N·m the budget is below the least time the actuators allow:
    // refused with the numbers.
    let experiment = Experiment::<3>::new::<Model>(&sc, &label).unwrap();
    let e = synth::synthesize::<Model, 3>(
        &experiment,
        &t,
        &o,
        &tmp("least").join("g.toml"),
        &fxt_verify::certify::Silent,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("below the least time the actuators allow") && e.contains("0.04"),
        "{e}"
    );
    // Without a limit, the program's own closest budget.
    sc.requirement.torque_limit = Some(fxt_verify::scenario::TorqueLimitSpec::Urdf(
        fxt_verify::scenario::UrdfKeyword::None,
    ));
    let experiment = Experiment::<3>::new::<Model>(&sc, &label).unwrap();
    let s = synth::synthesize::<Model, 3>(
        &experiment,
        &t,
        &o,
        &tmp("closest").join("g.toml"),
        &fxt_verify::certify::Silent,
    )
    .unwrap();
    assert!(s.file.is_none());
    let closest = s
        .closest_budget
        .expect("some budget is feasible with gains <= 1e3");
    assert!(closest > 0.02, "{closest}");
    // ... and that budget is met.
    let (mut sc, label) = scenario(closest);
    sc.requirement.torque_limit = Some(fxt_verify::scenario::TorqueLimitSpec::Urdf(
        fxt_verify::scenario::UrdfKeyword::None,
    ));
    let experiment = Experiment::<3>::new::<Model>(&sc, &label).unwrap();
    let s = synth::synthesize::<Model, 3>(
        &experiment,
        &t,
        &o,
        &tmp("closest2").join("g.toml"),
        &fxt_verify::certify::Silent,
    )
    .unwrap();
    assert!(s.file.is_some());
}

#[test]
fn a_heavy_weight_lowers_its_gain() {
    let (sc, label) = scenario(3.0);
    let experiment = Experiment::<3>::new::<Model>(&sc, &label).unwrap();
    let t = fxt_verify::scenario::default_gains::<3>();
    let ks = GAINS.iter().position(|g| g.1 == "K_s").unwrap();
    let plain = synth::synthesize::<Model, 3>(
        &experiment,
        &t,
        &quick(),
        &tmp("w1").join("g.toml"),
        &fxt_verify::certify::Silent,
    )
    .unwrap();
    let mut o = quick();
    o.weights[ks] = 20.0;
    let heavy = synth::synthesize::<Model, 3>(
        &experiment,
        &t,
        &o,
        &tmp("w2").join("g.toml"),
        &fxt_verify::certify::Silent,
    )
    .unwrap();
    let k = |s: &synth::Synthesis<3>| s.coordinates[0].solved.gains[ks];
    assert!(k(&heavy) < k(&plain), "{} vs {}", k(&heavy), k(&plain));
}

#[test]
fn cli_writes_gains_and_their_certificate() {
    let dir = tmp("cli");
    let f = dir.join("g.toml");
    let bin = env!("CARGO_BIN_EXE_verify");
    let out = Command::new(bin)
        .args([
            "synthesize",
            "--budget",
            "3",
            "--accuracy",
            "1e-3",
            "--samples",
            "3",
            "--no-search",
        ])
        .args([
            "--set",
            "duration=4.0",
            "--set",
            "simulation.dt=5e-4",
            "--json",
            "--out",
        ])
        .arg(&f)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["ok"], true);
    assert_eq!(v["certificate"]["ok"], true);
    assert!(
        !dir.join("g.candidate.toml").exists(),
        "the candidate became the gain file"
    );
    let cert: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(f.with_extension("certificate.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(cert["ok"], true);
    assert_eq!(cert["gains_file"], f.display().to_string());
    assert_eq!(
        cert["gains_sha256"],
        fxt_verify::certify::sha256_file(&f).unwrap()
    );
    // The written file carries its requirement: verify check needs no flags.
    let out = Command::new(bin)
        .args(["check", "--json", "--gains"])
        .arg(&f)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["requirement"]["budget"], 3.0);
    // Unknown weight names and a missing budget are errors.
    let out = Command::new(bin)
        .args(["synthesize", "--budget", "3", "--weights", "K9=1"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown gain `K9`"));
    let out = Command::new(bin).args(["synthesize"]).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("settling budget is required"));
}

/// A torque limit below the effort-minimal gains' commanded peak: the plant saturates at
/// it, the certificate applies the chain from each run's last saturation instant, and the
/// gain file and its certificate say so (the loop's limit, the saturated runs).
#[test]
fn a_torque_limit_below_the_commanded_peak_saturates_the_plant() {
    let dir = tmp("torque");
    let f = dir.join("g.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(["synthesize", "--budget", "3", "--accuracy", "1e-3"])
        .args(["--torque-limit", "2000", "--samples", "3", "--no-search"])
        .args(["--set", "duration=4.0", "--set", "simulation.dt=5e-4"])
        .args(["--json", "--out"])
        .arg(&f)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let c: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(f.with_extension("certificate.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(c["ok"], true, "{}", c["failures"]);
    assert_eq!(
        c["loop"]["torque_limit"],
        serde_json::json!([2000.0, 2000.0, 2000.0])
    );
    assert!(
        c["saturation"]["saturated_runs"].as_u64().unwrap() >= 1,
        "{}",
        c["saturation"]
    );
    let peak = c["measured"]["max_abs_torque"].as_array().unwrap();
    assert!(
        peak.iter().any(|p| p.as_f64().unwrap() > 2000.0),
        "{peak:?}"
    );
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(text.contains("torque_limit = 2000"), "{text}");
}

/// The premise time scale (`fxt_synth` module docs): in the 1 kHz zero-order-hold loop
/// with an encoder, the quantized measurements make the torque chatter, so the certificate
/// of the first round finds the rate of `T` at 10 ms far above the noise-free estimate.
/// The next round then states its premise at a larger scale (and the gain file and the
/// certificate carry it). Two rounds only: the test checks the choice, not the outcome.
#[test]
fn a_failed_premise_under_quantization_moves_to_a_larger_time_scale() {
    let out = Command::new(env!("CARGO_BIN_EXE_verify"))
        .args(["synthesize", "--budget", "10", "--accuracy", "1e-3"])
        .args(["--control-rate", "1000", "--quantization", "5.992e-6"])
        .args(["--initial-error", "0.5", "--initial-rate", "0.1"])
        .args(["--torque-limit", "500", "--samples", "4", "--no-search"])
        .args(["--rounds", "2", "--set", "duration=6.0", "--json"])
        .output()
        .unwrap();
    let r: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    let rounds = r["synthesis"]["rounds"].as_array().unwrap();
    let scale = |k: usize| rounds[k]["premise"]["time_scale"].as_f64().unwrap();
    assert_eq!(scale(0), 0.01, "{}", rounds[0]);
    let failed = rounds[0]["certificate_failures"].to_string();
    assert!(failed.contains("premise failed"), "{failed}");
    assert!(scale(1) > 0.01, "{}", rounds[1]);
    let source = rounds[1]["source"].as_str().unwrap();
    assert!(source.contains("(of least effort)"), "{source}");
}

/// An accuracy below what the measurements allow is refused before any program is
/// solved, with the floor's numbers: an encoder step of 0.004 rad allows no better than
/// 0.002 rad, a noise of 0.003 rad no better than 0.003 rad (the larger of the two).
#[test]
fn an_accuracy_below_the_encoder_or_the_noise_is_refused_with_the_floor() {
    let refuse = |extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_verify"))
            .args(["synthesize", "--budget", "10", "--accuracy", "1e-3"])
            .args(["--control-rate", "1000"])
            .args(extra)
            .output()
            .unwrap();
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let e = refuse(&["--quantization", "0.004"]);
    assert!(
        e.contains("below what the measurements allow on coordinate 0") && e.contains("2.0000e-3"),
        "{e}"
    );
    let e = refuse(&["--quantization", "0.004", "--noise-q", "0,0.003,0"]);
    assert!(e.contains("coordinate 0") && e.contains("2.0000e-3"), "{e}");
    let e = refuse(&["--quantization", "1e-4", "--noise-q", "0,0.003,0"]);
    assert!(e.contains("coordinate 1") && e.contains("3.0000e-3"), "{e}");
}

/// The synthesis for a sampled loop keeps every slope of the loop times the control period
/// at most `SAMPLED_STIFFNESS` (the gains that lost the paper robot's 1 kHz loop had 2.8),
/// and the constraint is what holds it there: the continuous-time synthesis of the same
/// requirement goes above it.
#[test]
fn a_sampled_loop_synthesis_keeps_the_loop_slopes_within_the_control_period() {
    use fxt_verify::synth::program::{Stiffness, SAMPLED_STIFFNESS};
    let run = |extra: &[&str]| {
        let mut sets = vec![
            "requirement.budget=10".to_string(),
            "requirement.accuracy=1e-3".into(),
            "initial_set.limits=false".into(),
            "initial_set.e_box=0.5".into(),
        ];
        sets.extend(extra.iter().map(|s| s.to_string()));
        let (sc, label) = paper_scenario(&sets);
        let experiment = Experiment::<3>::new::<Model>(&sc, &label).unwrap();
        let t = fxt_verify::scenario::default_gains::<3>();
        let work = tmp("stiffness").join("g.toml");
        let s = synth::synthesize::<Model, 3>(
            &experiment,
            &t,
            &quick(),
            &work,
            &fxt_verify::certify::Silent,
        )
        .unwrap();
        let f = s.file.expect("feasible");
        (s.coordinates, f.gains)
    };
    // At 100 Hz the limit (50 s⁻¹) is below what the ideal loop's gains ask.
    let (sampled, _) = run(&["simulation.mode=\"sampled\"", "simulation.rate_hz=100"]);
    for c in &sampled {
        let k = c.stiffness.expect("a sampled loop reports its slopes");
        assert!(
            k.largest() <= SAMPLED_STIFFNESS * (1.0 + 1e-6),
            "coordinate {}: {k:?}",
            c.index
        );
    }
    let (ideal, gains) = run(&[]);
    assert!(ideal.iter().all(|c| c.stiffness.is_none()));
    let one = |i: usize| {
        let mut g = fxt_verify::gains_file::resize::<3, 1>(&gains);
        fxt_verify::gains_file::copy_coordinate(&gains, i, &mut g, 0);
        Stiffness::of(&g, 0.5).times(1e-2).largest()
    };
    let largest = (0..3).map(one).fold(0.0, f64::max);
    assert!(
        largest > SAMPLED_STIFFNESS,
        "the continuous-time gains ({largest}) would not test the constraint"
    );
}
