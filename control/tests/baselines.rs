//! Closed-loop sliding dynamics of the FTC (46) and the FXTNTSMC with an exact model and
//! `T̂ = T`, against independent formulas and the plant's true acceleration.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{Oracle, TwoLink};
use fxt_control::controller::presets::{ftc, fxtntsmc};
use fxt_control::{
    Controller, ControllerState, Dynamics, FtcGains, FtcState, FxtntsmcGains, Measurement, NoState,
    Reference,
};

fn sig(x: f64, v: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        x.abs().powf(v) * x.signum()
    }
}

fn point(k: usize) -> (Measurement<2>, Reference<2>) {
    let t = 0.41 * k as f64;
    let r = Reference {
        q: [0.2 * t.sin(), 0.1 * t.cos()],
        qd: [0.2 * t.cos(), -0.1 * t.sin()],
        qdd: [-0.2 * t.sin(), -0.1 * t.cos()],
    };
    let e = [[0.3, -0.1], [-0.05, 0.2], [0.01, -0.4], [-0.6, 0.02]][k];
    let ed = [[0.4, -0.25], [-0.3, 0.15], [0.2, 0.35], [-0.1, -0.5]][k];
    let m = Measurement {
        t,
        q: [r.q[0] + e[0], r.q[1] + e[1]],
        qd: [r.qd[0] + ed[0], r.qd[1] + ed[1]],
    };
    (m, r)
}

/// `T = H⁻¹d` and `q̈` for the torque, with the nominal model equal to the plant.
fn plant_response(
    model: &TwoLink,
    m: &Measurement<2>,
    tau: [f64; 2],
    d: [f64; 2],
) -> ([f64; 2], [f64; 2]) {
    let qdd = model
        .forward_dynamics(&m.q, &m.qd, &[tau[0] + d[0], tau[1] + d[1]])
        .unwrap();
    let z = model.forward_dynamics(&m.q, &m.qd, &tau).unwrap();
    (qdd, [qdd[0] - z[0], qdd[1] - z[1]])
}

#[test]
fn ftc_s1_dynamics() {
    let model = TwoLink::new(9.81);
    let mut g = FtcGains::<2>::default_choice();
    g.a = [2.0, 1.5];
    g.n_gain = [1.0, 0.8];
    g.h_s1 = [5.0, 3.0];
    g.h_s2 = [4.0, 2.0];
    g.h_s3 = [3.0, 6.0];
    let d = [6.0, -3.0];
    let r_pq = g.p as f64 / g.q as f64;
    let s1 = |i: usize, e: f64, ed: f64| g.a[i] * e + g.n_gain[i] * sig(ed, r_pq);
    for k in 0..4 {
        let (m, r) = point(k);
        // Find T with a zero estimate, then apply the oracle T̂ = T.
        let c0 = ftc(model, &g, Oracle([0.0; 2])).unwrap();
        let x0 = c0.initial_state(&m, &r);
        let (_, t) = plant_response(&model, &m, c0.torque(&m, &r, &x0).unwrap(), d);
        let c = ftc(model, &g, Oracle(t)).unwrap();
        // s1(0) different from s1 now, so that κ ≠ 1.
        let x = ControllerState {
            law: FtcState { s1_0: [1.7, -0.9] },
            observer: NoState,
        };
        let tau = c.torque(&m, &r, &x).unwrap();
        let (qdd, _) = plant_response(&model, &m, tau, d);
        for i in 0..2 {
            let e = m.q[i] - r.q[i];
            let ed = m.qd[i] - r.qd[i];
            let edd = qdd[i] - r.qdd[i];
            let h = 1e-6;
            let num =
                (s1(i, e + h * ed, ed + h * edd) - s1(i, e - h * ed, ed - h * edd)) / (2.0 * h);
            let sv = s1(i, e, ed);
            let kappa = ((sv.abs() / x.law.s1_0[i].abs()).powf(-g.sigma_s)).min(g.kappa_max);
            let u_sw = -g.h_s1[i] * sv - g.h_s2[i] * sig(sv, g.rho_s) - g.h_s3[i] * sig(sv, kappa);
            let expected = g.n_gain[i] * r_pq * ed.abs().powf(r_pq - 1.0) * u_sw;
            assert!(
                (num - expected).abs() < 1e-5 * (1.0 + expected.abs()),
                "point {k} coord {i}: ṡ1 = {num}, expected {expected}"
            );
        }
        let diag = c.diagnostics(&m, &r, &x);
        assert!((diag.s.unwrap()[0] - s1(0, m.q[0] - r.q[0], m.qd[0] - r.qd[0])).abs() < 1e-14);
    }
}

#[test]
fn fxtntsmc_sliding_dynamics() {
    let model = TwoLink::new(0.0);
    let g3 = FxtntsmcGains::paper_like();
    let g = FxtntsmcGains::<2> {
        alpha1: [1.0, 1.4],
        beta1: [1.0, 0.6],
        r1: [1.2, 1.4],
        r: [0.7, 0.6],
        mu: [0.05, 0.08],
        alpha2: [g3.alpha2[1], 1.5],
        beta2: [g3.beta2[1], 1.0],
        r2: [1.2, 1.5],
        r3: [0.5, 0.6],
        k_sw: [0.0, 0.3],
    };
    // Independent Zuo surface: s = ė + α1 sig^{r1}(e) + β1 ϕ(e).
    let s = |i: usize, e: f64, ed: f64| {
        let (r, mu) = (g.r[i], g.mu[i]);
        let phi = if e.abs() >= mu {
            sig(e, r)
        } else {
            (2.0 - r) * mu.powf(r - 1.0) * e + (r - 1.0) * mu.powf(r - 2.0) * sig(e, 2.0)
        };
        ed + g.alpha1[i] * sig(e, g.r1[i]) + g.beta1[i] * phi
    };
    let d = [4.0, 2.0];
    for k in 0..4 {
        let (m, r) = point(k);
        let c0 = fxtntsmc(model, &g, Oracle([0.0; 2])).unwrap();
        let (_, t) = plant_response(
            &model,
            &m,
            c0.torque(&m, &r, &c0.initial_state(&m, &r)).unwrap(),
            d,
        );
        let c = fxtntsmc(model, &g, Oracle(t)).unwrap();
        let tau = c.torque(&m, &r, &c.initial_state(&m, &r)).unwrap();
        let (qdd, _) = plant_response(&model, &m, tau, d);
        for i in 0..2 {
            let e = m.q[i] - r.q[i];
            let ed = m.qd[i] - r.qd[i];
            let edd = qdd[i] - r.qdd[i];
            let h = 1e-6;
            let num = (s(i, e + h * ed, ed + h * edd) - s(i, e - h * ed, ed - h * edd)) / (2.0 * h);
            let sv = s(i, e, ed);
            let expected = -g.alpha2[i] * sig(sv, g.r2[i])
                - g.beta2[i] * sig(sv, g.r3[i])
                - g.k_sw[i] * sv.signum();
            assert!(
                (num - expected).abs() < 1e-5 * (1.0 + expected.abs()),
                "point {k} coord {i}: ṡ = {num}, expected {expected}"
            );
        }
    }
}
