//! The mutation corpora of `verify`'s inputs: gain files, scenario files and the numeric
//! flags of the command line, each mutant run with a time limit ([`fxt_mutate::harness`]).
//! Every mutant must end in a typed error (exit status 2 from the binary, 1 for a
//! negative `check` verdict) or in results whose every number is finite: never a panic,
//! a hang, or `NaN`, `inf` or a `null` standing for one in any output.
//!
//! - **Gain files** (1200 mutants of `verify/gains/*.toml` and `tests/gains/*.toml`):
//!   through the library entry of `verify check` ([`CheckRequest::run`], premise bounds
//!   given so that no estimate runs); the 7-DOF file (its model is a test model) through
//!   [`gains_file::parse_file`], the constraints and the accuracy chain.
//! - **Scenario files** (1000 mutants of `verify/scenarios/*.toml`): through
//!   [`ScenarioRequest::resolve`] and a run of at most 0.05 s ([`scenario::run`]).
//! - **Flags** (1000 mutants of `verify dynamics`, `verify check` and `verify simulate
//!   --duration 0.01` command lines): every mutant runs the binary; its exit status and
//!   its output are checked.
//!
//! The mutants that once failed are listed in `tests/mutations/regressions.txt` and
//! replayed first.

use fxt_mutate::args::{mutate_args, ArgMutant};
use fxt_mutate::harness::{self, non_finite_token, run_binary, Outcome, Tally};
use fxt_mutate::{mutate, Format, Mutant};
use fxt_verify::check::{self, CheckError, CheckOptions, CheckRequest, PremiseBounds};
use fxt_verify::request::{RequestError, ScenarioRequest};
use fxt_verify::scenario::{self, RunError};
use fxt_verify::source::Source;
use fxt_verify::{assumptions, bounds, gains_file};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const GAIN_MUTANTS: u64 = 1200;
const SCENARIO_MUTANTS: u64 = 1000;
const FLAG_MUTANTS: u64 = 1000;
/// Time limit of one case (debug build, a shared machine).
const TIME_LIMIT: Duration = Duration::from_secs(20);
/// Longest simulated time of a scenario mutant (s).
const SCENARIO_DURATION: f64 = 0.05;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

/// The first `NaN`/`inf` in the `{:?}` of a value, outside its strings.
fn non_finite_in_debug(debug: &str) -> Option<String> {
    non_finite_token(&strip_strings(debug))
}

/// `debug` without its quoted strings.
fn strip_strings(debug: &str) -> String {
    let mut plain = String::with_capacity(debug.len());
    let (mut in_str, mut escaped) = (false, false);
    for c in debug.chars() {
        match (in_str, escaped, c) {
            (true, false, '\\') => escaped = true,
            (true, false, '"') => in_str = false,
            (true, ..) => escaped = false,
            (false, _, '"') => in_str = true,
            (false, ..) => plain.push(c),
        }
    }
    plain
}

fn finished(tally: &Tally, what: &str) {
    eprint!("{}", tally.report(what));
    assert!(
        tally.failures.is_empty(),
        "failed mutants (add them to tests/mutations/regressions.txt once fixed):\n{}",
        tally.failures.join("\n")
    );
}

// ---------------------------------------------------------------------------------------
// Gain files
// ---------------------------------------------------------------------------------------

/// The vendored gain files (the first two are the paper robot's).
const GAIN_FILES: &[(&str, &str)] = &[
    ("paper_table2", "verify/gains/paper_table2.toml"),
    ("synthesized_3s", "verify/gains/synthesized_3s.toml"),
    (
        "floating_7dof_snapped",
        "tests/gains/floating_7dof_snapped.toml",
    ),
];

/// The file of gain mutant `seed`: one in ten is Table 2's, whose check is the slowest
/// (its `B1` breaks a condition, and the search for the sliding equilibria runs).
fn gain_file_of(seed: u64) -> (&'static str, &'static str) {
    GAIN_FILES[match seed % 10 {
        0 => 0,
        1..=5 => 1,
        _ => 2,
    }]
}

fn check_stage(e: &CheckError) -> String {
    match e {
        CheckError::GainFile(g) => format!("gain file ({})", gain_kind(g)),
        CheckError::Scenario(_) => "scenario (gains)".into(),
        CheckError::Option(_) => "option".into(),
        CheckError::UnknownModel(_) => "model".into(),
    }
}

fn gain_kind(e: &gains_file::GainFileError) -> &'static str {
    use gains_file::GainFileError as G;
    match e {
        G::Read { .. } => "read",
        G::Syntax { .. } => "syntax",
        G::UnknownSection { .. } | G::UnknownField { .. } => "unknown key",
        G::MissingSection { .. } | G::MissingField { .. } => "missing key",
        G::WrongType { .. } | G::WrongLength { .. } => "type or length",
        G::Negative { .. } | G::NonFinite { .. } | G::OutOfRange { .. } => "value",
    }
}

/// `verify check` on the paper robot's default scenario, through its library entry.
fn check_3dof(text: String) -> Outcome {
    let premise = PremiseBounds {
        t_max: Some(vec![1.0, 4.7, 24.0]),
        t_rate_max: Some(vec![0.7]),
        t_jump: Some(vec![0.01]),
    };
    let request = CheckRequest {
        scenario: ScenarioRequest {
            model: Some("paper_robot".into()),
            ..ScenarioRequest::default()
        },
        gains: Source::Text {
            label: "mutant.toml".into(),
            text,
        },
        options: CheckOptions::new(None, None, None, premise).unwrap(),
    };
    match request.run() {
        Ok(r) => {
            let verdict_finite = chain_finite(&r.chain);
            check_outcome(
                &format!("{r:?}"),
                serde_json::to_value(&r).ok(),
                r.ok,
                verdict_finite,
            )
        }
        Err(e) => Outcome::Refused(check_stage(&e)),
    }
}

/// The numbers a verdict rests on: each coordinate's settling bound and region.
fn chain_finite(c: &bounds::Chain) -> bool {
    c.coordinates
        .iter()
        .all(|c| c.settling_bound.is_finite() && c.sliding_region.is_finite())
}

/// A check report. All finite: [`Outcome::Finite`]. A bound that does not exist (`NaN`:
/// gains outside the paper's conditions) or is infinite (a bound form of a vanishing
/// gain) must be written as a word in the JSON ([`fxt_verify::json`]), never as `null`:
/// the JSON's only nulls are optional values a mutant may leave absent. A passing check
/// (`ok`) must rest on finite numbers (`verdict_finite`).
fn check_outcome(
    debug: &str,
    json: Option<serde_json::Value>,
    ok: bool,
    verdict_finite: bool,
) -> Outcome {
    let Some(json) = json else {
        return Outcome::NonFinite("the report does not serialise".into());
    };
    let optional = [
        ".e_star",
        ".budget",
        ".budget_met",
        ".torque_limit",
        ".accuracy",
        ".estimate",
    ];
    let stray: Vec<String> = nulls(&json, "")
        .into_iter()
        .filter(|p| !optional.iter().any(|o| p.ends_with(o)))
        .collect();
    if !stray.is_empty() {
        return Outcome::NonFinite(format!("null in the JSON at {stray:?}"));
    }
    match non_finite_in_debug(debug) {
        None => Outcome::Finite,
        Some(w) if ok && !verdict_finite => {
            Outcome::NonFinite(format!("a passing check rests on {w}"))
        }
        Some(_) if ok => {
            Outcome::Refused("check passes; infinite bound forms written as words".into())
        }
        Some(_) => Outcome::Refused("check fails; undefined bounds written as words".into()),
    }
}

/// A run's results: finite if neither its values nor its JSON hold a non-finite number.
fn report_outcome(debug: &str, json: Option<String>) -> Outcome {
    if let Some(w) = non_finite_in_debug(debug) {
        return Outcome::NonFinite(w);
    }
    match json {
        Some(_) => Outcome::Finite,
        None => Outcome::NonFinite("the report does not serialise".into()),
    }
}

/// The 7-DOF file: parsed, then the constraints and the accuracy chain with its premise.
fn check_7dof(text: String) -> Outcome {
    let f = match gains_file::parse_file::<7>(&text, "mutant.toml", "floating_7dof_snapped") {
        Ok(f) => f,
        Err(e) => return Outcome::Refused(format!("gain file ({})", gain_kind(&e))),
    };
    let k = f.constants.unwrap_or_default();
    let premise = f.premise.clone().unwrap_or(assumptions::DisturbanceBounds {
        t_max: vec![1.0; 7],
        t_rate_max: vec![1.0; 7],
        t_jump: vec![0.0; 7],
        time_scale: assumptions::PREMISE_TIME_SCALE,
    });
    let constraints = check::constraints(&f.gains, &k);
    let (chain, b, regions) = bounds::accuracy_chain(&f.gains, &k, &premise, &[1e-3; 7]);
    // The verdict of `check_experiment` without a budget: the conditions, the accuracy,
    // and a finite settling bound for every coordinate.
    let ok = constraints.iter().all(|c| c.ok)
        && chain
            .coordinates
            .iter()
            .all(|c| c.meets_accuracy && c.settling_bound.is_finite());
    let verdict_finite = chain_finite(&chain);
    let debug = format!("{constraints:?} {chain:?} {b:?} {regions:?}");
    let json = serde_json::to_value((&constraints, chain, b, regions)).ok();
    check_outcome(&debug, json, ok, verdict_finite)
}

fn gain_case(name: &str, path: &str, seed: u64) -> (Mutant, Outcome) {
    let m = mutate(
        &std::fs::read_to_string(repo(path)).unwrap(),
        Format::Toml,
        seed,
    );
    let text = m.text.clone();
    let seven = name == "floating_7dof_snapped";
    let o = harness::run_limited(TIME_LIMIT, move || {
        if seven {
            check_7dof(text)
        } else {
            check_3dof(text)
        }
    });
    (m, o)
}

#[test]
fn gain_file_mutants_end_in_errors_or_finite_reports() {
    let start = Instant::now();
    let mut tally = Tally::default();
    for seed in 0..GAIN_MUTANTS {
        let (name, path) = gain_file_of(seed);
        let (m, o) = gain_case(name, path, seed);
        tally.add("gains", name, &m, &o);
    }
    eprintln!("gain-file corpus: {:.1} s", start.elapsed().as_secs_f64());
    let finite = tally.counts.get("finite results").copied().unwrap_or(0);
    assert!(
        finite * 10 >= tally.total(),
        "only {finite} mutants reached a report"
    );
    finished(&tally, "gain files");
}

// ---------------------------------------------------------------------------------------
// Scenario files
// ---------------------------------------------------------------------------------------

fn scenario_files() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = std::fs::read_dir(repo("verify/scenarios"))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            (stem, std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    v.sort();
    v
}

fn run_stage(e: &RunError) -> String {
    match e {
        RunError::Scenario(_) => "scenario".into(),
        RunError::Request(r) => match r.as_ref() {
            RequestError::Scenario(_) => "scenario".into(),
            _ => "request".into(),
        },
        RunError::Sim { .. } => "simulation stopped (reported)".into(),
        RunError::NonFinite(_) => "output guard (non-finite result withheld)".into(),
        RunError::Output { .. } => "output".into(),
    }
}

/// Resolves a scenario (written as `file`, so that its relative gain file resolves) and
/// runs at most [`SCENARIO_DURATION`].
fn scenario_outcome(file: &Path) -> Outcome {
    let request = ScenarioRequest::file(file, Default::default());
    let mut r = match request.resolve() {
        Ok(r) => r,
        Err(e) => return Outcome::Refused(run_stage(&RunError::from(e))),
    };
    r.scenario.duration = r.scenario.duration.min(SCENARIO_DURATION);
    match scenario::run(&r.scenario, &r.label, true) {
        Ok(run) => {
            let series = run.series.as_ref().map(|s| format!("{:?}", s.signals));
            let debug = format!("{:?} {series:?}", run.metrics);
            report_outcome(&debug, serde_json::to_string(&run.summary(&[])).ok())
        }
        Err(RunError::Sim { source, .. }) if source.report().is_some_and(|s| !s.is_finite()) => {
            Outcome::NonFinite(format!(
                "the stopped run reports a non-finite state: {source}"
            ))
        }
        Err(e) => Outcome::Refused(run_stage(&e)),
    }
}

/// A folder laid out like `verify/`: `scenarios/` for the mutants, `gains/` copied.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("fxt-verify-mutants-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("scenarios")).unwrap();
        std::fs::create_dir_all(dir.join("gains")).unwrap();
        for (_, path) in &GAIN_FILES[..2] {
            let p = repo(path);
            std::fs::copy(&p, dir.join("gains").join(p.file_name().unwrap())).unwrap();
        }
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scenario_case(scratch: &Scratch, name: &str, text: &str, seed: u64) -> (Mutant, Outcome) {
    let m = mutate(text, Format::Toml, seed);
    let file = scratch
        .0
        .join("scenarios")
        .join(format!("{name}-{seed}.toml"));
    std::fs::write(&file, &m.text).unwrap();
    let f = file.clone();
    let o = harness::run_limited(TIME_LIMIT, move || scenario_outcome(&f));
    let _ = std::fs::remove_file(&file);
    (m, o)
}

#[test]
fn scenario_mutants_end_in_errors_or_finite_results() {
    let start = Instant::now();
    let scratch = Scratch::new("corpus");
    let files = scenario_files();
    let mut tally = Tally::default();
    for seed in 0..SCENARIO_MUTANTS {
        let (name, text) = &files[(seed % files.len() as u64) as usize];
        let (m, o) = scenario_case(&scratch, name, text, seed);
        tally.add("scenario", name, &m, &o);
    }
    eprintln!("scenario corpus: {:.1} s", start.elapsed().as_secs_f64());
    let finite = tally.counts.get("finite results").copied().unwrap_or(0);
    assert!(
        finite * 10 >= tally.total(),
        "only {finite} mutants reached a run"
    );
    finished(&tally, "scenario files");
}

// ---------------------------------------------------------------------------------------
// Flags
// ---------------------------------------------------------------------------------------

/// A command line to mutate and the flags whose values are numbers.
struct FlagBase {
    name: &'static str,
    args: Vec<String>,
    numeric: &'static [&'static str],
    /// The lines of the unmutated command's output that hold the word `inf` or `NaN`.
    fixed_lines: Vec<String>,
}

fn flag_bases() -> Vec<FlagBase> {
    let mut v = flag_commands();
    for b in &mut v {
        let (code, out, err) =
            run_binary(env!("CARGO_BIN_EXE_verify"), &b.args, TIME_LIMIT).expect("base runs");
        assert!(matches!(code, Some(0) | Some(1)), "{:?}: {err}", b.args);
        b.fixed_lines = out
            .lines()
            .filter(|l| non_finite_token(l).is_some())
            .map(str::to_string)
            .collect();
    }
    v
}

fn flag_commands() -> Vec<FlagBase> {
    let gains = repo("verify/gains/synthesized_3s.toml")
        .display()
        .to_string();
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let dynamics = [
        "dynamics",
        "--model",
        "paper_robot",
        "--q",
        "0.1,-0.2,0.3",
        "--qd",
        "0.5,0,-1",
    ];
    let check = [
        "check",
        "--gains",
        &gains,
        "--budget",
        "3",
        "--accuracy",
        "1e-3",
        "--torque-limit",
        "200",
        "--gamma0",
        "0.5",
        "--rho-v",
        "0.5",
        "--eta-s",
        "0.7",
        "--t-max",
        "1,4.7,24",
        "--t-rate-max",
        "0.7",
        "--t-jump",
        "0.01",
    ];
    let simulate = [
        "simulate",
        "--duration",
        "0.01",
        "--dt",
        "1e-3",
        "--no-plots",
        "--no-csv",
        "--q0",
        "0.1,-0.2,0.3",
        "--qd0",
        "0,0,0",
        "--nominal-factor",
        "0.8",
    ];
    let sampled = [
        "simulate",
        "--duration",
        "0.01",
        "--mode",
        "sampled",
        "--rate-hz",
        "1000",
        "--dt",
        "1e-4",
        "--no-plots",
        "--no-csv",
        "--e0",
        "0.1,0.1,0.1",
    ];
    let with = |v: &[&str], extra: &str| {
        let mut a = s(v);
        a.push(extra.into());
        a
    };
    vec![
        FlagBase {
            name: "dynamics",
            args: s(&dynamics),
            numeric: &["--q", "--qd"],
            fixed_lines: vec![],
        },
        FlagBase {
            name: "dynamics_json",
            args: with(&dynamics, "--json"),
            numeric: &["--q", "--qd"],
            fixed_lines: vec![],
        },
        FlagBase {
            name: "check",
            args: s(&check),
            numeric: &[
                "--budget",
                "--accuracy",
                "--torque-limit",
                "--gamma0",
                "--rho-v",
                "--eta-s",
                "--t-max",
                "--t-rate-max",
                "--t-jump",
            ],
            fixed_lines: vec![],
        },
        FlagBase {
            name: "check_json",
            args: with(&check, "--json"),
            numeric: &[
                "--budget",
                "--accuracy",
                "--torque-limit",
                "--gamma0",
                "--t-max",
                "--t-rate-max",
                "--t-jump",
            ],
            fixed_lines: vec![],
        },
        FlagBase {
            name: "simulate",
            args: s(&simulate),
            numeric: &["--duration", "--dt", "--q0", "--qd0", "--nominal-factor"],
            fixed_lines: vec![],
        },
        FlagBase {
            name: "simulate_json",
            args: with(&simulate, "--json"),
            numeric: &["--duration", "--dt", "--q0", "--qd0", "--nominal-factor"],
            fixed_lines: vec![],
        },
        FlagBase {
            name: "simulate_sampled",
            args: s(&sampled),
            numeric: &["--duration", "--rate-hz", "--dt", "--e0"],
            fixed_lines: vec![],
        },
    ]
}

/// Exit 0 (or 1: `check`'s negative verdict) with no non-finite word in its output and,
/// for `--json`, JSON whose nulls are those of the unmutated command; else exit 2 with a
/// message. Anything else (a signal, a panic's 101) fails.
fn flag_outcome(base: &FlagBase, base_nulls: &[String], m: &ArgMutant) -> Outcome {
    let bin = env!("CARGO_BIN_EXE_verify");
    let Some((code, out, err)) = run_binary(bin, &m.args, TIME_LIMIT) else {
        return Outcome::Hang;
    };
    let json = base.args.iter().any(|a| a == "--json");
    match code {
        Some(2) if !err.trim().is_empty() => Outcome::Refused(format!("exit 2 ({})", base.name)),
        Some(0) | Some(1) if code == Some(0) || base.name.starts_with("check") => {
            // Lines of the unmutated command's output (the misprints' `[1,inf)`) are fixed
            // text, not numbers.
            let new_line = out.lines().find(|l| {
                non_finite_token(l).is_some() && !base.fixed_lines.iter().any(|f| f == l)
            });
            if let Some(l) = new_line {
                return Outcome::NonFinite(format!("stdout: {}", non_finite_token(l).unwrap()));
            }
            if json {
                match serde_json::from_str::<serde_json::Value>(&out) {
                    Ok(v) => {
                        let extra: Vec<String> = nulls(&v, "")
                            .into_iter()
                            .filter(|p| !base_nulls.contains(p))
                            .collect();
                        if !extra.is_empty() {
                            return Outcome::NonFinite(format!("null at {extra:?}"));
                        }
                    }
                    Err(e) => return Outcome::NonFinite(format!("stdout is not JSON: {e}")),
                }
            }
            Outcome::Finite
        }
        other => Outcome::Panic(format!("exit status {other:?}: {err}")),
    }
}

/// The paths of the `null`s in `v` (array indices as `[]`, so that lengths do not count).
fn nulls(v: &serde_json::Value, at: &str) -> Vec<String> {
    match v {
        serde_json::Value::Null => vec![at.to_string()],
        serde_json::Value::Array(a) => a
            .iter()
            .flat_map(|x| nulls(x, &format!("{at}[]")))
            .collect(),
        serde_json::Value::Object(o) => o
            .iter()
            .flat_map(|(k, x)| nulls(x, &format!("{at}.{k}")))
            .collect(),
        _ => vec![],
    }
}

fn base_nulls(base: &FlagBase) -> Vec<String> {
    if !base.args.iter().any(|a| a == "--json") {
        return vec![];
    }
    let (code, out, err) =
        run_binary(env!("CARGO_BIN_EXE_verify"), &base.args, TIME_LIMIT).expect("base runs");
    assert!(matches!(code, Some(0) | Some(1)), "{:?}: {err}", base.args);
    nulls(&serde_json::from_str(&out).expect("base JSON"), "")
}

fn flag_case(base: &FlagBase, nulls: &[String], seed: u64) -> (Mutant, Outcome) {
    let args: Vec<&str> = base.args.iter().map(|s| s.as_str()).collect();
    let m = mutate_args(&args, base.numeric, seed);
    let o = flag_outcome(base, nulls, &m);
    let as_mutant = Mutant {
        seed,
        description: m.description.clone(),
        text: m.args.join(" "),
    };
    (as_mutant, o)
}

#[test]
fn flag_mutants_exit_2_or_print_finite_results() {
    let start = Instant::now();
    let bases = flag_bases();
    let nulls: Vec<Vec<String>> = bases.iter().map(base_nulls).collect();
    // Two workers: the binary's start-up dominates, and the machine has two cores.
    let results: Vec<(String, Mutant, Outcome)> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2u64)
            .map(|w| {
                let (bases, nulls) = (&bases, &nulls);
                s.spawn(move || {
                    (0..FLAG_MUTANTS)
                        .filter(|seed| seed % 2 == w)
                        .map(|seed| {
                            let i = (seed % bases.len() as u64) as usize;
                            let (m, o) = flag_case(&bases[i], &nulls[i], seed);
                            (bases[i].name.to_string(), m, o)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap())
            .collect()
    });
    let mut tally = Tally::default();
    for (name, m, o) in &results {
        tally.add("flags", name, m, o);
    }
    eprintln!("flag corpus: {:.1} s", start.elapsed().as_secs_f64());
    finished(&tally, "command-line flags");
}

// ---------------------------------------------------------------------------------------
// Regressions
// ---------------------------------------------------------------------------------------

#[test]
fn committed_regressions_replay() {
    let scratch = Scratch::new("regressions");
    let scenarios = scenario_files();
    let flags = flag_bases();
    let mut tally = Tally::default();
    let list = harness::parse_regressions(include_str!("mutations/regressions.txt")).unwrap();
    for r in list {
        let (m, o) = match r.kind.as_str() {
            "gains" => {
                let &(name, path) = GAIN_FILES.iter().find(|(n, _)| *n == r.base).unwrap();
                gain_case(name, path, r.seed)
            }
            "scenario" => {
                let (name, text) = scenarios.iter().find(|(n, _)| *n == r.base).unwrap();
                scenario_case(&scratch, name, text, r.seed)
            }
            "flags" => {
                let b = flags.iter().find(|b| b.name == r.base).unwrap();
                flag_case(b, &base_nulls(b), r.seed)
            }
            other => panic!("unknown kind {other}"),
        };
        assert_eq!(
            m.description, r.description,
            "the mutator no longer makes the listed mutant (seed {}): update regressions.txt",
            r.seed
        );
        tally.add(&r.kind, &r.base, &m, &o);
    }
    finished(&tally, "regressions");
}
