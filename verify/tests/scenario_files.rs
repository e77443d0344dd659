//! Scenario files: every shipped file parses, round-trips through TOML, and is the one
//! `verify reproduce` embeds; bad files give errors naming the file, the field and the value.

use fxt_verify::reproduce;
use fxt_verify::scenario::{self, RunError, Scenario, ScenarioError};
use std::path::Path;

fn scenarios_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios"))
}

#[test]
fn shipped_scenarios_parse_and_round_trip() {
    let mut n = 0;
    for entry in std::fs::read_dir(scenarios_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let sc = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let text = sc.to_toml();
        let back =
            Scenario::from_toml_str(&text, "round-trip").unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(sc, back, "{}", path.display());
        n += 1;
    }
    assert!(n >= 10, "only {n} scenario files");
    // The embedded copies are the files.
    for (id, text) in reproduce::RUNS {
        let file = scenarios_dir().join(format!("{id}.toml"));
        assert_eq!(std::fs::read_to_string(&file).unwrap(), *text, "{id}");
    }
}

#[test]
fn defaults_are_the_paper_setup() {
    let sc = Scenario::from_toml_str("", "empty").unwrap();
    assert_eq!(sc.model, "paper_robot");
    assert_eq!(sc.duration, 30.0);
    assert_eq!(sc.uncertainty.nominal_factor, 0.8);
    assert_eq!(sc.simulation.dt, 1e-4);
    // The paper robot's default signals are (44) and (45), the control crate's functions,
    // on both readings of Table 1's base geometry.
    assert_paper_signals::<fxt_generated::paper_robot::Generated>();
    assert_paper_signals::<fxt_generated::paper_robot_l0::Generated>();
}

/// Model `G`'s default reference and disturbance are the paper's (44) and (45).
fn assert_paper_signals<G: fxt_control::GeneratedModel<3>>() {
    let r = scenario::signals::model_reference::<G, 3>();
    let d = scenario::signals::model_disturbance::<G, 3>(&r);
    for &t in &[0.0, 0.3, 7.0, 29.9] {
        let (a, b) = (r.reference(t), fxt_control::paper::reference(t));
        for i in 0..3 {
            assert!((a.q[i] - b.q[i]).abs() < 1e-15, "{}", G::NAME);
            assert!((a.qd[i] - b.qd[i]).abs() < 1e-15);
            assert!((a.qdd[i] - b.qdd[i]).abs() < 1e-15);
            assert!((d.value(t)[i] - fxt_control::paper::external_disturbance(t)[i]).abs() < 1e-14);
        }
    }
}

fn invalid(text: &str) -> ScenarioError {
    Scenario::from_toml_str(text, "bad.toml").unwrap_err()
}

#[test]
fn bad_scenarios_name_the_field_and_value() {
    // Unknown key: the parser names it.
    let e = invalid("[simulation]\ndtt = 1e-4\n").to_string();
    assert!(e.starts_with("bad.toml:") && e.contains("dtt"), "{e}");
    let e = invalid("durration = 3\n").to_string();
    assert!(e.contains("durration"), "{e}");
    // Bad enum value.
    let e = invalid("[controller]\nlaw = \"pid\"\n").to_string();
    assert!(e.contains("pid") && e.contains("nftsmc"), "{e}");
    // Bad value.
    let e = invalid("[simulation]\ndt = -1e-4\n");
    assert_eq!(e.field(), Some("simulation.dt"));
    assert!(e.to_string().contains("-0.0001"), "{e}");
    let e = invalid("[simulation]\nmode = \"sampled\"\nrate_hz = 1000\ndt = 3e-4\n");
    assert_eq!(e.field(), Some("simulation.dt"), "{e}");
    let e = invalid("[controller]\nacceleration = \"estimated\"\n");
    assert_eq!(e.field(), Some("controller.acceleration"), "{e}");
    let e = invalid("[initial]\nq = [0, 0, 0]\ne = [0.1, 0, 0]\n");
    assert_eq!(e.field(), Some("initial.e"), "{e}");
    let e = invalid("model = \"nope\"\n");
    assert_eq!(e.field(), Some("model"), "{e}");
    let e = invalid("[gains.surface]\nbig_b1 = \"x\"\n").to_string();
    assert!(e.contains("big_b1") || e.contains("number"), "{e}");
    let e = invalid("[reference]\nkind = \"paper\"\nomega = 2.0\n");
    assert_eq!(e.field(), Some("reference.omega"), "{e}");
}

fn run_err(text: &str) -> RunError {
    let sc = Scenario::from_toml_str(text, "bad.toml").unwrap();
    scenario::run(&sc, "bad.toml", false).unwrap_err()
}

#[test]
fn model_size_errors_name_the_field() {
    let e = run_err("duration = 0.01\n[initial]\ne = [0.1, 0.2]\n");
    match &e {
        RunError::Scenario(s) => assert_eq!(s.field(), Some("initial.e"), "{e}"),
        _ => panic!("{e}"),
    }
    assert!(e.to_string().contains("3 coordinates"), "{e}");
    let e = run_err("duration = 0.01\n[uncertainty.plant_params]\nlink9_mass = 1.0\n");
    assert!(
        e.to_string()
            .contains("uncertainty.plant_params.link9_mass"),
        "{e}"
    );
    assert!(
        e.to_string().contains("link1_mass"),
        "lists the known names: {e}"
    );
    let e = run_err("duration = 0.01\n[gains.reaching]\nk4 = [1, 2]\n");
    assert!(e.to_string().contains("gains.reaching.k4"), "{e}");
    // A gain that makes the law undefined (fatal): the threshold of (14) must be > 0.
    let e = run_err("duration = 0.01\n[gains.surface]\nomega_e = 0.0\n");
    assert!(e.to_string().contains("omega_e"), "{e}");
}

#[test]
fn set_overrides_are_checked_like_file_contents() {
    let sc = Scenario::from_toml_with(
        "duration = 5\n",
        "f.toml",
        &[
            "simulation.dt=5e-5".into(),
            "controller.observer=none".into(),
            "initial.q=[0.1, 0, 0]".into(),
        ],
    )
    .unwrap();
    assert_eq!(sc.simulation.dt, 5e-5);
    assert_eq!(sc.controller.observer, scenario::ObserverKind::None);
    let e = Scenario::from_toml_with("", "f.toml", &["simulation.dt=-1".into()]).unwrap_err();
    assert_eq!(e.field(), Some("simulation.dt"));
    let e = Scenario::from_toml_with("", "f.toml", &["simulation.nope=1".into()]).unwrap_err();
    assert!(e.to_string().contains("nope"), "{e}");
    let e = Scenario::from_toml_with("", "f.toml", &["novalue".into()]).unwrap_err();
    assert!(e.to_string().contains("key.path=value"), "{e}");
}

#[test]
fn scenario_runs_every_law_and_observer_briefly() {
    for law in ["nftsmc", "ftc", "fxtntsmc"] {
        for obs in ["fasmdob", "fasmdob-fixed-gain", "ftdob", "none"] {
            let text = format!(
                "duration = 0.05\n[controller]\nlaw = \"{law}\"\nobserver = \"{obs}\"\n[initial]\ne = [-0.3, 0.3, 0.3]\n"
            );
            let sc = Scenario::from_toml_str(&text, "t.toml").unwrap();
            let run =
                scenario::run(&sc, "t.toml", true).unwrap_or_else(|e| panic!("{law}/{obs}: {e}"));
            assert!(run.specialized);
            let ts = run.series.unwrap();
            assert_eq!(ts.t.len(), 51, "{law}/{obs}");
            assert_eq!(ts.signal("T_hat").is_some(), obs != "none");
            assert_eq!(ts.signal("chi_hat").is_some(), obs.starts_with("fasmdob"));
        }
    }
    // Non-default parameters use the parametric model; sampled + estimated runs.
    let sc = Scenario::from_toml_str(
        "duration = 0.05\n[uncertainty.plant_params]\nlink1_mass = 4.4\n[simulation]\nmode = \"sampled\"\n[controller]\nacceleration = \"estimated\"\n",
        "t.toml",
    )
    .unwrap();
    let run = scenario::run(&sc, "t.toml", false).unwrap();
    assert!(
        !run.specialized && run.stats.control_samples == 50,
        "{:?}",
        run.stats
    );
}

/// `gains.file` loads a gain file relative to the scenario file, `[gains.*]` tables
/// override its fields, and a bad gain file is an error that names `gains.file` and the
/// gain file's own field.
#[test]
fn gain_file_in_a_scenario() {
    use fxt_verify::gains_file;
    use fxt_verify::scenario::ResolvedGains;
    let gains_path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/gains/synthesized_3s.toml"
    ));
    let want = gains_file::load::<3>(gains_path, "paper_robot").unwrap();
    assert_ne!(
        want,
        scenario::default_gains::<3>(),
        "the file differs from Table 2"
    );

    let path = scenarios_dir().join("case1_synthesized.toml");
    let sc = Scenario::load(&path).unwrap();
    let stored = sc.gains.file.clone().unwrap();
    assert!(stored.is_absolute(), "{}", stored.display());
    assert_eq!(
        std::fs::canonicalize(&stored).unwrap(),
        std::fs::canonicalize(gains_path).unwrap()
    );
    let got = ResolvedGains::<3>::resolve(&sc, "case1_synthesized.toml").unwrap();
    assert_eq!(got.paper, want);

    // An override applies on top of the file.
    let sc = Scenario::load_with(&path, &["gains.surface.B1=0.05".into()]).unwrap();
    let got = ResolvedGains::<3>::resolve(&sc, "x").unwrap();
    assert_eq!(got.paper.surface.big_b1, [0.05; 3]);
    assert_eq!(got.paper.observer, want.observer);

    // Overrides use the gain file's keys: the struct field name is unknown.
    let sc = Scenario::load_with(&path, &["gains.surface.big_b1=0.05".into()]).unwrap();
    let e = ResolvedGains::<3>::resolve(&sc, "x")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("gains.surface.big_b1") && e.contains("B1, omega_e"),
        "{e}"
    );

    // A missing file and a malformed one.
    let dir = std::env::temp_dir().join(format!("fxt-scenario-gains-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sc_path = dir.join("s.toml");
    std::fs::write(&sc_path, "[gains]\nfile = \"nope.toml\"\n").unwrap();
    let sc = Scenario::load(&sc_path).unwrap();
    let e = ResolvedGains::<3>::resolve(&sc, "s.toml").unwrap_err();
    assert_eq!(e.field(), Some("gains.file"));
    let msg = e.to_string();
    assert!(
        msg.contains("s.toml: gains.file") && msg.contains("nope.toml"),
        "{msg}"
    );

    let text = std::fs::read_to_string(gains_path)
        .unwrap()
        .replace("zeta = 15.0", "zeta = \"fast\"");
    std::fs::write(dir.join("bad.toml"), text).unwrap();
    std::fs::write(&sc_path, "[gains]\nfile = \"bad.toml\"\n").unwrap();
    let sc = Scenario::load(&sc_path).unwrap();
    let msg = ResolvedGains::<3>::resolve(&sc, "s.toml")
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("bad.toml") && msg.contains("zeta") && msg.contains("fast"),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
