//! `verify synthesize`: arguments and output.

use crate::check::ScenarioArgs;
use fxt_verify::render::ProgressBar;
use fxt_verify::source::Source;
use fxt_verify::synth::{self, SynthOptions, SynthRequest};
use std::path::PathBuf;

/// Arguments of `verify synthesize`.
#[derive(clap::Args, Clone, Debug)]
pub struct SynthArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Write the gain file here (with its [constants], [premise], [requirement]); the
    /// certificate goes next to it (`<out>.certificate.json`). Written only if it passes.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Template gain file for the gains the synthesis does not set (default: Table 2).
    #[arg(long)]
    pub template: Option<PathBuf>,
    /// Effort weights, e.g. `K4=2,K_s=0.1` (default 1 each).
    #[arg(long, value_delimiter = ',')]
    pub weights: Vec<String>,
    /// Lower bound on every decision gain.
    #[arg(long, default_value_t = SynthOptions::default().gain_box[0])]
    pub min_gain: f64,
    /// Upper bound on every decision gain.
    #[arg(long, default_value_t = SynthOptions::default().gain_box[1])]
    pub max_gain: f64,
    /// Certificate runs that confirm the result.
    #[arg(long, default_value_t = SynthOptions::default().samples)]
    pub samples: usize,
    /// Skip the confirming certificate.
    #[arg(long)]
    pub no_confirm: bool,
    /// Certificate seed.
    #[arg(long, default_value_t = SynthOptions::default().seed)]
    pub seed: u64,
    /// Keep the template's exponents and the default proof constants (no grid search).
    #[arg(long)]
    pub no_search: bool,
    /// Premise rounds (estimate, certificate, raise) before giving up.
    #[arg(long, default_value_t = SynthOptions::default().rounds)]
    pub rounds: usize,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

impl SynthArgs {
    /// The synthesis request these flags describe.
    pub fn request(&self) -> Result<SynthRequest, Box<dyn std::error::Error>> {
        let weights = synth::weights(&synth::parse_weight_items(&self.weights)?)?;
        let options = SynthOptions {
            weights,
            gain_box: [self.min_gain, self.max_gain],
            search_exponents: !self.no_search,
            search_constants: !self.no_search,
            rounds: self.rounds,
            samples: if self.no_confirm { 0 } else { self.samples },
            seed: self.seed,
            ..SynthOptions::default()
        };
        Ok(SynthRequest {
            scenario: self.scenario.request()?,
            template: self.template.clone().map(Source::File),
            options,
            out: self.out.clone(),
        })
    }
}

/// `verify synthesize`: an error when no certified gain set was found.
pub fn synthesize_command(a: &SynthArgs) -> Result<(), Box<dyn std::error::Error>> {
    let r = a.request()?.run(&ProgressBar::default())?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&r)?);
    } else {
        print!("{}", render(&r));
    }
    if r["ok"] == true {
        Ok(())
    } else {
        Err(crate::verdict(
            "no gain set met the requirement with a passing certificate (see above)",
        ))
    }
}

fn row(v: &serde_json::Value, prec: usize) -> String {
    v.as_array()
        .map(|a| {
            a.iter()
                .map(|x| format!("{:.prec$}", x.as_f64().unwrap_or(f64::NAN)))
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_default()
}

fn render(r: &serde_json::Value) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let q = &r["requirement"];
    let _ = writeln!(
        s,
        "synthesize {}: budget {} s, accuracy {}",
        r["model"].as_str().unwrap_or(""),
        q["budget"],
        row(&q["accuracy"], 6)
    );
    let syn = &r["synthesis"];
    if let Some(rounds) = syn["rounds"].as_array() {
        for (k, rd) in rounds.iter().enumerate() {
            let _ = writeln!(
                s,
                "  round {k}: premise |T'| <= [{}], jump <= [{}] at {} s ({}); effort {}",
                row(&rd["premise"]["t_rate_max"], 3),
                row(&rd["premise"]["t_jump"], 4),
                rd["premise"]["time_scale"],
                rd["source"].as_str().unwrap_or(""),
                rd["effort"]
            );
            if let Some(f) = rd["certificate_failures"].as_array() {
                for x in f.iter().take(5) {
                    let _ = writeln!(s, "    certificate: {}", x.as_str().unwrap_or(""));
                }
            }
        }
    }
    if let Some(g) = r["gains"].as_object() {
        for (k, v) in g {
            let _ = writeln!(s, "  {k:<18} {}", row(v, 6));
        }
        let _ = writeln!(s, "  constants: {}", r["constants"]);
    }
    if let Some(c) = syn["coordinates"].as_array() {
        for c in c {
            let _ = writeln!(
                s,
                "  coordinate {} ({}): settling bound {:.4} s, region {:.3e}, carrier {}, exponents {}",
                c["index"], c["name"].as_str().unwrap_or(""), c["solved"]["settling"].as_f64().unwrap_or(f64::NAN), c["solved"]["region"].as_f64().unwrap_or(f64::NAN), c["carrier"], c["exponents"]
            );
            if let Some(k) = c["stiffness"].as_object() {
                let f = |key: &str| k[key].as_f64().unwrap_or(f64::NAN);
                let _ = writeln!(
                    s,
                    "    sampled loop: slopes x control period {:.3} (sliding), {:.3} (K4), {:.3} (K_s)",
                    f("sliding"), f("reaching"), f("observer")
                );
            }
        }
    }
    if let Some(c) = r["certificate"].as_object() {
        let _ = writeln!(
            s,
            "  certificate: {} runs, ok {}; measured settling [{}] s, bound/measured [{}]",
            c["samples"],
            c["ok"],
            row(&c["measured"]["settling"], 3),
            row(&c["bound_to_measured"]["settling"], 2)
        );
    }
    if let Some(l) = syn["lost_loop"].as_object() {
        let _ = writeln!(
            s,
            "  FAILED: round {}'s gains (effort {:.1}) lost the loop: a run exceeded the premise by {:.1}x, after round {}'s {:.3}x (effort {:.1}); raising the premise again would only ask for stronger gains (docs/bounds.md)",
            l["round"], l["effort"].as_f64().unwrap_or(f64::NAN), l["factor"].as_f64().unwrap_or(f64::NAN),
            l["round"].as_u64().unwrap_or(1).saturating_sub(1), l["previous_factor"].as_f64().unwrap_or(f64::NAN), l["previous_effort"].as_f64().unwrap_or(f64::NAN)
        );
    } else if r["ok"] != true {
        match syn["closest_budget"].as_f64() {
            Some(b) => {
                let _ = writeln!(s, "  FAILED: the budget cannot be met at this accuracy with the last premise; closest budget met: {b:.4} s");
            }
            None => match syn["closest_torque_limit"].as_array() {
                Some(peaks) => {
                    let _ = writeln!(
                        s,
                        "  FAILED: the torque limit is not met; closest torque limit met by the last round's gains (their measured peak |tau|): [{}] (the synthesis does not shape gains for a torque limit)",
                        row(&serde_json::Value::Array(peaks.clone()), 1)
                    );
                }
                None => {
                    let _ = writeln!(
                        s,
                        "  FAILED: no round's certificate passed (failures above)"
                    );
                }
            },
        }
    }
    for w in r["written"].as_array().into_iter().flatten() {
        let _ = writeln!(s, "  wrote {}", w.as_str().unwrap_or(""));
    }
    let _ = writeln!(s, "  {:.1} s", syn["seconds"].as_f64().unwrap_or(0.0));
    s
}
