//! Simulation speed (`docs/benchmarks.md`, "Simulation speed"):
//!
//! * `case1_30s_rk4_dt1e-4`: the paper's Case 1 — 30 s of simulated time, continuous RK4 at
//!   `dt = 1e-4` (300 000 steps, 1.2 M closed-loop evaluations), FASMDOB-NFTSMC with
//!   Table 2 gains on the constant-folded `paper_robot::Specialized` plant, nominal model
//!   `Scaled(Specialized, 0.8)`, metrics on, no time-series recording (what `verify
//!   reproduce` runs). Target ≤ 0.5 s.
//! * `controller_step`: one controller evaluation as the integrator does it at every stage,
//!   `torque` + `state_derivative` (which includes FASMDOB's `H₀⁻¹` solve), on states
//!   recorded from a Case 1 run.
//! * `closed_loop_stage`: the same plus the plant's forward dynamics, the reference (44)
//!   and the disturbance (45) — one RK4 stage.
//!
//! Run: `CARGO_TARGET_DIR=… cargo bench -p fxt-verify --bench sim`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fxt_control::controller::presets::fasmdob_nftsmc;
use fxt_control::paper::{self, PaperGains};
use fxt_control::{Controller, Dynamics, Measurement, Scaled};
use fxt_generated::paper_robot::Specialized;
use fxt_verify::sim::{simulate, ClosedLoop, InitialState, SimConfig};
use std::time::Duration;

fn q0_case1() -> [f64; 3] {
    let r = paper::reference(0.0);
    core::array::from_fn(|i| r.q[i] + paper::CASE1_INITIAL_ERROR[i])
}

fn bench(c: &mut Criterion) {
    let nominal = Scaled::new(Specialized, paper::NOMINAL_FACTOR).unwrap();
    let ctrl = fasmdob_nftsmc(nominal, &PaperGains::paper_table2()).unwrap();
    let reference = paper::reference;
    let disturbance = paper::external_disturbance;
    let cl = ClosedLoop {
        plant: &Specialized,
        nominal: &nominal,
        controller: &ctrl,
        reference: &reference,
        disturbance: &disturbance,
    };
    let init = InitialState {
        q: q0_case1(),
        qd: [0.0; 3],
    };
    let cfg = SimConfig {
        record_interval: None,
        ..SimConfig::default()
    };

    let mut g = c.benchmark_group("sim");
    g.sample_size(10).measurement_time(Duration::from_secs(12));
    g.bench_function("case1_30s_rk4_dt1e-4", |b| {
        b.iter(|| {
            let out = simulate(&cl, black_box(&init), &cfg).unwrap();
            black_box(out.metrics.mean_abs_error)
        })
    });
    g.finish();

    // States along a Case 1 run (transient and steady state) for the per-step benchmarks.
    let rec_cfg = SimConfig {
        duration: 12.0,
        record_interval: Some(0.19),
        ..SimConfig::default()
    };
    let out = simulate(&cl, &init, &rec_cfg).unwrap();
    let mut states = Vec::new();
    {
        // Re-run to collect controller states at the recorded times.
        let m0 = Measurement {
            t: 0.0,
            q: init.q,
            qd: init.qd,
        };
        let x0 = ctrl.initial_state(&m0, &reference(0.0));
        for r in &out.records {
            let mut x = x0;
            if let Some(th) = r.diag.t_hat {
                x.observer.t_hat = th;
            }
            if let Some(ch) = r.diag.chi_hat {
                x.observer.chi_hat = ch;
            }
            if let Some(eh) = r.diag.e_hat {
                x.observer.phi = core::array::from_fn(|i| r.qd[i] + eh[i]);
            }
            states.push((
                Measurement {
                    t: r.t,
                    q: r.q,
                    qd: r.qd,
                },
                x,
                r.qdd,
            ));
        }
    }
    let mut g = c.benchmark_group("step");
    g.sample_size(50);
    let mut k = 0;
    g.bench_function("controller_step", |b| {
        b.iter(|| {
            let (m, x, qdd) = &states[k % states.len()];
            k += 1;
            let r = reference(m.t);
            let tau = ctrl.torque(black_box(m), &r, x).unwrap();
            black_box(ctrl.state_derivative(m, &r, x, &tau, qdd).unwrap())
        })
    });
    let mut k = 0;
    g.bench_function("closed_loop_stage", |b| {
        b.iter(|| {
            let (m, x, _) = &states[k % states.len()];
            k += 1;
            let r = reference(m.t);
            let tau = ctrl.torque(black_box(m), &r, x).unwrap();
            let d = disturbance(m.t);
            let u: [f64; 3] = core::array::from_fn(|i| tau[i] + d[i]);
            let qdd = Specialized.forward_dynamics(&m.q, &m.qd, &u).unwrap();
            black_box(ctrl.state_derivative(m, &r, x, &tau, &qdd).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
