//! The text summary of a certificate (`verify certify`, `verify merge`).

use fxt_certify::{Certificate, IntegratorCheck, Kind};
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

/// The verdict, the kind and the proof, the requirement and the sweep.
fn write_identity(s: &mut String, c: &Certificate) {
    let _ = match c.kind {
        Kind::Certificate => writeln!(
            s,
            "certificate for model {} with gains {}: {}",
            c.model,
            c.gains_file,
            if c.ok { "PASS" } else { "FAIL" }
        ),
        Kind::SimulationOnly => writeln!(
            s,
            "simulation-only report (kind simulation_only, not a certificate) for model {} with gains {}: no proof claims",
            c.model, c.gains_file
        ),
    };
    let _ = writeln!(s, "  proof: {}", c.proof_reason);
    if !c.not_covered.is_empty() {
        let _ = writeln!(
            s,
            "  not covered by the proof (measured only): {}",
            c.not_covered.join("; ")
        );
    }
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

/// The table of phase bounds against measured maxima (the measured maxima only for a
/// simulation-only report).
fn write_phases(s: &mut String, c: &Certificate) {
    let (Some(pb), Some(bm)) = (&c.phase_bounds, &c.bound_to_measured) else {
        for (name, m) in [
            ("observer", &c.measured.observer),
            ("reaching", &c.measured.reaching),
            ("settling", &c.measured.settling),
        ] {
            let _ = writeln!(s, "  {name:<10} measured max (s): {}", fmt(m, 3, false));
        }
        return;
    };
    let _ = writeln!(
        s,
        "  {:<10} {:>36} {:>36} {:>24}",
        "phase", "bound (s)", "measured max (s)", "bound / measured"
    );
    for (name, b, m, r) in [
        ("observer", &pb.observer, &c.measured.observer, &bm.observer),
        ("reaching", &pb.reaching, &c.measured.reaching, &bm.reaching),
        ("settling", &pb.settling, &c.measured.settling, &bm.settling),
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
        "  guarantee: {} of {} random draws violate; P(violation) <= {:.3e} at confidence {}{} ({} fixed samples run, not counted{})",
        g.violations,
        g.random_draws,
        g.violation_probability_bound,
        g.confidence,
        g.epsilon
            .map_or(String::new(), |e| format!(" (target epsilon {e:e})")),
        g.samples - g.random_draws,
        if g.deterministic_violations.is_empty() {
            String::new()
        } else {
            format!("; violating: {:?}", g.deterministic_violations)
        }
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
        "  integrator: {}; runs {:?} re-run with RK4 at dt throughout{}, margin change (of the limit): {}{}",
        if ic.sweep_integrator == "dopri5" {
            format!("DOPRI5 hold between samples, reference RK4 dt {:e} s", ic.dt)
        } else {
            format!(
                "RK4 dt {:e} s{}",
                ic.dt,
                ic.settled_dt
                    .map_or(String::new(), |h| format!(", {h:e} s once in the regions"))
            )
        },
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
    if c.kind == Kind::SimulationOnly {
        let _ = writeln!(
            s,
            "  rate and jump of T measured (no premise condition): {} and {}",
            fmt(&c.measured.sup_t_rate, 3, true),
            fmt(&c.measured.t_jump, 3, true)
        );
    } else {
        let _ = writeln!(
            s,
            "  premise on t >= T_v + T_m, rate of T <= {}, jump <= {} at the time scale {} s: {} (measured {} and {}, worst ratio {:.3})",
            fmt(&a.bounds.t_rate_max, 3, true),
            fmt(&a.bounds.t_jump, 3, true),
            a.bounds.time_scale,
            if a.hold { "holds" } else { "FAILS" },
            fmt(&c.measured.sup_t_rate, 3, true),
            fmt(&c.measured.t_jump, 3, true),
            a.worst_ratio
        );
    }
    let _ = writeln!(
        s,
        "  steady mean |e|: {}",
        fmt(&c.measured.steady_mean_abs_error, 2, true)
    );
    let _ = writeln!(
        s,
        "  peak commanded |tau|: {}",
        fmt(&c.measured.max_abs_torque, 3, true)
    );
    write_loop_and_saturation(s, c);
}

/// The loop that ran, the actuator limits and the saturation over the sweep.
fn write_loop_and_saturation(s: &mut String, c: &Certificate) {
    let l = &c.flown_loop;
    let rate = l
        .control_rate_hz
        .map(|hz| format!(" at {hz} Hz"))
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "  loop: {}{rate}; q'' for the observer: {}; quantization [{}]; noise q [{}], qd [{}]",
        l.control,
        l.acceleration,
        fmt(&l.quantization, 2, true),
        fmt(&l.noise_q, 2, true),
        fmt(&l.noise_qd, 2, true)
    );
    let limit = if l.torque_limit.is_empty() {
        "none".to_string()
    } else {
        fmt(&l.torque_limit, 3, true)
    };
    let sat = &c.saturation;
    let _ = writeln!(
        s,
        "  torque limit: {limit}; saturated in {} of {} runs; largest saturated fraction {}; latest last saturation {} s",
        sat.saturated_runs,
        c.runs.len(),
        fmt(&sat.max_fraction, 3, true),
        fmt(&sat.latest_last_saturation, 3, false)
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
