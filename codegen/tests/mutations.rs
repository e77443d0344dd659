//! The mutation corpus for the generator's inputs: seeded mutants ([`fxt_mutate`]) of the
//! vendored URDFs and manifests, each run through load, derivation, the numeric check
//! and an evaluation at a state, with a time limit. Every mutant must end in a typed
//! error or in finite results: never a panic, a hang or a non-finite value.
//!
//! The mutants that once failed are listed in `tests/mutations/regressions.txt` (kind,
//! base file, seed and what the mutation did) and replayed first.

use fxt_codegen::model::{self, Base, Robot};
use fxt_codegen::{derive, numeric, Error};
use fxt_mutate::harness::{self, Outcome, Tally};
use fxt_mutate::{mutate, Format, Mutant};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Mutants per input kind.
const URDF_MUTANTS: u64 = 1200;
const MANIFEST_MUTANTS: u64 = 1000;
/// Time limit of one case (debug build, a shared machine).
const TIME_LIMIT: Duration = Duration::from_secs(20);

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

/// A URDF to mutate, the base it is generated with, and its share of the mutants.
struct UrdfBase {
    name: &'static str,
    path: &'static str,
    base: Base,
    weight: u64,
}

fn urdf_bases() -> Vec<UrdfBase> {
    use model::Attitude::{Actuated, Free};
    let gravity = Base::Fixed {
        gravity: Some([0.0, 0.0, -9.81]),
    };
    vec![
        UrdfBase {
            name: "paper_robot",
            path: "model/paper_robot.urdf",
            base: Base::FreeFloating { attitude: Actuated },
            weight: 4,
        },
        UrdfBase {
            name: "fixed_arm",
            path: "codegen/tests/golden/models/fixed_arm.urdf",
            base: gravity,
            weight: 3,
        },
        UrdfBase {
            name: "free_arm",
            path: "codegen/tests/golden/models/free_arm.urdf",
            base: Base::FreeFloating { attitude: Free },
            weight: 2,
        },
        UrdfBase {
            name: "fixed_planar_4dof",
            path: "tests/models/spart/fixed_planar_4dof_manipulator.urdf",
            base: gravity,
            weight: 2,
        },
        UrdfBase {
            name: "floating_planar_4dof",
            path: "tests/models/spart/floating_planar_4dof_manipulator.urdf",
            base: Base::FreeFloating { attitude: Actuated },
            weight: 1,
        },
        UrdfBase {
            name: "sc_3dof",
            path: "tests/models/spart/SC_3DoF.urdf",
            base: Base::FreeFloating { attitude: Free },
            weight: 1,
        },
        UrdfBase {
            name: "kuka_iiwa",
            path: "tests/models/spart/kuka_iiwa.urdf",
            base: Base::Fixed { gravity: None },
            weight: 1,
        },
    ]
}

/// Manifests to mutate (all point at URDFs copied next to them).
const MANIFESTS: &[(&str, &str)] = &[
    ("paper_robot", "model/paper_robot.toml"),
    ("fixed_arm", "codegen/tests/golden/models/fixed_arm.toml"),
    ("free_arm", "codegen/tests/golden/models/free_arm.toml"),
    (
        "every_key",
        "", // written below: every manifest key set
    ),
];

const EVERY_KEY: &str = "urdf = \"fixed_arm.urdf\"\nbase = \"fixed\"\ngravity = [0.0, 0.0, -9.81]\nstrategy = \"recursive\"\nangle_tolerance = 1e-6\n";

fn stage_of(e: &Error) -> &'static str {
    match e {
        Error::Io { .. } => "load (io)",
        Error::Manifest { .. } => "load (manifest)",
        Error::UrdfSyntax { .. } => "load (URDF syntax)",
        Error::Model { .. } => "load (model)",
        Error::Derivation { .. } => "derivation",
        Error::Emit { .. } | Error::Write { .. } => "emit",
    }
}

/// Derive, check numerically and evaluate at a state inside the limits; the outcome.
fn derive_check_evaluate(m: &Robot) -> Outcome {
    let d = match derive::derive(m, derive::Mode::Specialized) {
        Ok(d) => d,
        Err(e) => return Outcome::Refused(stage_of(&e).into()),
    };
    if numeric::check(m, &d).is_err() {
        return Outcome::Refused("numeric check".into());
    }
    let n = d.dof;
    let (q, qd) = (vec![0.3; n], vec![-0.7; n]);
    let e = numeric::evaluate(m, &d, &q, &qd);
    let values = e.mass.iter().chain(&e.coriolis).chain(&e.gravity);
    match values.clone().find(|x| !x.is_finite()) {
        Some(x) => Outcome::NonFinite(format!("{x} at q = {q:?}, q̇ = {qd:?}")),
        None => Outcome::Finite,
    }
}

fn run_limited(case: impl FnOnce() -> Outcome + Send + 'static) -> Outcome {
    harness::run_limited(TIME_LIMIT, case)
}

fn urdf_case(base: &UrdfBase, seed: u64) -> (Mutant, Outcome) {
    let text = std::fs::read_to_string(repo(base.path)).unwrap();
    let mutant = mutate(&text, Format::Xml, seed);
    let (t, b, name) = (mutant.text.clone(), base.base, base.name);
    let outcome = run_limited(move || {
        let path = Path::new("mutant.urdf");
        let tol = fxt_codegen::linalg::DEFAULT_ANGLE_TOLERANCE;
        match model::from_urdf_str_with(name, &t, path, b, tol) {
            Ok(m) => derive_check_evaluate(&m),
            Err(e) => Outcome::Refused(stage_of(&e).into()),
        }
    });
    (mutant, outcome)
}

/// A folder with the URDFs the manifests name.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("fxt-mutants-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for f in [
            "model/paper_robot.urdf",
            "codegen/tests/golden/models/fixed_arm.urdf",
            "codegen/tests/golden/models/free_arm.urdf",
        ] {
            let p = repo(f);
            std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
        }
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn manifest_text(path: &str) -> String {
    if path.is_empty() {
        EVERY_KEY.to_string()
    } else {
        std::fs::read_to_string(repo(path)).unwrap()
    }
}

fn manifest_case(scratch: &Scratch, name: &str, path: &str, seed: u64) -> (Mutant, Outcome) {
    let mutant = mutate(&manifest_text(path), Format::Toml, seed);
    let file = scratch.0.join(format!("{name}-{seed}.toml"));
    std::fs::write(&file, &mutant.text).unwrap();
    let f = file.clone();
    let outcome = run_limited(move || match model::load(&f) {
        Ok(m) => derive_check_evaluate(&m),
        Err(e) => Outcome::Refused(stage_of(&e).into()),
    });
    let _ = std::fs::remove_file(&file);
    (mutant, outcome)
}

#[test]
fn committed_regressions_replay() {
    let scratch = Scratch::new("regressions");
    let bases = urdf_bases();
    let mut tally = Tally::default();
    let list = harness::parse_regressions(include_str!("mutations/regressions.txt")).unwrap();
    for r in list {
        let (m, o) = match r.kind.as_str() {
            "urdf" => {
                let b = bases.iter().find(|b| b.name == r.base).expect("URDF base");
                urdf_case(b, r.seed)
            }
            "manifest" => {
                let &(name, path) = MANIFESTS.iter().find(|(n, _)| *n == r.base).unwrap();
                manifest_case(&scratch, name, path, r.seed)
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
    eprint!("{}", tally.report("regressions"));
    assert!(tally.failures.is_empty(), "{:#?}", tally.failures);
}

#[test]
fn urdf_mutants_end_in_errors_or_finite_results() {
    let bases = urdf_bases();
    let total_weight: u64 = bases.iter().map(|b| b.weight).sum();
    let mut tally = Tally::default();
    for seed in 0..URDF_MUTANTS {
        // Spread the seeds over the bases by weight.
        let mut slot = seed % total_weight;
        let base = bases
            .iter()
            .find(|b| {
                let hit = slot < b.weight;
                slot = slot.saturating_sub(b.weight);
                hit
            })
            .unwrap();
        let (m, o) = urdf_case(base, seed);
        tally.add("urdf", base.name, &m, &o);
    }
    eprint!("{}", tally.report("URDF"));
    let finite = tally.counts.get("finite results").copied().unwrap_or(0);
    assert!(
        finite * 10 >= tally.total(),
        "only {finite} mutants were accepted: the corpus no longer reaches the derivation"
    );
    assert!(
        tally.failures.is_empty(),
        "failed mutants (add them to tests/mutations/regressions.txt once fixed):\n{}",
        tally.failures.join("\n")
    );
}

#[test]
fn manifest_mutants_end_in_errors_or_finite_results() {
    let scratch = Scratch::new("corpus");
    let mut tally = Tally::default();
    for seed in 0..MANIFEST_MUTANTS {
        let (name, path) = MANIFESTS[(seed % MANIFESTS.len() as u64) as usize];
        let (m, o) = manifest_case(&scratch, name, path, seed);
        tally.add("manifest", name, &m, &o);
    }
    eprint!("{}", tally.report("manifest"));
    let finite = tally.counts.get("finite results").copied().unwrap_or(0);
    assert!(
        finite * 10 >= tally.total(),
        "only {finite} mutants were accepted: the corpus no longer reaches the derivation"
    );
    assert!(
        tally.failures.is_empty(),
        "failed mutants (add them to tests/mutations/regressions.txt once fixed):\n{}",
        tally.failures.join("\n")
    );
}
