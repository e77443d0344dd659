//! The integrator check of a certificate: the runs closest to each limit, re-run at the
//! scenario's fine step throughout.
//!
//! The sweep integrates with RK4 at the scenario's `dt` during transients and at the
//! coarser [`SweepOptions::settled_dt`] once every coordinate is in its regions (rolled
//! back whenever a coordinate leaves them or a measurement crosses a limit of the
//! [`fxt_sim::sim::CoarseGuard`]; [`fxt_sim::sim::SimConfig`]), so the coarse step does not
//! cross the premise or the accuracy target itself.
//! The coarse step changes what is measured in the settled part — the premise (rate and
//! jump of `T` at the 10 ms scale) and the steady error, through the chattering of the
//! discretised sliding mode — so the certificate re-runs at `dt` throughout every run
//! that violates and, among the others, the run with the largest margin of each kind
//! ([`Judge::margins`]); it replaces those runs by their fine-step results and reports how
//! far the coarse step had moved each margin (`|coarse − fine| / limit`). The verdict and
//! the guarantee use the replaced runs: every violation, and the runs nearest each limit,
//! are judged at the fine step. A picked run that kept no coarse step (it never settled
//! long enough, or a [`fxt_sim::sim::CoarseGuard`] limit sent it back to the fine step for
//! good) already is its fine-step result and is not re-run.
//!
//! With the sampled loop's default DOPRI5 hold (`fxt_sim::scenario::SimulationSpec::integrator_kind`)
//! the same runs are re-run with RK4 at the scenario's `dt` throughout, the reference the
//! hold was measured against, and every picked run is re-run.
//!
//! Shards do not recheck; [`super::merge`] rechecks the merged runs, so a merged
//! certificate equals the single-process one.

use super::certificate::{Judge, MARGINS};
use super::sweep::{run_sample, RunResult, SweepOptions};
use fxt_control::GeneratedModel;
use fxt_sim::scenario::Experiment;
use fxt_sim::sim::ProbeConfig;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// `integrator_check` in a certificate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntegratorCheck {
    /// The sweep's integrator: `rk4` (with the coarse settled step) or `dopri5` (the
    /// sampled loop's adaptive hold).
    #[serde(default = "rk4")]
    pub sweep_integrator: String,
    /// The fine RK4 step (s) of the re-runs: the scenario's `dt`.
    pub dt: f64,
    /// The settled-phase step of the sweep (s), if any.
    pub settled_dt: Option<f64>,
    /// The samples re-run at `dt` throughout (their results replace the sweep's).
    pub rechecked: Vec<usize>,
    /// The samples picked for the check that the sweep had already run at `dt`
    /// throughout (no coarse step kept): their results are the fine-step ones.
    #[serde(default)]
    pub fine_in_sweep: Vec<usize>,
    /// Per margin ([`MARGINS`]): the largest `|coarse − fine| / limit` over the rechecked
    /// runs (how much of its limit the coarse step moved a measurement).
    pub max_change: Vec<(String, f64)>,
    /// Rechecked samples whose verdict changed (violating at one step and not the other).
    pub verdict_changed: Vec<usize>,
}

fn rk4() -> String {
    "rk4".into()
}

/// The indices into `runs` to recheck: every run that violates (so that the coarse step
/// never fails a certificate the fine step passes), then the largest margin of each kind
/// among the others (so that the runs nearest each limit are judged at the fine step;
/// none for a condition the requirement lacks). Stopped runs are not rechecked: they
/// stopped at the fine step or in the transient, which is integrated at `dt`.
fn closest_to_limits(runs: &[RunResult], judge: &Judge) -> Vec<usize> {
    let margins: Vec<_> = runs.iter().map(|r| judge.margins(r)).collect();
    let mut taken: Vec<bool> = runs
        .iter()
        .map(|r| r.error.is_some() || judge.violates(r))
        .collect();
    let mut picked: Vec<usize> = (0..runs.len())
        .filter(|&i| taken[i] && runs[i].error.is_none())
        .collect();
    for (k, _) in MARGINS.iter().enumerate() {
        let best = (0..runs.len())
            .filter(|&i| !taken[i])
            .max_by(|&a, &b| margins[a][k].1.total_cmp(&margins[b][k].1));
        // A margin of 0 everywhere is a condition the requirement does not have.
        if let Some(i) = best.filter(|&i| margins[i][k].1 != 0.0) {
            taken[i] = true;
            picked.push(i);
        }
    }
    picked
}

/// Re-runs the runs of `runs` closest to each limit at `x`'s fine step throughout (`x`
/// set up as for the sweep), replaces them, and reports the change.
pub fn recheck<G: GeneratedModel<N>, const N: usize>(
    experiment: &Experiment<N>,
    probe: &ProbeConfig,
    o: &SweepOptions,
    judge: &Judge,
    runs: &mut [RunResult],
) -> IntegratorCheck {
    use fxt_sim::sim::Integrator;
    let (dt, adaptive) = match experiment.config.integrator {
        Integrator::Rk4 { dt } => (dt, false),
        Integrator::Dopri5(_) => (experiment.scenario.simulation.dt, true),
    };
    let mut check = IntegratorCheck {
        sweep_integrator: if adaptive { "dopri5" } else { "rk4" }.into(),
        dt,
        settled_dt: o.settled_dt.filter(|_| !adaptive),
        rechecked: Vec::new(),
        fine_in_sweep: Vec::new(),
        max_change: MARGINS.iter().map(|m| (m.to_string(), 0.0)).collect(),
        verdict_changed: Vec::new(),
    };
    if o.settled_dt.is_none() && !adaptive {
        return check;
    }
    let mut fine = experiment.clone();
    fine.config.settled_dt = None;
    fine.config.integrator = Integrator::Rk4 { dt };
    // The re-runs are independent: in parallel, then compared in the order picked.
    let (picked, already_fine): (Vec<usize>, Vec<usize>) = closest_to_limits(runs, judge)
        .into_iter()
        .partition(|&i| adaptive || runs[i].coarse_from.is_some());
    check.fine_in_sweep = already_fine.iter().map(|&i| runs[i].sample.index).collect();
    let redone: Vec<RunResult> = picked
        .par_iter()
        .map(|&i| run_sample::<G, N>(&fine, &runs[i].sample, probe))
        .collect();
    for (i, redo) in picked.into_iter().zip(redone) {
        let coarse = &runs[i];
        let (a, b) = (judge.margins(coarse), judge.margins(&redo));
        for (k, (_, change)) in check.max_change.iter_mut().enumerate() {
            let d = (a[k].1 - b[k].1).abs();
            *change = if d.is_nan() { f64::NAN } else { change.max(d) };
        }
        if judge.violates(coarse) != judge.violates(&redo) {
            check.verdict_changed.push(coarse.sample.index);
        }
        check.rechecked.push(coarse.sample.index);
        runs[i] = redo;
    }
    check
}
