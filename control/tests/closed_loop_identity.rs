//! The closed-loop sliding dynamics equal the reaching law exactly when the model is exact
//! and `T̂ = T` — checked against the plant's true acceleration and a numerical `ṡ`, with the
//! surface (13)–(14) and reaching law (18)–(19) re-implemented independently here.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{Oracle, TwoLink};
use fxt_control::controller::presets::nftsmc_law;
use fxt_control::{
    ArctanReachingGains, Controller, Dynamics, Measurement, NftsmGains, NftsmSurface, NoObserver,
    ObserverBasedController, Reference, SlidingModeLaw, SlidingSurface,
};
use std::f64::consts::{FRAC_PI_2, PI};

fn sig(x: f64, v: f64) -> f64 {
    x.abs().powf(v) * x.signum() * if x == 0.0 { 0.0 } else { 1.0 }
}

/// Independent (13)–(14): `s = ė + K₁e + K₂sig^{b₁}(e) + K₃Ξ₁(e)`.
fn s_indep(g: &NftsmGains<2>, i: usize, e: f64, ed: f64) -> f64 {
    let (g1, g2, b, w) = (g.g1[i], g.g2[i], g.big_b1[i], g.omega_e[i]);
    let c = g2 - PI * b / 2.0;
    let h1 = (c - g1) * w.powf(g1 - 1.0) / (c - 1.0);
    let h2 = (g1 - 1.0) * w.powf(g1 - g2) / (c - 1.0);
    let xi = if e.abs() >= w {
        sig(e, g1)
    } else {
        h1 * e + h2 * (1.0 + b * (PI * e / (2.0 * w)).cos()) * sig(e, g2)
    };
    ed + g.k1[i] * e + g.k2[i] * sig(e, g.b1[i]) + g.k3[i] * xi
}

/// Independent (18)–(19) with the exponent assignment of (18).
fn reach_indep(r: &ArctanReachingGains<2>, i: usize, s: f64) -> f64 {
    let p = r.l3[i] * (FRAC_PI_2 - (r.l4[i] * s.abs().powf(r.v3[i])).atan());
    -r.k4[i] * s - r.l1[i] / p * sig(s, r.v1[i]) - r.l2[i] / p * sig(s, r.v2[i])
}

fn gains() -> (NftsmGains<2>, ArctanReachingGains<2>) {
    // Table 2 coordinates 1, 2 but with b1 = 1.5, K's ≠ 1 so that every factor is visible.
    let s = NftsmGains {
        k1: [1.3, 0.7],
        k2: [0.9, 1.6],
        k3: [1.1, 0.8],
        b1: [1.5, 1.2],
        g1: [0.7, 0.6],
        g2: [1.3, 1.5],
        big_b1: [0.3, 0.1],
        omega_e: [0.05, 0.08],
    };
    let r = ArctanReachingGains {
        k4: [1.0, 2.0],
        l1: [1.0, 2.0],
        l2: [1.5, 2.0],
        v1: [0.5, 0.4],
        v2: [1.2, 1.6],
        l3: [1.0, 1.3],
        l4: [1.0, 0.7],
        v3: [0.5, 0.9],
    };
    (s, r)
}

/// Test points `(q, q̇, q_d, q̇_d, q̈_d)` covering outer and inner branches of (14).
fn points() -> Vec<(Measurement<2>, Reference<2>)> {
    let mut v = Vec::new();
    let es = [
        (0.3, -0.2),
        (-0.03, 0.01),
        (0.02, -0.06),
        (-0.7, 0.04),
        (0.06, 0.2),
    ];
    let eds = [
        (0.5, -0.3),
        (-0.2, 0.1),
        (0.05, 0.4),
        (1.1, -0.9),
        (-0.02, 0.03),
    ];
    for (k, (&(e0, e1), &(d0, d1))) in es.iter().zip(eds.iter()).enumerate() {
        let t = 0.37 * k as f64;
        let r = Reference {
            q: [0.4 * t.cos(), -0.2 + 0.1 * t.sin()],
            qd: [-0.4 * t.sin(), 0.1 * t.cos()],
            qdd: [-0.4 * t.cos(), -0.1 * t.sin()],
        };
        let m = Measurement {
            t,
            q: [r.q[0] + e0, r.q[1] + e1],
            qd: [r.qd[0] + d0, r.qd[1] + d1],
        };
        v.push((m, r));
    }
    v
}

/// `ṡ` along the true motion, by central difference of the independent `s` in the
/// direction `(ė, ë)`; `ë = q̈_plant − q̈_d`.
fn s_dot_numeric(g: &NftsmGains<2>, i: usize, e: f64, ed: f64, edd: f64) -> f64 {
    let h = 1e-6;
    (s_indep(g, i, e + h * ed, ed + h * edd) - s_indep(g, i, e - h * ed, ed - h * edd)) / (2.0 * h)
}

/// Returns `ṡ − R(s)` for each coordinate, with the plant `H q̈ + Cq̇ + g = τ + d`, the
/// controller's nominal model equal to the plant, and the given observer estimate.
fn residual<O: fxt_control::DisturbanceObserver<2>>(
    model: &TwoLink,
    surface: &NftsmGains<2>,
    reaching: &ArctanReachingGains<2>,
    observer: O,
    m: &Measurement<2>,
    r: &Reference<2>,
    d: [f64; 2],
) -> ([f64; 2], [f64; 2]) {
    let ctrl =
        ObserverBasedController::new(*model, nftsmc_law(surface, reaching).unwrap(), observer);
    let x = ctrl.initial_state(m, r);
    let tau = ctrl.torque(m, r, &x).unwrap();
    let qdd = model
        .forward_dynamics(&m.q, &m.qd, &[tau[0] + d[0], tau[1] + d[1]])
        .unwrap();
    // The lumped disturbance of (7) for an exact model: T = H⁻¹d.
    let t = {
        let z = model.forward_dynamics(&m.q, &m.qd, &tau).unwrap();
        [qdd[0] - z[0], qdd[1] - z[1]]
    };
    let mut res = [0.0; 2];
    for i in 0..2 {
        let e = m.q[i] - r.q[i];
        let ed = m.qd[i] - r.qd[i];
        let sd = s_dot_numeric(surface, i, e, ed, qdd[i] - r.qdd[i]);
        res[i] = sd - reach_indep(reaching, i, s_indep(surface, i, e, ed));
    }
    (res, t)
}

fn disturbance_torque() -> [f64; 2] {
    [8.0, -5.0]
}

#[test]
fn reaching_law_identity_exact_model() {
    let model = TwoLink::new(9.81); // gravity on: g₀ must be compensated too
    let (sg, rg) = gains();
    for (m, r) in points() {
        // Find T first (it depends on q only through H⁻¹d), then use the oracle T̂ = T.
        let (_, t) = residual(&model, &sg, &rg, NoObserver, &m, &r, disturbance_torque());
        let (res, _) = residual(&model, &sg, &rg, Oracle(t), &m, &r, disturbance_torque());
        for (i, v) in res.iter().enumerate() {
            assert!(v.abs() < 2e-6, "coordinate {i} at {m:?}: ṡ − R(s) = {v}");
        }
    }
}

#[test]
fn estimate_sign_cancels_and_plus_sign_doubles() {
    let model = TwoLink::new(0.0);
    let (sg, rg) = gains();
    for (m, r) in points() {
        let (res0, t) = residual(&model, &sg, &rg, NoObserver, &m, &r, disturbance_torque());
        // Without compensation the residual is T.
        for i in 0..2 {
            assert!((res0[i] - t[i]).abs() < 2e-6, "{res0:?} vs T = {t:?}");
            assert!(t[i].abs() > 0.5, "disturbance must be visible");
        }
        // With −T̂ (implemented), T̂ = T cancels.
        let (res, _) = residual(&model, &sg, &rg, Oracle(t), &m, &r, disturbance_torque());
        assert!(res.iter().all(|v| v.abs() < 2e-6), "{res:?}");
        // The printed (17)/(21) add +T̂; an estimate −T through our −T̂ reproduces that law
        // with T̂ = T, and the residual is 2T: the disturbance doubles.
        let (res2, _) = residual(
            &model,
            &sg,
            &rg,
            Oracle([-t[0], -t[1]]),
            &m,
            &r,
            disturbance_torque(),
        );
        for i in 0..2 {
            assert!(
                (res2[i] - 2.0 * t[i]).abs() < 2e-6,
                "{res2:?} vs 2T = {:?}",
                [2.0 * t[0], 2.0 * t[1]]
            );
        }
    }
}

/// The NFTSM surface with the drift of (17) as printed: `K₂|e|^{b₁−1}ė` without `b₁`.
struct PrintedDrift(NftsmSurface<2>);

impl SlidingSurface<2> for PrintedDrift {
    fn evaluate(&self, e: &[f64; 2], ed: &[f64; 2]) -> ([f64; 2], [f64; 2]) {
        let (s, mut d) = self.0.evaluate(e, ed);
        let g = self.0.gains();
        for i in 0..2 {
            d[i] -= g.k2[i] * (g.b1[i] - 1.0) * e[i].abs().powf(g.b1[i] - 1.0) * ed[i];
        }
        (s, d)
    }
}

#[test]
fn b1_factor_is_required() {
    let model = TwoLink::new(0.0);
    let (sg, rg) = gains();
    assert_eq!(sg.b1[0], 1.5);
    for (m, r) in points() {
        let e0 = m.q[0] - r.q[0];
        let ed0 = m.qd[0] - r.qd[0];
        // With b₁ (implemented): identity holds (no disturbance here).
        let (res, _) = residual(&model, &sg, &rg, NoObserver, &m, &r, [0.0; 2]);
        assert!(res[0].abs() < 2e-6);
        // As printed: residual K₂(b₁−1)|e|^{b₁−1}ė, far above the test tolerance.
        let law = SlidingModeLaw::new(
            PrintedDrift(NftsmSurface::new(sg).unwrap()),
            fxt_control::ArctanReachingLaw::new(rg).unwrap(),
        );
        let ctrl = ObserverBasedController::new(model, law, NoObserver);
        let x = ctrl.initial_state(&m, &r);
        let tau = ctrl.torque(&m, &r, &x).unwrap();
        let qdd = model.forward_dynamics(&m.q, &m.qd, &tau).unwrap();
        let e = m.q[0] - r.q[0];
        let ed = m.qd[0] - r.qd[0];
        let sd = s_dot_numeric(&sg, 0, e, ed, qdd[0] - r.qdd[0]);
        let printed_res = sd - reach_indep(&rg, 0, s_indep(&sg, 0, e, ed));
        let expected = sg.k2[0] * (sg.b1[0] - 1.0) * e0.abs().powf(sg.b1[0] - 1.0) * ed0;
        assert!(
            (printed_res - expected).abs() < 2e-6,
            "{printed_res} vs {expected}"
        );
        assert!(
            expected.abs() > 1e-3,
            "the missing factor is visible at this point"
        );
    }
}

#[test]
fn controller_surface_matches_independent_formula() {
    let (sg, rg) = gains();
    let law = nftsmc_law(&sg, &rg).unwrap();
    for (m, r) in points() {
        let e = [m.q[0] - r.q[0], m.q[1] - r.q[1]];
        let ed = [m.qd[0] - r.qd[0], m.qd[1] - r.qd[1]];
        let (s, _) = law.surface.evaluate(&e, &ed);
        for i in 0..2 {
            assert!((s[i] - s_indep(&sg, i, e[i], ed[i])).abs() < 1e-13);
        }
    }
}
