//! The mutation corpus of `codegen eval`'s numeric flags: 1000 seeded mutants
//! ([`fxt_mutate::args`]) of `codegen eval <manifest> --q … --qd … [--json]` on the paper
//! robot and a fixed arm with gravity, every one run through the binary with a time
//! limit (two at a time). Each must exit 0 with output free of `NaN`/`inf` (and, for
//! `--json`, of `null`), or exit 2 with a message; never a panic, a signal or a hang.
//! The mutants that once failed are in `tests/mutations/cli_regressions.txt`, replayed
//! first.

use fxt_mutate::args::mutate_args;
use fxt_mutate::harness::{self, non_finite_token, run_binary, Outcome, Tally};
use fxt_mutate::Mutant;
use std::path::Path;
use std::time::{Duration, Instant};

const MUTANTS: u64 = 1000;
const TIME_LIMIT: Duration = Duration::from_secs(20);

/// `(name, arguments)` of the unmutated command lines.
fn bases() -> Vec<(&'static str, Vec<String>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let paper = root.join("model/paper_robot.toml").display().to_string();
    let arm = root
        .join("codegen/tests/golden/models/fixed_arm.toml")
        .display()
        .to_string();
    let cmd = |m: &str, q: &str, qd: &str, json: bool| {
        let mut v: Vec<String> = ["eval", m, "--q", q, "--qd", qd].map(String::from).to_vec();
        if json {
            v.push("--json".into());
        }
        v
    };
    vec![
        (
            "paper_robot",
            cmd(&paper, "0.1,-0.2,0.3", "0.5,0,-1", false),
        ),
        (
            "paper_robot_json",
            cmd(&paper, "0.1,-0.2,0.3", "0.5,0,-1", true),
        ),
        ("fixed_arm", cmd(&arm, "0.3,-0.7,0.1", "1,2,0.5", false)),
        ("fixed_arm_json", cmd(&arm, "0.3,-0.7,0.1", "1,2,0.5", true)),
    ]
}

fn outcome(args: &[String]) -> Outcome {
    let Some((code, out, err)) = run_binary(env!("CARGO_BIN_EXE_codegen"), args, TIME_LIMIT) else {
        return Outcome::Hang;
    };
    match code {
        Some(2) if !err.trim().is_empty() => Outcome::Refused("exit 2".into()),
        Some(0) => {
            if let Some(w) = non_finite_token(&out) {
                return Outcome::NonFinite(format!("stdout: {w}"));
            }
            if args.iter().any(|a| a == "--json") && out.contains("null") {
                return Outcome::NonFinite("null in the JSON".into());
            }
            Outcome::Finite
        }
        other => Outcome::Panic(format!("exit status {other:?}: {err}")),
    }
}

fn case(args: &[String], seed: u64) -> (Mutant, Outcome) {
    let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let m = mutate_args(&a, &["--q", "--qd"], seed);
    let o = outcome(&m.args);
    (
        Mutant {
            seed,
            description: m.description,
            text: m.args.join(" "),
        },
        o,
    )
}

#[test]
fn eval_flag_mutants_exit_2_or_print_finite_values() {
    let start = Instant::now();
    let bases = bases();
    let results: Vec<(&str, Mutant, Outcome)> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..2u64)
            .map(|w| {
                let bases = &bases;
                s.spawn(move || {
                    (0..MUTANTS)
                        .filter(|seed| seed % 2 == w)
                        .map(|seed| {
                            let (name, args) = &bases[(seed / 2 % bases.len() as u64) as usize];
                            let (m, o) = case(args, seed);
                            (*name, m, o)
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
        tally.add("eval-flags", name, m, o);
    }
    eprintln!(
        "codegen eval flag corpus: {:.1} s",
        start.elapsed().as_secs_f64()
    );
    eprint!("{}", tally.report("codegen eval flags"));
    let finite = tally.counts.get("finite results").copied().unwrap_or(0);
    assert!(
        finite * 10 >= tally.total(),
        "only {finite} mutants evaluated"
    );
    assert!(
        tally.failures.is_empty(),
        "failed mutants (add them to tests/mutations/cli_regressions.txt once fixed):\n{}",
        tally.failures.join("\n")
    );
}

#[test]
fn committed_cli_regressions_replay() {
    let bases = bases();
    let mut tally = Tally::default();
    let list = harness::parse_regressions(include_str!("mutations/cli_regressions.txt")).unwrap();
    for r in list {
        let (_, args) = bases.iter().find(|(n, _)| *n == r.base).expect("base");
        let (m, o) = case(args, r.seed);
        assert_eq!(
            m.description, r.description,
            "seed {}: update cli_regressions.txt",
            r.seed
        );
        tally.add(&r.kind, &r.base, &m, &o);
    }
    eprint!("{}", tally.report("codegen eval regressions"));
    assert!(tally.failures.is_empty(), "{:#?}", tally.failures);
}
