//! The text summary of a certificate (`verify certify`, `verify merge`).

use fxt_certify::{Certificate, IntegratorCheck};
use std::fmt::Write;

/// Human-readable summary.
pub fn certificate(c: &Certificate) -> String {
    let mut s = String::new();
    write_identity(&mut s, c);
    write_phases(&mut s, c);
    write_guarantee(&mut s, c);
    if let Some(ic) = &c.integrator_check {
        write_integrator_check(&mut s, ic);
    }
    write_premise_and_measured(&mut s, c);
    for f in &c.failures {
        let _ = writeln!(s, "  FAIL: {f}");
    }
    s
}

/// The verdict, the requirement and the sweep.
fn write_identity(s: &mut String, c: &Certificate) {
    let _ = writeln!(
        s,
        "certificate for model {} with gains {}: {}",
        c.model,
        c.gains_file,
        if c.ok { "PASS" } else { "FAIL" }
    );
    let q = &c.requirement;
    let _ = writeln!(
        s,
        "  requirement: budget {}, accuracy {}, torque limit {}",
        q.budget.map_or("none".into(), |b| format!("{b} s")),
        fmt(&q.accuracy, 1, true),
        q.torque_limit
            .as_ref()
            .map_or("none".into(), |t| fmt(t, 1, true))
    );
    let _ = writeln!(
        s,
        "  sweep: {} runs ({} stopped), seed {}, scenario {}",
        c.runs.len(),
        c.failed_runs,
        c.sweep.seed,
        c.scenario
    );
}

/// The table of phase bounds against measured maxima.
fn write_phases(s: &mut String, c: &Certificate) {
    let _ = writeln!(
        s,
        "  {:<10} {:>36} {:>36} {:>24}",
        "phase", "bound (s)", "measured max (s)", "bound / measured"
    );
    for (name, b, m, r) in [
        (
            "observer",
            &c.phase_bounds.observer,
            &c.measured.observer,
            &c.bound_to_measured.observer,
        ),
        (
            "reaching",
            &c.phase_bounds.reaching,
            &c.measured.reaching,
            &c.bound_to_measured.reaching,
        ),
        (
            "settling",
            &c.phase_bounds.settling,
            &c.measured.settling,
            &c.bound_to_measured.settling,
        ),
    ] {
        let _ = writeln!(
            s,
            "  {name:<10} {:>36} {:>36} {:>24}",
            fmt(b, 3, false),
            fmt(m, 3, false),
            fmt(r, 1, false)
        );
    }
}

/// The sample-based guarantee.
fn write_guarantee(s: &mut String, c: &Certificate) {
    let g = &c.guarantee;
    let _ = writeln!(
        s,
        "  guarantee: {} of {} runs violate; P(violation) <= {:.3e} at confidence {}{}",
        g.violations,
        g.samples,
        g.violation_probability_bound,
        g.confidence,
        g.epsilon
            .map_or(String::new(), |e| format!(" (target epsilon {e:e})"))
    );
}

/// The integrator re-check: runs re-run at the fine step and how the margins moved.
fn write_integrator_check(s: &mut String, ic: &IntegratorCheck) {
    let changes: Vec<String> = ic
        .max_change
        .iter()
        .filter(|(_, d)| *d != 0.0)
        .map(|(name, d)| format!("{name} {d:.1e}"))
        .collect();
    let _ = writeln!(
        s,
        "  integrator: RK4 dt {:e} s{}; runs {:?} re-run at dt throughout{}, margin change (of the limit): {}{}",
        ic.dt,
        ic.settled_dt
            .map_or(String::new(), |h| format!(", {h:e} s once in the regions")),
        ic.rechecked,
        if ic.fine_in_sweep.is_empty() {
            String::new()
        } else {
            format!(" (runs {:?} kept dt throughout in the sweep)", ic.fine_in_sweep)
        },
        if changes.is_empty() { "none".into() } else { changes.join(", ") },
        if ic.verdict_changed.is_empty() {
            String::new()
        } else {
            format!("; verdict changed on {:?}", ic.verdict_changed)
        }
    );
}

/// The disturbance premise against its measurement, steady error and peak torque.
fn write_premise_and_measured(s: &mut String, c: &Certificate) {
    let a = &c.assumptions;
    let _ = writeln!(
        s,
        "  premise on t >= T_v + T_m, rate of T <= {}, jump <= {}: {} (measured {} and {}, worst ratio {:.3})",
        fmt(&a.bounds.t_rate_max, 3, true),
        fmt(&a.bounds.t_jump, 3, true),
        if a.hold { "holds" } else { "FAILS" },
        fmt(&c.measured.sup_t_rate, 3, true),
        fmt(&c.measured.t_jump, 3, true),
        a.worst_ratio
    );
    let _ = writeln!(
        s,
        "  steady mean |e|: {}",
        fmt(&c.measured.steady_mean_abs_error, 2, true)
    );
    let _ = writeln!(
        s,
        "  peak |tau|: {}",
        fmt(&c.measured.max_abs_torque, 3, true)
    );
}

fn fmt(v: &[f64], prec: usize, sci: bool) -> String {
    let parts: Vec<String> = v
        .iter()
        .map(|x| {
            if sci {
                format!("{x:.prec$e}")
            } else {
                format!("{x:.prec$}")
            }
        })
        .collect();
    parts.join(", ")
}
