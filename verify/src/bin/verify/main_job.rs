//! The README's main job (`verify` with no arguments) on the paper's robot:
//!
//! 1. certify the paper's Table 2 against the requirement "settle within 3 s to
//!    |e| ≤ 10⁻³ rad" (it fails: its `B₁` breaks the paper's own bound, and its bounds are
//!    far above 3 s);
//! 2. synthesise gains for that requirement (`verify synthesize --budget 3 --accuracy
//!    1e-3`) and certify them;
//! 3. print both side by side: the paper's claims and every bound, the effort (sum of the
//!    decision gains), the peak and mean torque, and how conservative each certificate is
//!    (bound ÷ measured settling time).

use fxt_verify::certify::{self, Certificate, CertifyRequest, SweepRequest};
use fxt_verify::check::CheckOptions;
use fxt_verify::gains_file;
use fxt_verify::render::ProgressBar;
use fxt_verify::request::{ScenarioPatch, ScenarioRequest};
use fxt_verify::source::Source;
use fxt_verify::synth::{program::GAINS, SynthOptions, SynthRequest};
use std::path::{Path, PathBuf};

/// The requirement of the main job.
const BUDGET: f64 = 3.0;
const ACCURACY: f64 = 1e-3;
/// Runs per certificate.
const SAMPLES: usize = 64;

fn effort(path: &Path) -> Result<f64, Box<dyn std::error::Error>> {
    let g = gains_file::load::<3>(path, "paper_robot")?;
    Ok(GAINS
        .iter()
        .map(|(sec, key)| {
            let idx = gains_file::field_index(sec, key).expect("decision gain");
            gains_file::field(&g, idx).iter().sum::<f64>()
        })
        .sum())
}

fn fmt(v: &[f64], prec: usize) -> String {
    v.iter()
        .map(|x| format!("{x:.prec$}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.2e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs the main job; `Ok` once both certificates exist, whatever their verdicts.
pub fn main_job() -> Result<(), Box<dyn std::error::Error>> {
    let scenario = ScenarioRequest {
        model: Some("paper_robot".into()),
        patch: ScenarioPatch {
            budget: Some(BUDGET),
            accuracy: Some(vec![ACCURACY]),
            ..ScenarioPatch::default()
        },
        ..ScenarioRequest::default()
    };
    std::fs::create_dir_all("out")?;
    let table2 = crate::certify::table2_gains();
    println!(
        "== verify certify --gains {} --budget {BUDGET} --accuracy {ACCURACY} --samples {SAMPLES}",
        table2.display()
    );
    let c_table2 = CertifyRequest {
        scenario: scenario.clone(),
        gains: Source::File(table2.clone()),
        check: CheckOptions::default(),
        sweep: SweepRequest {
            samples: Some(SAMPLES),
            ..SweepRequest::default()
        },
    }
    .run(&ProgressBar::default())?;
    certify::write_atomic(Path::new("out/certificate_table2.json"), &c_table2)?;
    print!("{}", fxt_verify::render::certificate(&c_table2));
    println!("  certificate written to out/certificate_table2.json\n");

    let out = PathBuf::from("out/synthesized_3s.toml");
    println!(
        "== verify synthesize --budget {BUDGET} --accuracy {ACCURACY} --samples {SAMPLES} --out {}",
        out.display()
    );
    let r = SynthRequest {
        scenario,
        template: None,
        options: SynthOptions {
            samples: SAMPLES,
            ..SynthOptions::default()
        },
        out: Some(out.clone()),
    }
    .run(&ProgressBar::default())?;
    let seconds = r["synthesis"]["seconds"].as_f64().unwrap_or(f64::NAN);
    if r["ok"] != true {
        println!(
            "  synthesis failed ({seconds:.1} s): {}",
            r["synthesis"]["rounds"]
        );
        return Err(crate::verdict(
            "the 3 s requirement could not be synthesised",
        ));
    }
    let c_synth: Certificate = serde_json::from_str(&std::fs::read_to_string(
        out.with_extension("certificate.json"),
    )?)?;
    print!("{}", fxt_verify::render::certificate(&c_synth));
    println!(
        "  gains written to {} ({seconds:.1} s), certificate to {}\n",
        out.display(),
        out.with_extension("certificate.json").display()
    );
    table(&[
        ("Table 2", &table2, &c_table2),
        ("synthesized", &out, &c_synth),
    ])
}

fn table(rows: &[(&str, &Path, &Certificate)]) -> Result<(), Box<dyn std::error::Error>> {
    // The paper's claims (Case 1): observer convergence 0.05/0.1/0.12 s, tracking 3.49/2.81/2.79 s.
    let claim = [
        ("T_v", "0.050, 0.100, 0.120"),
        ("T_m", "—"),
        ("T_e (settling)", "3.490, 2.810, 2.790"),
    ];
    println!("== the requirement: settle within {BUDGET} s to |e| <= {ACCURACY} rad (seconds per coordinate; measured = max over {SAMPLES} runs)");
    println!("| gains | time | paper's claim | as printed | corrected | tightest | exact | certified bound | measured |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (label, _, c) in rows {
        let b = &c.bounds;
        let v = |phase: &str, k: &str| -> Vec<f64> {
            b[phase][k]
                .as_array()
                .map(|a| a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
                .unwrap_or_default()
        };
        let empty = Vec::new();
        let pb = c.phase_bounds.as_ref();
        for (k, (name, cl)) in claim.iter().enumerate() {
            let (phase, bound, meas) = match k {
                0 => (
                    "observer",
                    pb.map_or(&empty, |p| &p.observer),
                    &c.measured.observer,
                ),
                1 => (
                    "reaching",
                    pb.map_or(&empty, |p| &p.reaching),
                    &c.measured.reaching,
                ),
                _ => (
                    "settling",
                    pb.map_or(&empty, |p| &p.settling),
                    &c.measured.settling,
                ),
            };
            println!(
                "| {label} | {name} | {cl} | {} | {} | {} | {} | {} | {} |",
                fmt(&v(phase, "as_printed"), 3),
                fmt(&v(phase, "corrected"), 3),
                fmt(&v(phase, "tightest"), 3),
                fmt(&v(phase, "exact"), 3),
                fmt(bound, 3),
                fmt(meas, 3)
            );
        }
    }
    println!("\n| gains | conditions | effort (sum of gains) | peak commanded \\|tau\\| (N m) | torque limit (N m) | saturated runs | largest saturated fraction | latest last saturation (s) | mean \\|tau\\| after T (N m) | steady mean \\|e\\| (rad) | bound / measured settling | certificate |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (label, path, c) in rows {
        println!(
            "| {label} | {} | {:.1} | {} | {} | {} / {} | {} | {} | {} | {} | {} | {} |",
            if c.constraints_ok {
                "all hold"
            } else {
                "B1 bound violated"
            },
            effort(path)?,
            sci(&c.measured.max_abs_torque),
            if c.flown_loop.torque_limit.is_empty() {
                "none".to_string()
            } else {
                sci(&c.flown_loop.torque_limit)
            },
            c.saturation.saturated_runs,
            c.runs.len(),
            sci(&c.saturation.max_fraction),
            fmt(&c.saturation.latest_last_saturation, 3),
            sci(&c.measured.steady_mean_abs_torque),
            sci(&c.measured.steady_mean_abs_error),
            c.bound_to_measured
                .as_ref()
                .map_or("—".into(), |b| fmt(&b.settling, 1)),
            if c.ok { "PASS" } else { "FAIL" }
        );
    }
    Ok(())
}
