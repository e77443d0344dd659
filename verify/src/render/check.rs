//! The text report of `verify check`.

use fxt_proof::bounds;
use fxt_proof::check::{CheckReport, Constraint};
use std::fmt::Write as _;

/// `x` with at most 6 decimals, trailing zeros trimmed; a non-finite `x` as the word of
/// the JSON report ([`fxt_sim::json`]: `undefined`, `infinite`).
fn short(x: f64) -> String {
    if let Some(w) = fxt_sim::json::non_finite_word(x) {
        return w.to_string();
    }
    let s = format!("{x:.6}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn fmt_row(v: &[f64]) -> String {
    v.iter()
        .map(|x| match fxt_sim::json::non_finite_word(*x) {
            Some(w) => format!("{w:>12}"),
            None => format!("{x:>12.5}"),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Human-readable report.
pub fn check_report(r: &CheckReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "verify check: model {} ({} DOF), gains {}, scenario {}\nconstants ({}): gamma0 = {}, rho_v = {}, eta_s = {}\n",
        r.model, r.dof, r.gains_file, r.scenario, r.constants_source, r.constants.gamma0, r.constants.rho_v, r.constants.eta_s
    );
    render_constraints(&mut s, r);
    render_bounds(&mut s, r);
    render_chain(&mut s, r);
    render_equilibria(&mut s, r);
    let _ = writeln!(s, "\nMisprints corrected (docs/bounds.md):");
    for m in r.misprints {
        let _ = writeln!(s, "  {}: {} -> {}", m.location, m.printed, m.corrected);
    }
    if r.ok {
        let _ = writeln!(
            s,
            "\nok: every constraint holds, every region meets its accuracy target{}",
            if r.budget_met.is_some() {
                " and the settling bound meets the budget"
            } else {
                ""
            }
        );
    } else {
        let _ = writeln!(s, "\nNOT ok:");
        for f in &r.failures {
            let _ = writeln!(s, "  - {f}");
        }
    }
    s
}

fn render_constraints(s: &mut String, r: &CheckReport) {
    let failed = r.constraints.iter().filter(|c| !c.ok).count();
    let _ = writeln!(
        s,
        "Constraints ({} checked, {failed} violated; values per coordinate):",
        r.constraints.len()
    );
    // One line per (group, field, requirement), values of all coordinates.
    let mut groups: Vec<(&str, &str, Vec<&Constraint>)> = Vec::new();
    for c in &r.constraints {
        let req = c.name.split_once(": ").map_or("", |x| x.1);
        match groups.last_mut() {
            Some((k, q, v)) if *k == c.field && *q == req && v[0].group == c.group => v.push(c),
            _ => groups.push((&c.field, req, vec![c])),
        }
    }
    for (field, req, cs) in &groups {
        let ok = cs.iter().all(|c| c.ok);
        let vals: Vec<String> = cs.iter().map(|c| short(c.value)).collect();
        let _ = writeln!(
            s,
            "  [{}] {:<22} {:<66} {}",
            if ok { " ok " } else { "FAIL" },
            format!("{}.{}", cs[0].group, field),
            req,
            vals.join(", ")
        );
    }
    for (field, _, cs) in groups.iter().filter(|g| g.2.iter().any(|c| !c.ok)) {
        let bad: Vec<String> = cs
            .iter()
            .filter(|c| !c.ok)
            .map(|c| c.index.to_string())
            .collect();
        let _ = writeln!(
            s,
            "\n  FAIL {}.{} (coordinates {}):\n    {}",
            cs[0].group,
            field,
            bad.join(", "),
            cs.iter().find(|c| !c.ok).map_or("", |c| c.detail.as_str())
        );
    }
}

fn render_bounds(s: &mut String, r: &CheckReport) {
    let _ = writeln!(
        s,
        "\nFixed-time bounds (s), per coordinate: as printed / corrected / tightest / exact T*"
    );
    for (name, p) in [
        ("observer T_v (A17)", &r.bounds.observer),
        (
            "observer T_v on (A11)'s own V3",
            &r.bounds.observer_paper_system,
        ),
        ("reaching T_m (33)", &r.bounds.reaching),
        ("sliding T_e1 (39)", &r.bounds.sliding_e1),
        ("sliding T_e2 (43)", &r.bounds.sliding_e2),
    ] {
        let _ = writeln!(s, "  {name}  [{}]", p.equations);
        for v in bounds::Variant::ALL {
            let _ = writeln!(s, "    {:<10} {}", variant_name(v), fmt_row(p.variant(v)));
        }
    }
    let _ = writeln!(s, "  settling = {}", r.settling.definition);
    for (n, v) in [
        ("corrected", &r.settling.corrected),
        ("tightest", &r.settling.tightest),
        ("exact", &r.settling.exact),
    ] {
        let _ = writeln!(s, "    {n:<10} {}", fmt_row(v));
    }
}

fn variant_name(v: bounds::Variant) -> &'static str {
    match v {
        bounds::Variant::AsPrinted => "as printed",
        bounds::Variant::Corrected => "corrected",
        bounds::Variant::Tightest => "tightest",
        bounds::Variant::Exact => "exact",
    }
}

fn render_chain(s: &mut String, r: &CheckReport) {
    let q = &r.requirement;
    let _ = writeln!(
        s,
        "\nRequirement: budget {}, accuracy {}",
        q.budget.map_or("none".to_string(), |b| format!("{b} s")),
        fmt_row(&q.accuracy)
    );
    let p = &r.premise;
    let _ = writeln!(s, "Premise ({}), on the window t >= T_v + T_m:", p.source);
    let _ = writeln!(s, "  |T|    <= {}", fmt_row(&p.bounds.t_max));
    let _ = writeln!(
        s,
        "  |T'|   <= {}  (rate at the time scale {} s)",
        fmt_row(&p.bounds.t_rate_max),
        p.bounds.time_scale
    );
    let _ = writeln!(s, "  jump   <= {}", fmt_row(&p.bounds.t_jump));
    if let Some(e) = &p.estimate {
        let _ = writeln!(
            s,
            "  estimate: {} samples, safety factor {}; {}",
            e.samples, e.safety_factor, e.method
        );
    }
    let c = &r.chain;
    let col = |f: &dyn Fn(&bounds::ChainCoordinate) -> f64| -> Vec<f64> {
        c.coordinates.iter().map(f).collect()
    };
    let _ = writeln!(s, "Settling to the accuracy target: {}", c.definition);
    for (label, v) in [
        ("window start t_w (s)", col(&|x| x.window_start)),
        ("T_v (s)", col(&|x| x.observer_time[0])),
        ("T_m (s)", col(&|x| x.reaching_time[0])),
        ("T_e to accuracy (s)", col(&|x| x.sliding_time[0])),
        ("settling bound (s)", col(&|x| x.settling_bound)),
        ("  with exact T* (s)", col(&|x| x.settling_bound_exact)),
        ("|sigma| <= ", col(&|x| x.observer_region)),
        ("|s| <=", col(&|x| x.reaching_region)),
        ("|e| <=", col(&|x| x.sliding_region)),
    ] {
        let _ = writeln!(s, "  {label:<22} {}", fmt_row(&v));
    }
    let g = &r.regions;
    let _ = writeln!(s, "Convergence regions, other forms:");
    for (label, v) in [
        ("(A18) |sigma| <= (V3)", &g.observer_sigma_paper),
        ("(34) |s| <= (no obs.)", &g.reaching_s_without_observer),
        ("(42) |e| <= (printed)", &g.sliding_e_printed),
    ] {
        let _ = writeln!(s, "  {label:<22} {}", fmt_row(v));
    }
    for n in &g.notes {
        let _ = writeln!(s, "    - {n}");
    }
}

fn render_equilibria(s: &mut String, r: &CheckReport) {
    if r.sliding_equilibria.is_empty() {
        return;
    }
    let _ = writeln!(s, "\nSliding-motion equilibria (B1 consequence):");
    let mut done: Vec<&str> = Vec::new();
    for e in &r.sliding_equilibria {
        if done.contains(&e.explanation.as_str()) {
            continue;
        }
        done.push(&e.explanation);
        let same: Vec<String> = r
            .sliding_equilibria
            .iter()
            .filter(|x| x.explanation == e.explanation)
            .map(|x| x.index.to_string())
            .collect();
        let _ = writeln!(s, "  coordinates {}: {}", same.join(", "), e.explanation);
    }
    if let Some(e) = r.sliding_equilibria.first() {
        for c in &e.reproduce {
            let _ = writeln!(s, "    reproduce: {c}");
        }
    }
}
