//! Closed-loop simulations on toy models (no generated code): the paper's setup (Table 2,
//! (44), (45), `H₀ = 0.8H`) on a coupled constant-inertia 3-DOF plant, a 2-link arm with
//! gravity, every baseline, and sampled (ZOH) operation with an acceleration estimate.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{simulate, ConstInertia, Plant, Sample, TwoLink};
use fxt_control::controller::presets::{
    fasmdob_nftsmc, ftc, ftdob_nftsmc, fxtntsmc, nftsmc_fixed_gain, nftsmc_without_observer,
};
use fxt_control::paper::{self, PaperGains};
use fxt_control::{
    AccelerationEstimator, AccelerationSource, ArctanReachingGains, Controller, Dynamics, Fasmdob,
    FasmdobGains, FtcGains, FtdobGains, FxtntsmcGains, Measurement, NftsmGains, Reference, Scaled,
    StateVector,
};

fn plant3() -> ConstInertia<3> {
    ConstInertia {
        h: [[2.0, 0.3, 0.1], [0.3, 1.0, 0.2], [0.1, 0.2, 0.5]],
    }
}

fn q0_case1() -> [f64; 3] {
    let r = paper::reference(0.0);
    core::array::from_fn(|i| r.q[i] + paper::CASE1_INITIAL_ERROR[i])
}

#[derive(Default, Debug)]
struct Stats {
    max_e_late: f64,
    mean_e_late: f64,
    n_late: usize,
    max_t_err_late: f64,
    max_tau: f64,
}

fn run3<C: Controller<3>>(ctrl: &C, t_end: f64, late: f64) -> Stats {
    let model = plant3();
    let nominal = Scaled::new(model, paper::NOMINAL_FACTOR).unwrap();
    let d = |t: f64| paper::external_disturbance(t);
    let plant = Plant {
        model: &model,
        d: &d,
    };
    let mut st = Stats::default();
    let mut log = |s: Sample<3>| {
        st.max_tau = s.tau.iter().fold(st.max_tau, |a, v| a.max(v.abs()));
        if s.t >= late {
            for i in 0..3 {
                st.max_e_late = st.max_e_late.max(s.e[i].abs());
                st.mean_e_late += s.e[i].abs() / 3.0;
                if let Some(th) = s.diag.t_hat {
                    st.max_t_err_late = st.max_t_err_late.max((th[i] - s.t_true[i]).abs());
                }
            }
            st.n_late += 1;
        }
    };
    simulate(
        &plant,
        &nominal,
        ctrl,
        &paper::reference,
        q0_case1(),
        paper::reference(0.0).qd,
        2e-4,
        t_end,
        10,
        &mut log,
    )
    .unwrap();
    st.mean_e_late /= st.n_late as f64;
    st
}

fn nominal3() -> Scaled<ConstInertia<3>> {
    Scaled::new(plant3(), paper::NOMINAL_FACTOR).unwrap()
}

#[test]
fn paper_setup_table2_fasmdob_nftsmc() {
    let g = PaperGains::paper_table2();
    let ctrl = fasmdob_nftsmc(nominal3(), &g).unwrap();
    assert_eq!(ctrl.acceleration_source(), Some(AccelerationSource::Plant));
    let st = run3(&ctrl, 10.0, 6.0);
    eprintln!("FASMDOB-NFTSMC: {st:?}");
    // Same with B1 inside the paper's bound.
    let mut g2 = g;
    g2.surface.big_b1 = [0.1; 3];
    let st2 = run3(&fasmdob_nftsmc(nominal3(), &g2).unwrap(), 10.0, 6.0);
    eprintln!("FASMDOB-NFTSMC, B1 = 0.1: {st2:?}");
    assert!(st.max_e_late < 5e-4, "{st:?}");
    assert!(st.max_t_err_late < 3e-2, "{st:?}");
    // Table 2's surface has a repelling origin and stable sliding equilibria at
    // ±e* ≈ 5.1e-5 (nftsm module docs): the steady error cannot go below that order ...
    assert!(st.mean_e_late > 0.5 * 5.1e-5, "{st:?}");
    // ... while with B1 inside the paper's bound (H1 > 0) it is an order of magnitude smaller
    // under the same observer error.
    assert!(st2.mean_e_late < 0.1 * st.mean_e_late, "{st2:?}");
    assert!((st2.max_t_err_late - st.max_t_err_late).abs() < 1e-3);
}

#[test]
fn case3_without_observer_is_worse() {
    let g = PaperGains::paper_table2();
    let with = run3(&fasmdob_nftsmc(nominal3(), &g).unwrap(), 8.0, 5.0);
    let without = run3(
        &nftsmc_without_observer(nominal3(), &g.surface, &g.reaching).unwrap(),
        8.0,
        5.0,
    );
    eprintln!("with {with:?}\nwithout {without:?}");
    assert!(without.mean_e_late > 20.0 * with.mean_e_late);
}

#[test]
fn baselines_track() {
    let g = PaperGains::paper_table2();
    let fixed = run3(
        &nftsmc_fixed_gain(nominal3(), &g, [1.0; 3]).unwrap(),
        8.0,
        5.0,
    );
    eprintln!("fixed χ̂: {fixed:?}");
    assert!(fixed.max_e_late < 1e-3 && fixed.max_t_err_late < 2e-2);

    let ftdob = FtdobGains::from_derivative_bound([20.0; 3], 0.0);
    let st = run3(
        &ftdob_nftsmc(nominal3(), &ftdob, &g.surface, &g.reaching).unwrap(),
        8.0,
        5.0,
    );
    eprintln!("FTDOB-NFTSMC: {st:?}");
    assert!(st.max_e_late < 1e-3 && st.max_t_err_late < 5e-2);

    let obs = Fasmdob::new(FasmdobGains::paper_table2()).unwrap();
    let st = run3(
        &ftc(nominal3(), &FtcGains::default_choice(), obs).unwrap(),
        10.0,
        7.0,
    );
    eprintln!("FTC: {st:?}");
    assert!(st.max_e_late < 1e-2);

    let st = run3(
        &fxtntsmc(nominal3(), &FxtntsmcGains::paper_like(), obs).unwrap(),
        10.0,
        7.0,
    );
    eprintln!("FXTNTSMC: {st:?}");
    assert!(st.max_e_late < 1e-3);
}

#[test]
fn two_link_with_gravity_and_uncertainty() {
    let model = TwoLink::new(9.81);
    let nominal = Scaled::new(model, 0.8).unwrap();
    let take = |a: [f64; 3]| [a[1], a[2]];
    let t2 = PaperGains::paper_table2();
    let g = PaperGains::<2> {
        observer: FasmdobGains::paper_table2_uniform(1),
        surface: NftsmGains {
            k1: take(t2.surface.k1),
            k2: take(t2.surface.k2),
            k3: take(t2.surface.k3),
            b1: take(t2.surface.b1),
            g1: take(t2.surface.g1),
            g2: take(t2.surface.g2),
            big_b1: [0.1; 2],
            omega_e: take(t2.surface.omega_e),
        },
        reaching: ArctanReachingGains {
            k4: take(t2.reaching.k4),
            l1: take(t2.reaching.l1),
            l2: take(t2.reaching.l2),
            v1: take(t2.reaching.v1),
            v2: take(t2.reaching.v2),
            l3: take(t2.reaching.l3),
            l4: take(t2.reaching.l4),
            v3: take(t2.reaching.v3),
        },
    };
    let ctrl = fasmdob_nftsmc(nominal, &g).unwrap();
    let reference = |t: f64| Reference {
        q: [0.5 * t.sin(), -0.3 + 0.2 * t.cos()],
        qd: [0.5 * t.cos(), -0.2 * t.sin()],
        qdd: [-0.5 * t.sin(), -0.2 * t.cos()],
    };
    let d = |t: f64| [2.0 + (0.5 * t).sin(), -1.0];
    let plant = Plant {
        model: &model,
        d: &d,
    };
    let mut worst = 0.0f64;
    let mut log = |s: Sample<2>| {
        if s.t > 6.0 {
            worst = worst.max(s.e[0].abs()).max(s.e[1].abs());
        }
    };
    simulate(
        &plant,
        &nominal,
        &ctrl,
        &reference,
        [0.3, 0.2],
        [0.0; 2],
        2e-4,
        8.0,
        5,
        &mut log,
    )
    .unwrap();
    assert!(worst < 1e-4, "worst late error {worst}");
}

/// Sampled mode: torque held over 1 ms, plant integrated by RK4 at 0.1 ms, controller state
/// advanced once per sample by Euler with `q̈` from the velocity-difference estimator.
#[test]
fn sampled_mode_with_acceleration_estimator() {
    let model = plant3();
    let nominal = nominal3();
    let obs = Fasmdob::new(FasmdobGains::paper_table2())
        .unwrap()
        .with_acceleration(AccelerationSource::Estimated { cutoff_hz: 100.0 });
    let g = PaperGains::paper_table2();
    let law = fxt_control::controller::presets::nftsmc_law(&g.surface, &g.reaching).unwrap();
    let ctrl = fxt_control::ObserverBasedController::new(nominal, law, obs);
    let cutoff = match ctrl.acceleration_source() {
        Some(AccelerationSource::Estimated { cutoff_hz }) => cutoff_hz,
        other => panic!("{other:?}"),
    };
    let mut est = AccelerationEstimator::<3>::new(cutoff).unwrap();
    let (ts, sub) = (1e-3, 10);
    let h = ts / sub as f64;
    let mut q = q0_case1();
    let mut qd = paper::reference(0.0).qd;
    let mut x = ctrl.initial_state(&Measurement { t: 0.0, q, qd }, &paper::reference(0.0));
    let acc = |t: f64, q: &[f64; 3], qd: &[f64; 3], tau: &[f64; 3]| {
        let d = paper::external_disturbance(t);
        model
            .forward_dynamics(q, qd, &core::array::from_fn(|i| tau[i] + d[i]))
            .unwrap()
    };
    let mut worst = 0.0f64;
    let mut worst_t = 0.0f64;
    for k in 0..8000 {
        let t = k as f64 * ts;
        let m = Measurement { t, q, qd };
        let r = paper::reference(t);
        let tau = ctrl.torque(&m, &r, &x).unwrap();
        let qdd_est = est.update(&qd, if k == 0 { 0.0 } else { ts });
        ctrl.euler_update(&m, &r, &mut x, &tau, &qdd_est, ts)
            .unwrap();
        assert!(x.is_finite());
        for j in 0..sub {
            let tt = t + j as f64 * h;
            let add = |a: &[f64; 3], s: f64, b: &[f64; 3]| -> [f64; 3] {
                core::array::from_fn(|i| a[i] + s * b[i])
            };
            let a1 = acc(tt, &q, &qd, &tau);
            let v2 = add(&qd, 0.5 * h, &a1);
            let a2 = acc(tt + 0.5 * h, &add(&q, 0.5 * h, &qd), &v2, &tau);
            let v3 = add(&qd, 0.5 * h, &a2);
            let a3 = acc(tt + 0.5 * h, &add(&q, 0.5 * h, &v2), &v3, &tau);
            let v4 = add(&qd, h, &a3);
            let a4 = acc(tt + h, &add(&q, h, &v3), &v4, &tau);
            for i in 0..3 {
                q[i] += h / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                qd[i] += h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
            }
        }
        if t > 5.0 {
            let r = paper::reference(t + ts);
            for i in 0..3 {
                worst = worst.max((q[i] - r.q[i]).abs());
            }
            worst_t = worst_t.max((x.observer.t_hat[0]).abs());
        }
    }
    eprintln!("sampled: worst late error {worst}, |T̂₀| ≤ {worst_t}");
    assert!(worst < 1e-3, "worst late error {worst}");
}
