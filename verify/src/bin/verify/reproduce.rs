//! `verify reproduce`: arguments and output.

use fxt_verify::plot;
use fxt_verify::reproduce::{reproduce, ReproduceRequest};
use fxt_verify::request::ScenarioPatch;
use fxt_verify::scenario::RunError;
use std::path::PathBuf;

/// Arguments of `verify reproduce`.
#[derive(Clone, Debug, Default, clap::Args)]
pub struct ReproduceArgs {
    /// Only this case (1–4).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=4))]
    pub case: Option<u8>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Run every case on this generated model (default `paper_robot_l0`: joint 1 at Table
    /// 1's L0 = 1.0 m, whose steady torques match the paper's; `paper_robot` has d0 = 0.5 m).
    #[arg(long)]
    pub model: Option<String>,
    /// Override a field of every run's scenario (e.g. `--set simulation.mode=sampled`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Also write each run's CSV and figures under this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run the simulations one after another (default: in parallel).
    #[arg(long)]
    pub sequential: bool,
}

impl ReproduceArgs {
    /// The typed request these flags ask for.
    pub fn request(&self) -> ReproduceRequest {
        ReproduceRequest {
            case: self.case,
            model: self.model.clone(),
            patch: ScenarioPatch {
                sets: self.set.clone(),
                ..ScenarioPatch::default()
            },
            record: self.out.is_some(),
            sequential: self.sequential,
        }
    }
}

/// `verify reproduce`.
pub fn reproduce_command(args: &ReproduceArgs) -> Result<(), RunError> {
    let rep = reproduce(&args.request())?;
    if let Some(dir) = &args.out {
        for (id, run) in &rep.runs {
            let Some(series) = &run.series else { continue };
            let d = dir.join(id);
            let io = |e: std::io::Error| RunError::Output {
                path: d.display().to_string(),
                message: e.to_string(),
            };
            std::fs::create_dir_all(&d).map_err(io)?;
            let f = std::fs::File::create(d.join(format!("{id}.csv"))).map_err(io)?;
            series.write_csv(std::io::BufWriter::new(f)).map_err(io)?;
            let limit = rep.torque_limit(id)?;
            let title = format!("{id} ({})", run.controller);
            plot::figures(series, &d, id, &title, limit.as_deref()).map_err(|e| {
                RunError::Output {
                    path: e.file.clone(),
                    message: e.message,
                }
            })?;
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&rep.to_json()).unwrap_or_default()
        );
    } else {
        print!("{}", rep.to_text());
        if let Some(dir) = &args.out {
            println!(
                "CSV and figures of each run under {} ({})",
                dir.display(),
                plot::font_status()
            );
        }
    }
    Ok(())
}
