//! Quick per-call timings of a model's generated functions (`verify bench`).
//!
//! These are for the command line; the figures quoted in `docs/benchmarks.md` come
//! from the criterion benchmarks (`tests/benches/dynamics.rs`, `verify/benches/`). Each function is called on a fixed set of
//! pseudo-random states so that neither the branch predictor nor the compiler can
//! specialise on one input; the result is the median over batches.

use fxt_control::Dynamics;
use serde::Serialize;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// Nanoseconds per call for each generated function.
#[derive(Clone, Debug, Serialize)]
pub struct Timings {
    pub mass_matrix: f64,
    pub coriolis_matrix: f64,
    /// `mass_and_coriolis`: H and C computed together.
    pub mass_and_coriolis: f64,
    /// `mass_and_bias`: H and the bias C q̇ + g computed together.
    pub mass_and_bias: f64,
    pub gravity_torque: f64,
    pub inverse_dynamics: f64,
    pub forward_dynamics: f64,
}

/// Deterministic states in [−π, π] (positions) and [−1, 1] (rates).
pub fn sample_states<const N: usize>(count: usize, seed: u64) -> Vec<([f64; N], [f64; N])> {
    let mut s = seed | 1;
    let mut next = move || {
        // xorshift64*
        s ^= s >> 12;
        s ^= s << 25;
        s ^= s >> 27;
        (s.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            let mut q = [0.0; N];
            let mut qd = [0.0; N];
            for i in 0..N {
                q[i] = (2.0 * next() - 1.0) * std::f64::consts::PI;
                qd[i] = 2.0 * next() - 1.0;
            }
            (q, qd)
        })
        .collect()
}

fn time_per_call(budget: Duration, mut f: impl FnMut(usize)) -> f64 {
    // Calibrate a batch of ~5 ms, then take the median of batches.
    let mut batch = 64usize;
    loop {
        let t = Instant::now();
        for i in 0..batch {
            f(i);
        }
        if t.elapsed() > Duration::from_millis(5) || batch > 1 << 26 {
            break;
        }
        batch *= 2;
    }
    let mut samples = Vec::new();
    let start = Instant::now();
    while start.elapsed() < budget || samples.len() < 5 {
        let t = Instant::now();
        for i in 0..batch {
            f(i);
        }
        samples.push(t.elapsed().as_secs_f64() * 1e9 / batch as f64);
    }
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// Time every function of `model`, spending about `budget` on each.
pub fn time_model<M: Dynamics<N>, const N: usize>(model: &M, budget: Duration) -> Timings {
    let states = sample_states::<N>(64, 0x5eed);
    let k = states.len();
    let tau = [0.1; N];
    Timings {
        mass_matrix: time_per_call(budget, |i| {
            black_box(model.mass_matrix(black_box(&states[i % k].0)));
        }),
        coriolis_matrix: time_per_call(budget, |i| {
            let (q, qd) = &states[i % k];
            black_box(model.coriolis_matrix(black_box(q), black_box(qd)));
        }),
        mass_and_coriolis: time_per_call(budget, |i| {
            let (q, qd) = &states[i % k];
            black_box(model.mass_and_coriolis(black_box(q), black_box(qd)));
        }),
        mass_and_bias: time_per_call(budget, |i| {
            let (q, qd) = &states[i % k];
            black_box(model.mass_and_bias(black_box(q), black_box(qd)));
        }),
        gravity_torque: time_per_call(budget, |i| {
            black_box(model.gravity_torque(black_box(&states[i % k].0)));
        }),
        inverse_dynamics: time_per_call(budget, |i| {
            let (q, qd) = &states[i % k];
            black_box(model.inverse_dynamics(black_box(q), black_box(qd), black_box(qd)));
        }),
        forward_dynamics: time_per_call(budget, |i| {
            let (q, qd) = &states[i % k];
            let _ = black_box(model.forward_dynamics(black_box(q), black_box(qd), black_box(&tau)));
        }),
    }
}
