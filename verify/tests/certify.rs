//! `verify certify` / `verify merge`: deterministic samples from the requirement's
//! classes, shards that merge into the same certificate, Table 2 failing on its B1
//! condition and its accuracy, the premise check (including gains facing a stronger
//! disturbance than they were synthesised for), the guarantee, and atomic writes.

use fxt_verify::certify::{self, SweepOptions};
use fxt_verify::check::CheckOptions;
use fxt_verify::scenario::{Experiment, Scenario};
use std::path::PathBuf;

mod common;
use common::paper_scenario;

/// `verify certify` on a gain file, without a progress bar.
fn certify_file(
    sc: &fxt_verify::scenario::Scenario,
    label: &str,
    gains: &std::path::Path,
    o: &SweepOptions,
    co: &CheckOptions,
) -> Result<certify::Certificate, certify::CertifyError> {
    let gains = fxt_verify::source::Source::File(gains.to_path_buf());
    certify::certify(sc, label, &gains, o, co, &certify::Silent)
}

fn table2() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("gains/paper_table2.toml")
}

/// The paper robot's default scenario, 4 s runs at dt = 5e-4, the main job's requirement.
fn quick_scenario() -> (Scenario, String) {
    let sets = [
        "duration=4.0",
        "simulation.dt=5e-4",
        "requirement.budget=3.0",
        "requirement.accuracy=1e-3",
    ]
    .map(String::from);
    paper_scenario(&sets)
}

/// The main job's requirement on the default scenario (RK4 at its dt = 1e-4: the
/// synthesized gains' corner runs need it), for certificates with the bound's horizon.
fn scenario_3s() -> (Scenario, String) {
    let sets = ["requirement.budget=3.0", "requirement.accuracy=1e-3"].map(String::from);
    paper_scenario(&sets)
}

/// 4 runs of the scenario's 4 s (not the bound's horizon: Table 2's bound is 38 s).
fn quick() -> SweepOptions {
    SweepOptions {
        samples: 4,
        horizon: certify::Horizon::Scenario,
        ..SweepOptions::default()
    }
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("fxt-certify-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn samples_are_deterministic_and_cover_the_classes() {
    use fxt_generated::paper_robot::Generated;
    let (mut sc, label) = quick_scenario();
    // Under the URDF's effort limits (the default) the initial set is the ±0.5 rad box.
    let limited = Experiment::<3>::new::<Generated>(&sc, &label).unwrap();
    assert_eq!(
        limited.requirement.initial_error_source,
        ["box", "box", "box"]
    );
    assert_eq!(limited.requirement.initial_error, vec![[-0.5, 0.5]; 3]);
    // With unlimited actuators: the joints' URDF limits ±3.14159 around
    // q_d(0) = [0.3, −0.3, −0.3], the base a ±1 rad box.
    sc.requirement.torque_limit = Some(fxt_verify::scenario::TorqueLimitSpec::Urdf(
        fxt_verify::scenario::UrdfKeyword::None,
    ));
    let experiment = Experiment::<3>::new::<Generated>(&sc, &label).unwrap();
    let req = &experiment.requirement;
    assert_eq!(
        req.initial_error_source,
        ["box", "URDF limits", "URDF limits"]
    );
    assert_eq!(req.initial_error[0], [-1.0, 1.0]);
    // The URDF writes the limits as 3.14159, not π.
    let urdf_limit = fxt_generated::paper_robot::COORDINATE_INFO[1]
        .limits
        .unwrap()
        .0;
    assert!((req.initial_error[1][0] - (urdf_limit + 0.3)).abs() < 1e-12);
    assert_eq!(
        certify::sample(&experiment, 1, 5),
        certify::sample(&experiment, 1, 5)
    );
    assert_ne!(
        certify::sample(&experiment, 1, 5),
        certify::sample(&experiment, 1, 6)
    );
    assert_ne!(
        certify::sample(&experiment, 1, 5),
        certify::sample(&experiment, 2, 5),
        "the seed matters"
    );
    let s0 = certify::sample(&experiment, 1, 0);
    for (a, b) in s0.e0.iter().zip([-0.3, 0.3, 0.3]) {
        assert!(
            (a - b).abs() < 1e-12,
            "sample 0 is the scenario (Case 1): {:?}",
            s0.e0
        );
    }
    let (c1, c2) = (
        certify::sample(&experiment, 1, 1),
        certify::sample(&experiment, 1, 2),
    );
    for i in 0..3 {
        let lim = req.initial_error[i];
        assert!(
            c1.e0[i] == lim[0] || c1.e0[i] == lim[1],
            "sample 1 is a corner"
        );
        assert_eq!(
            c1.e0[i] + c2.e0[i],
            lim[0] + lim[1],
            "samples 1 and 2 are opposite corners"
        );
    }
    for k in 3..60 {
        let s = certify::sample(&experiment, 1, k);
        for i in 0..3 {
            assert!(s.e0[i] >= req.initial_error[i][0] && s.e0[i] <= req.initial_error[i][1]);
            assert!(s.qd0[i].abs() <= req.initial_velocity[i]);
        }
        assert!((0.7..=1.0).contains(&s.nominal_factor));
        assert!((0.5..=1.5).contains(&s.disturbance_amplitude));
        assert!((0.5..=2.0).contains(&s.disturbance_frequency));
    }
}

#[test]
fn table2_certificate_fails_and_shards_merge() {
    let (sc, label) = quick_scenario();
    let o = CheckOptions::default();
    let whole = certify_file(&sc, &label, &table2(), &quick(), &o).unwrap();
    assert!(
        !whole.ok,
        "Table 2 violates B1 < 2(g2−1)/π and misses 1e-3 within 3 s"
    );
    assert!(!whole.constraints_ok);
    assert!(whole.violated_constraints.iter().any(|c| c.contains("B1")));
    assert!(
        whole
            .failures
            .iter()
            .any(|f| f.contains("misses the accuracy target")),
        "{:?}",
        whole.failures
    );
    assert_eq!(whole.runs.len(), 4);
    assert_eq!(
        whole.failed_runs,
        0,
        "{:?}",
        whole.runs.iter().find_map(|r| r.error.clone())
    );
    assert_eq!(
        whole.model_sha256,
        fxt_generated::paper_robot::SOURCE_SHA256
    );
    assert_eq!(whole.gains_sha256.len(), 64);
    // Case 1 (sample 0) gets within 1e-3 inside the 4 s run (the paper: 2.8–3.5 s).
    let s0 = &whole.runs[0].probe.as_ref().unwrap().settling_time;
    assert!(s0.iter().all(|t| *t > 0.5 && *t < 3.9), "{s0:?}");

    let dir = tmp("shards");
    let mut files = Vec::new();
    for i in 0..2 {
        let sweep = SweepOptions {
            shard: (i, 2),
            ..quick()
        };
        let c = certify_file(&sc, &label, &table2(), &sweep, &o).unwrap();
        assert_eq!(c.runs.len(), 2);
        // Shard 0 holds samples 0 and 2 (both fixed), shard 1 samples 1 and 3.
        assert_eq!(c.guarantee.random_draws, i);
        let f = dir.join(format!("shard{i}.json"));
        certify::write_atomic(&f, &c).unwrap();
        files.push(f);
    }
    let merged = certify::merge(&files).unwrap();
    assert_eq!(
        merged.runs, whole.runs,
        "merged shards equal the single run"
    );
    assert_eq!(merged.measured, whole.measured);
    assert_eq!(merged.guarantee, whole.guarantee);
    assert_eq!(
        (merged.guarantee.samples, merged.guarantee.random_draws),
        (4, 1),
        "the shards' draws add up; the fixed samples count once"
    );
    assert_eq!((merged.ok, &merged.failures), (whole.ok, &whole.failures));
    // Atomic write: no temporary file left behind.
    let leftovers = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .count();
    assert_eq!(leftovers, 0);
    // An incomplete set of shards is refused.
    let e = certify::merge(&files[..1]).unwrap_err().to_string();
    assert!(e.contains("2 of the sweep's 4 samples"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_premise_below_the_runs_fails_as_the_premise_not_as_a_bound() {
    // The shipped 3 s gains with a premise far below the runs' (their window starts at
    // about 2.2 s, inside the 4 s runs): the certificate says the premise failed
    // (assumptions_hold = false), besides whatever else fails.
    let (sc, label) = quick_scenario();
    let tiny = CheckOptions {
        t_rate_max: Some(vec![1e-3]),
        t_jump: Some(vec![1e-6]),
        ..CheckOptions::default()
    };
    let gains = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("gains/synthesized_3s.toml");
    let c = certify_file(&sc, &label, &gains, &quick(), &tiny).unwrap();
    assert!(!c.assumptions_hold && !c.assumptions.hold);
    // The options are recorded, so shards merge into the same verdict (a merge with the
    // gain file's premise would pass the premise).
    assert_eq!(c.check_options, tiny);
    let dir = tmp("premise-shards");
    let files: Vec<PathBuf> = (0..2)
        .map(|i| {
            let sweep = SweepOptions {
                shard: (i, 2),
                ..quick()
            };
            let s = certify_file(&sc, &label, &gains, &sweep, &tiny).unwrap();
            let f = dir.join(format!("shard{i}.json"));
            certify::write_atomic(&f, &s).unwrap();
            f
        })
        .collect();
    let merged = certify::merge(&files).unwrap();
    assert_eq!(
        (merged.ok, &merged.failures, &merged.assumptions),
        (c.ok, &c.failures, &c.assumptions)
    );
    let _ = std::fs::remove_dir_all(&dir);
    assert!(c.assumptions.worst_ratio > 1.0 && c.assumptions.worst_run.is_some());
    assert!(
        c.failures.iter().any(|f| f.starts_with("premise failed")),
        "{:?}",
        c.failures
    );
    // Table 2's window starts after the 4 s runs end: that is a failure of its own.
    let c = certify_file(&sc, &label, &table2(), &quick(), &tiny).unwrap();
    assert!(
        c.failures.iter().any(|f| f.contains("end before")),
        "{:?}",
        c.failures
    );
}

#[test]
fn gains_under_gained_for_the_disturbance_fail_their_premise() {
    // The shipped 3 s gains were synthesised for the default disturbance (their gain file's
    // [premise]). Facing a disturbance 5 times as strong, the lumped disturbance changes
    // faster than the premise on the window: the certificate reports the premise failing
    // (assumptions_hold = false, with the worst run) and counts those runs as violations,
    // while no measured time exceeds its bound.
    let (mut sc, label) = scenario_3s();
    sc.disturbance.scale = 5.0;
    let gains = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("gains/synthesized_3s.toml");
    let sweep = SweepOptions {
        samples: 4,
        ..SweepOptions::default()
    };
    let c = certify_file(&sc, &label, &gains, &sweep, &CheckOptions::default()).unwrap();
    assert!(!c.ok && !c.assumptions_hold);
    assert!(
        c.assumptions.worst_ratio > 1.0,
        "{}",
        c.assumptions.worst_ratio
    );
    let worst = c.assumptions.worst_run.expect("the worst run is named");
    // The worst run is listed among the violating draws, or among the fixed samples (which
    // the bound does not count).
    let g = &c.guarantee;
    assert!(
        g.violating_samples.contains(&worst) || g.deterministic_violations.contains(&worst),
        "{g:?}"
    );
    assert_eq!(
        g.violations,
        g.violating_samples.len(),
        "fewer than 20 violations are all listed"
    );
    assert!(
        c.failures.iter().any(|f| f.starts_with("premise failed")),
        "{:?}",
        c.failures
    );
    // The same gains under the disturbance they were synthesised for: the premise holds.
    let (sc, label) = scenario_3s();
    let c = certify_file(&sc, &label, &gains, &sweep, &CheckOptions::default()).unwrap();
    assert!(c.assumptions_hold, "{:?}", c.failures);
    assert!(c.assumptions.worst_ratio < 1.0);
}

#[test]
fn guarantee_counts_violating_runs_with_the_clopper_pearson_bound() {
    let (sc, label) = scenario_3s();
    let gains = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("gains/synthesized_3s.toml");
    let o = CheckOptions::default();
    // Zero violations in n random draws: the bound is 1 − β^{1/n}; of 6 runs, samples 0–2
    // are fixed and not counted, so n = 3.
    let sweep = SweepOptions {
        samples: 6,
        confidence: 0.9,
        ..SweepOptions::default()
    };
    let c = certify_file(&sc, &label, &gains, &sweep, &o).unwrap();
    assert!(c.ok, "{:?}", c.failures);
    // The gains command far more than the URDF's 500 N·m at the start of the corner
    // runs: the plant saturates and the chain is applied after the saturation.
    assert!(c.saturation.saturated_runs > 0, "{:?}", c.saturation);
    assert_eq!(
        (c.kind, c.proof),
        (certify::Kind::Certificate, certify::Proof::AfterSaturation)
    );
    let g = &c.guarantee;
    assert_eq!(
        (g.samples, g.random_draws, g.violations, g.confidence),
        (6, 3, 0, 0.9)
    );
    assert!((g.violation_probability_bound - (1.0 - 0.1f64.powf(1.0 / 3.0))).abs() < 1e-12);
    // Table 2 on 4 s runs: a run violates when |e| > 1e-3 after the 3 s budget or its
    // steady mean |e| exceeds 1e-3 (its bounds, about 38 s, are beyond the runs). The
    // violating samples are exactly those, and the bound is the one for k of n.
    // Unlimited actuators: the initial set is the joints' whole range, whose far corners
    // Table 2 does not settle from in time.
    let (mut quick_sc, quick_label) = quick_scenario();
    quick_sc.requirement.torque_limit = Some(fxt_verify::scenario::TorqueLimitSpec::Urdf(
        fxt_verify::scenario::UrdfKeyword::None,
    ));
    let c = certify_file(&quick_sc, &quick_label, &table2(), &quick(), &o).unwrap();
    let expected: Vec<usize> = c
        .runs
        .iter()
        .filter(|r| {
            let p = r.probe.as_ref().unwrap();
            p.settling_time.iter().any(|t| *t > 3.0)
                || p.steady_mean_abs_error
                    .as_ref()
                    .unwrap()
                    .iter()
                    .any(|e| *e > 1e-3)
        })
        .map(|r| r.sample.index)
        .collect();
    let g = &c.guarantee;
    assert!(!expected.is_empty() && expected.len() < 4, "{expected:?}");
    // Violating fixed samples are reported apart; the bound counts the one random draw.
    let (fixed, drawn): (Vec<usize>, Vec<usize>) = expected
        .iter()
        .partition(|&&k| k < certify::DETERMINISTIC_SAMPLES);
    assert_eq!(g.violating_samples, drawn);
    assert_eq!(g.deterministic_violations, fixed);
    assert_eq!(
        (g.samples, g.random_draws, g.violations),
        (4, 1, drawn.len())
    );
    assert_eq!(
        g.violation_probability_bound,
        certify::clopper_pearson_upper(drawn.len(), 1, 0.95)
    );
    // --epsilon without enough samples is refused, with the count it needs.
    let e = certify_file(
        &sc,
        &label,
        &gains,
        &SweepOptions {
            samples: 10,
            epsilon: Some(0.05),
            ..SweepOptions::default()
        },
        &o,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("zero violations need 59 random draws, 62 samples"),
        "{e}"
    );
}

#[test]
fn bad_options_are_errors() {
    let (sc, label) = quick_scenario();
    let o = CheckOptions::default();
    let bad_shard = SweepOptions {
        shard: (2, 2),
        ..quick()
    };
    let e = certify_file(&sc, &label, &table2(), &bad_shard, &o)
        .unwrap_err()
        .to_string();
    assert!(e.contains("shard"), "{e}");
    let none = SweepOptions {
        samples: 0,
        ..quick()
    };
    assert!(certify_file(&sc, &label, &table2(), &none, &o).is_err());
    // The baseline laws are refused, even when a simulation-only report is allowed.
    for law in [
        fxt_verify::scenario::LawKind::Ftc,
        fxt_verify::scenario::LawKind::Fxtntsmc,
    ] {
        let mut other = sc.clone();
        other.controller.law = law;
        let allowed = SweepOptions {
            allow_simulation_only: true,
            ..quick()
        };
        let e = certify_file(&other, &label, &table2(), &allowed, &o)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("controller.law") && e.contains("baselines"),
            "{e}"
        );
    }
    let mut nope = sc.clone();
    nope.model = "nope".into();
    let e = certify_file(&nope, &label, &table2(), &quick(), &o)
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown model"), "{e}");
}

/// `verify certify` on the command line: `--epsilon` picks the sample count, `--json`
/// is the certificate alone on standard output (no progress bar in it), and bad
/// `--confidence`/`--epsilon` values and `--samples` with `--epsilon` are refused.
#[test]
fn cli_epsilon_chooses_the_sample_count_and_json_stays_clean() {
    use std::process::Command;
    let dir = tmp("cli");
    let out = dir.join("c.json");
    let gains = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("gains/synthesized_3s.toml");
    let verify = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_verify"))
            .arg("certify")
            .args(args)
            .output()
            .unwrap()
    };
    let run = verify(&[
        "--gains",
        gains.to_str().unwrap(),
        "--epsilon",
        "0.5",
        "--confidence",
        "0.9",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let c: serde_json::Value = serde_json::from_slice(&run.stdout).expect("stdout is JSON");
    // ⌈ln 0.1 / ln 0.5⌉ = 4 random draws without a violation certify 0.5 at 90 %; with the
    // 3 fixed samples the sweep runs 7.
    assert_eq!(c["kind"], "certificate");
    assert_eq!(c["guarantee"]["samples"], 7);
    assert_eq!(c["guarantee"]["random_draws"], 4);
    assert_eq!(c["guarantee"]["violations"], 0);
    assert_eq!(c["guarantee"]["epsilon"], 0.5);
    assert!(
        c["guarantee"]["violation_probability_bound"]
            .as_f64()
            .unwrap()
            <= 0.5
    );
    assert_eq!(c["runs"].as_array().unwrap().len(), 7);
    for (args, needle) in [
        (&["--confidence", "1.5"][..], "--confidence 1.5"),
        (&["--epsilon", "-0.1"][..], "--epsilon -0.1"),
        (
            &["--samples", "8", "--epsilon", "0.1"][..],
            "--samples and --epsilon: give one",
        ),
    ] {
        let run = verify(args);
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(
            !run.status.success() && err.contains(needle),
            "{args:?}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The settled-phase step is validated, not trusted: a step of 50 ms (500 × dt), far
/// beyond RK4's stability on this loop, is rolled back to finer steps whenever a
/// coordinate leaves its regions or a measurement crosses the premise, so the runs neither
/// stop nor change their measured times (which fall in the fine-step transient). Without
/// the guard, runs at 50 ms chatter beyond the premise and violate at the coarse step: the
/// shards, which have no integrator check, show that none does. A run that kept no coarse
/// step is the fine-step run bit for bit, and so is every run the integrator check re-ran.
#[test]
fn a_far_too_coarse_settled_step_is_rolled_back() {
    let (sc, label) = scenario_3s();
    let gains = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("gains/synthesized_3s.toml");
    let o = CheckOptions::default();
    let with = |settled_dt, shard| SweepOptions {
        samples: 4,
        settled_dt,
        shard,
        ..SweepOptions::default()
    };
    let fine = certify_file(&sc, &label, &gains, &with(None, (0, 1)), &o).unwrap();
    let coarse = certify_file(&sc, &label, &gains, &with(Some(0.05), (0, 1)), &o).unwrap();
    assert!(fine.ok, "{:?}", fine.failures);
    assert_eq!(
        (coarse.ok, coarse.failed_runs),
        (true, 0),
        "{:?}",
        coarse.failures
    );
    assert_eq!(coarse.measured.observer, fine.measured.observer);
    assert_eq!(coarse.measured.reaching, fine.measured.reaching);
    assert_eq!(coarse.measured.settling, fine.measured.settling);
    let ic = coarse.integrator_check.as_ref().unwrap();
    assert_eq!((ic.dt, ic.settled_dt), (1e-4, Some(0.05)));
    assert!(ic.verdict_changed.is_empty(), "{ic:?}");
    for k in ic.rechecked.iter().chain(&ic.fine_in_sweep) {
        assert_eq!(coarse.runs[*k], fine.runs[*k]);
    }
    let mut kept_coarse = 0;
    for shard in [(0, 2), (1, 2)] {
        let part = certify_file(&sc, &label, &gains, &with(Some(0.05), shard), &o).unwrap();
        assert!(part.integrator_check.is_none());
        assert_eq!(part.failed_runs, 0, "shard {shard:?}: {:?}", part.failures);
        for r in &part.runs {
            let k = r.sample.index;
            match r.coarse_from {
                None => assert_eq!(*r, fine.runs[k], "run {k} kept no coarse step"),
                Some(t) => {
                    assert!(t > 0.0, "run {k}: coarse from {t}");
                    kept_coarse += 1;
                }
            }
        }
    }
    // The guard did not simply send every run back to dt.
    assert!(kept_coarse > 0);
    // Without a settled step there is nothing to recheck.
    let fine_check = fine.integrator_check.unwrap();
    assert!(fine_check.rechecked.is_empty() && fine_check.fine_in_sweep.is_empty());
}

/// Results go to regular files by rename, and into anything else by writing: a rename
/// onto `/dev/null` (run as root) would replace the null device with a file of JSON,
/// which every later reader of `/dev/null` receives.
#[cfg(unix)]
#[test]
fn writing_results_to_dev_null_keeps_the_device() {
    use std::os::unix::fs::FileTypeExt;
    let value = serde_json::json!({ "ok": true });
    let file = tmp("write-atomic").join("certificate.json");
    std::fs::write(&file, "old").unwrap();
    certify::write_atomic(&file, &value).unwrap();
    let back: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(back, value);
    let _ = std::fs::remove_file(&file);
    let null = std::path::Path::new("/dev/null");
    let is_device = || std::fs::metadata(null).is_ok_and(|m| m.file_type().is_char_device());
    if !is_device() {
        eprintln!("skipped: /dev/null is not a character device on this machine");
        return;
    }
    certify::write_atomic(null, &value).unwrap();
    assert!(is_device(), "/dev/null was replaced");
}

/// Set-ups outside the paper's proof: without `allow_simulation_only` each is refused with
/// the reason; with it, the as-printed surface and the observer-less loop give a report of
/// kind `simulation_only` with the measurements, no bound claims, `proof = none` and
/// `ok = false`, and their shards merge into the same report.
#[test]
fn set_ups_outside_the_proof_are_refused_or_simulation_only() {
    use fxt_verify::scenario::{ObserverKind, SurfaceKind};
    let (sc, label) = quick_scenario();
    let o = CheckOptions::default();
    let one = SweepOptions {
        samples: 1,
        ..quick()
    };
    let mut cases = Vec::new();
    let mut printed = sc.clone();
    printed.controller.observer_surface = SurfaceKind::AsPrinted;
    cases.push((printed, "as-printed"));
    for (observer, name) in [
        (ObserverKind::FasmdobFixedGain, "fasmdob-fixed-gain"),
        (ObserverKind::Ftdob, "ftdob"),
        (ObserverKind::None, "\"none\""),
    ] {
        let mut s = sc.clone();
        s.controller.observer = observer;
        cases.push((s, name));
    }
    for (s, name) in &cases {
        let e = certify_file(s, &label, &table2(), &one, &o).unwrap_err();
        assert!(
            matches!(e, certify::CertifyError::OutsideProof { .. }),
            "{name}: {e}"
        );
        let msg = e.to_string();
        assert!(
            msg.contains(name) && msg.contains("--allow-simulation-only"),
            "{msg}"
        );
    }
    let allowed = SweepOptions {
        allow_simulation_only: true,
        ..one.clone()
    };
    // Shards of a simulation-only sweep merge into the same report.
    let dir = tmp("sim-only-shards");
    let two = SweepOptions {
        samples: 2,
        ..allowed.clone()
    };
    let whole = certify_file(&cases[0].0, &label, &table2(), &two, &o).unwrap();
    let files: Vec<PathBuf> = (0..2)
        .map(|i| {
            let sweep = SweepOptions {
                shard: (i, 2),
                ..two.clone()
            };
            let c = certify_file(&cases[0].0, &label, &table2(), &sweep, &o).unwrap();
            let f = dir.join(format!("shard{i}.json"));
            certify::write_atomic(&f, &c).unwrap();
            f
        })
        .collect();
    let merged = certify::merge(&files).unwrap();
    assert_eq!(
        (merged.kind, merged.proof, merged.ok, &merged.failures),
        (whole.kind, whole.proof, whole.ok, &whole.failures)
    );
    assert_eq!(merged.guarantee, whole.guarantee);
    let _ = std::fs::remove_dir_all(&dir);
    for (s, name) in [&cases[0], &cases[3]] {
        let c = certify_file(s, &label, &table2(), &allowed, &o).unwrap();
        assert_eq!(c.kind, certify::Kind::SimulationOnly, "{name}");
        assert_eq!(c.proof, certify::Proof::None);
        assert!(!c.ok, "a simulation-only report never passes");
        assert!(c.proof_reason.contains(name), "{}", c.proof_reason);
        assert!(
            c.failures[0].starts_with("simulation only"),
            "{:?}",
            c.failures
        );
        assert!(c.chain.is_none() && c.phase_bounds.is_none() && c.bound_to_measured.is_none());
        assert!(c.bounds.is_null() && c.within_bounds.is_null());
        assert!(
            !c.failures[1..]
                .iter()
                .any(|f| f.contains("bound") || f.contains("premise")),
            "no bound or premise claim: {:?}",
            c.failures
        );
        // The measurements are reported.
        assert_eq!(c.runs.len(), 1);
        assert!(c.measured.max_abs_torque.iter().all(|t| *t > 0.0));
        let text = fxt_verify::render::certificate(&c);
        assert!(text.starts_with("simulation-only report"), "{text}");
        assert!(
            !text.contains("PASS") && !text.contains("premise on") && !text.contains("bound (s)"),
            "{text}"
        );
    }
}

/// A sampled loop with the estimated q̈ is a certificate (sampling and the estimate are
/// listed as not covered by the proof, measured only); a commanded torque above the
/// requirement's limit selects the `after_saturation` proof.
#[test]
fn a_sampled_loop_is_a_certificate_with_what_the_proof_does_not_cover() {
    let sets = [
        "duration=4.0",
        "simulation.dt=5e-4",
        "simulation.mode=\"sampled\"",
        "simulation.rate_hz=1000.0",
        "controller.acceleration=\"estimated\"",
        "requirement.budget=3.0",
        "requirement.accuracy=1e-3",
        "requirement.torque_limit=1.0",
    ]
    .map(String::from);
    let (sc, label) = paper_scenario(&sets);
    let one = SweepOptions {
        samples: 1,
        ..quick()
    };
    let c = certify_file(&sc, &label, &table2(), &one, &CheckOptions::default()).unwrap();
    assert_eq!(c.kind, certify::Kind::Certificate);
    assert_eq!(c.not_covered.len(), 2, "{:?}", c.not_covered);
    assert!(c.not_covered[0].contains("1000 Hz"), "{:?}", c.not_covered);
    assert!(c.not_covered[1].starts_with("q̈ estimate"));
    assert_eq!(
        c.proof,
        certify::Proof::AfterSaturation,
        "{}",
        c.proof_reason
    );
    assert!(c.chain.is_some() && c.phase_bounds.is_some());
    let text = fxt_verify::render::certificate(&c);
    assert!(text.contains("not covered by the proof") && text.contains("after_saturation"));
}

/// The certificate hashes the bytes that were parsed and run: a gain file rewritten on
/// disk after it was loaded does not change the certificate's `gains_sha256`.
#[test]
fn the_hash_is_of_the_bytes_loaded_not_of_the_file_later() {
    use fxt_generated::paper_robot::Generated;
    let dir = tmp("hash");
    let f = dir.join("g.toml");
    let original = std::fs::read(table2()).unwrap();
    std::fs::write(&f, &original).unwrap();
    let loaded = fxt_verify::gains_file::load_source::<3>(
        &fxt_verify::source::Source::File(f.clone()),
        "paper_robot",
    )
    .unwrap();
    let synth =
        std::fs::read(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("gains/synthesized_3s.toml"))
            .unwrap();
    std::fs::write(&f, &synth).unwrap();
    let (sc, label) = quick_scenario();
    let one = SweepOptions {
        samples: 1,
        ..quick()
    };
    let c = certify::certify_model::<Generated, 3>(
        &sc,
        &label,
        &loaded,
        &one,
        &CheckOptions::default(),
        &certify::Silent,
    )
    .unwrap();
    assert_eq!(c.gains_sha256, fxt_verify::source::sha256_hex(&original));
    assert_ne!(c.gains_sha256, certify::sha256_file(&f).unwrap());
    // What ran is the loaded Table 2 (its B1 violates the paper's bound), not the new file.
    assert!(c.violated_constraints.iter().any(|v| v.contains("B1")));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `verify certify --set controller.observer_surface=as-printed` is refused (exit 2 with the
/// reason); with `--allow-simulation-only` it writes a `simulation_only` report and exits 1,
/// not as a pass.
#[test]
fn cli_refuses_the_as_printed_surface_unless_simulation_only_is_allowed() {
    use std::process::Command;
    let dir = tmp("cli-sim-only");
    let out = dir.join("c.json");
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_verify"))
            .args([
                "certify",
                "--samples",
                "1",
                "--horizon",
                "scenario",
                "--json",
            ])
            .args(["--set", "duration=2.0", "--set", "simulation.dt=5e-4"])
            .args(["--set", "controller.observer_surface=\"as-printed\""])
            .arg("--out")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    let refused = run(&[]);
    let err = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(2), "{err}");
    assert!(
        err.contains("as-printed") && err.contains("--allow-simulation-only"),
        "{err}"
    );
    assert!(!out.exists(), "nothing is written for a refused set-up");
    let report = run(&["--allow-simulation-only"]);
    assert_eq!(
        report.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&report.stderr)
    );
    let c: serde_json::Value = serde_json::from_slice(&report.stdout).expect("stdout is JSON");
    assert_eq!(c["kind"], "simulation_only");
    assert_eq!(c["proof"], "none");
    assert_eq!(c["ok"], false);
    assert!(c["chain"].is_null() && c["bounds"].is_null());
    assert_eq!(c["guarantee"]["random_draws"], 0);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The flown loop's plant under a held torque is a smooth ODE between control samples, so
/// the adaptive DOPRI5 hold (`simulation.integrator = "dopri5"`, its step carried over
/// between samples) may take steps of a whole sample where RK4 takes ten of 1e-4 s. This
/// checks that on 8 runs of the flown-loop gains (1 kHz, encoder, q̈ estimate, 500 N·m) the
/// two certificates agree: the same verdict, failures and violations, the same settling,
/// observer and reaching instants (on the 1 ms grid), and the margins that the premise and
/// the accuracy are judged by within 1e-6 relative (docs/benchmarks.md gives 256 runs).
/// DOPRI5 is the sampled loop's default, and its certificate re-runs the runs nearest the
/// limits with RK4 at 1e-4 s.
#[test]
fn the_dopri5_hold_certifies_the_flown_loop_as_rk4_at_1e_4_does() {
    let gains =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/gains/paper_robot_flown.toml");
    let run = |integrator: &str| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_verify"))
            .args([
                "certify",
                "--model",
                "paper_robot",
                "--samples",
                "8",
                "--json",
            ])
            .arg("--gains")
            .arg(&gains)
            .args(match integrator {
                "default" => vec![],
                named => vec![
                    "--set".to_string(),
                    format!("simulation.integrator={named}"),
                ],
            })
            .output()
            .unwrap();
        serde_json::from_slice(&out.stdout)
            .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)))
    };
    let (rk4, dopri5) = (run("rk4"), run("dopri5"));
    assert_eq!(
        rk4["integrator_check"]["dt"], 1e-4,
        "the reference is RK4 at 1e-4 s"
    );
    let check = &dopri5["integrator_check"];
    assert_eq!(check["sweep_integrator"], "dopri5");
    assert_eq!(
        check["dt"], 1e-4,
        "DOPRI5's runs are re-run with RK4 at 1e-4 s"
    );
    assert!(!check["rechecked"].as_array().unwrap().is_empty());
    assert_eq!(check["verdict_changed"].as_array().map(Vec::len), Some(0));
    let default = run("default");
    assert_eq!(default["integrator_check"]["sweep_integrator"], "dopri5");
    assert_eq!(
        default["runs"], dopri5["runs"],
        "DOPRI5 is the sampled loop's default"
    );
    for key in ["ok", "proof", "failures"] {
        assert_eq!(rk4[key], dopri5[key], "{key}");
    }
    assert_eq!(
        rk4["guarantee"]["violations"],
        dopri5["guarantee"]["violations"]
    );
    let runs = |c: &serde_json::Value| c["runs"].as_array().unwrap().clone();
    let (a, b) = (runs(&rk4), runs(&dopri5));
    assert_eq!(a.len(), 8);
    let values = |r: &serde_json::Value, k: &str| -> Vec<f64> {
        r["probe"][k]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    for (x, y) in a.iter().zip(&b) {
        for k in ["settling_time", "observer_time", "reaching_time"] {
            assert_eq!(
                values(x, k),
                values(y, k),
                "{k} of sample {}",
                x["sample"]["index"]
            );
        }
        for k in [
            "sup_t_rate",
            "t_jump",
            "steady_mean_abs_error",
            "steady_max_abs_error",
        ] {
            for (u, v) in values(x, k).iter().zip(values(y, k)) {
                assert!((u - v).abs() <= 1e-6 * u.abs(), "{k}: {u} vs {v}");
            }
        }
    }
}
