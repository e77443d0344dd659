//! The text summary of a certificate (`verify certify`, `verify merge`).

use fxt_certify::Certificate;

/// Human-readable summary.
pub fn certificate(c: &Certificate) -> String {
    use std::fmt::Write;
    let mut s = String::new();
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
    if let Some(ic) = &c.integrator_check {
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
    for f in &c.failures {
        let _ = writeln!(s, "  FAIL: {f}");
    }
    s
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
