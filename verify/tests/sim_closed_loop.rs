//! The simulator: RK4 order and DOPRI5 accuracy on a closed loop with a known solution,
//! divergence and singular inertias reported as errors (not panics), the exact lumped
//! disturbance, and a short closed-loop run on the generated paper robot.

use fxt_control::controller::presets::fasmdob_nftsmc;
use fxt_control::paper::{self, PaperGains};
use fxt_control::{
    ControlError, Controller, Diagnostics, Dynamics, Measurement, Reference, Scaled, StateLabel,
    StateVector,
};
use fxt_generated::paper_robot::{Model, Params, Specialized};
use fxt_verify::sim::{
    simulate, ClosedLoop, ControlMode, Dopri5Options, InitialState, Integrator, SimConfig, SimError,
};

/// Unit mass on a line: `q̈ = τ + d`.
struct UnitMass;

impl Dynamics<1> for UnitMass {
    fn coordinates(&self) -> [&'static str; 1] {
        ["x"]
    }
    fn mass_matrix(&self, _q: &[f64; 1]) -> [[f64; 1]; 1] {
        [[1.0]]
    }
    fn coriolis_matrix(&self, _q: &[f64; 1], _qd: &[f64; 1]) -> [[f64; 1]; 1] {
        [[0.0]]
    }
    fn gravity_torque(&self, _q: &[f64; 1]) -> [f64; 1] {
        [0.0]
    }
    fn inverse_dynamics(&self, _q: &[f64; 1], _qd: &[f64; 1], qdd: &[f64; 1]) -> [f64; 1] {
        *qdd
    }
    fn forward_dynamics(
        &self,
        _q: &[f64; 1],
        _qd: &[f64; 1],
        tau: &[f64; 1],
    ) -> Result<[f64; 1], fxt_control::SingularInertia> {
        Ok(*tau)
    }
}

/// One integrator state `z`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Z([f64; 1]);

impl StateVector for Z {
    const LEN: usize = 1;
    fn zero() -> Self {
        Z([0.0])
    }
    fn axpy(&mut self, a: f64, x: &Self) {
        self.0[0] += a * x.0[0];
    }
    fn get(&self, i: usize) -> f64 {
        self.0[i]
    }
    fn get_mut(&mut self, i: usize) -> &mut f64 {
        &mut self.0[i]
    }
    fn label(i: usize) -> StateLabel {
        StateLabel {
            name: "z",
            index: i,
        }
    }
}

/// `τ = −q` (a unit spring) and `ż = q`: with `q(0) = 1`, `q̇(0) = 0` the closed loop is
/// `q = cos t`, `z = sin t`.
struct Spring;

impl Controller<1> for Spring {
    type State = Z;
    fn initial_state(&self, _m: &Measurement<1>, _r: &Reference<1>) -> Z {
        Z([0.0])
    }
    fn torque(
        &self,
        m: &Measurement<1>,
        _r: &Reference<1>,
        _x: &Z,
    ) -> Result<[f64; 1], ControlError> {
        Ok([-m.q[0]])
    }
    fn state_derivative(
        &self,
        m: &Measurement<1>,
        _r: &Reference<1>,
        _x: &Z,
        _tau: &[f64; 1],
        _qdd: &[f64; 1],
    ) -> Result<Z, ControlError> {
        Ok(Z([m.q[0]]))
    }
    fn diagnostics(&self, m: &Measurement<1>, _r: &Reference<1>, _x: &Z) -> Diagnostics<1> {
        Diagnostics::new(m.q, m.qd)
    }
}

fn spring_final(integrator: Integrator, mode: ControlMode, duration: f64) -> ([f64; 1], [f64; 1]) {
    let reference = |_t: f64| Reference::hold([0.0]);
    let disturbance = |_t: f64| [0.0];
    let cl = ClosedLoop {
        plant: &UnitMass,
        nominal: &UnitMass,
        controller: &Spring,
        reference: &reference,
        disturbance: &disturbance,
    };
    let cfg = SimConfig {
        duration,
        integrator,
        mode,
        record_interval: None,
        ..SimConfig::default()
    };
    let out = simulate(
        &cl,
        &InitialState {
            q: [1.0],
            qd: [0.0],
        },
        &cfg,
    )
    .unwrap();
    out.final_state
}

#[test]
fn rk4_closed_loop_is_fourth_order() {
    let err = |dt: f64| {
        let (q, qd) = spring_final(Integrator::Rk4 { dt }, ControlMode::Continuous, 2.0);
        ((q[0] - 2.0f64.cos()).powi(2) + (qd[0] + 2.0f64.sin()).powi(2)).sqrt()
    };
    let (e1, e2, e3) = (err(0.1), err(0.05), err(0.025));
    let (o1, o2) = ((e1 / e2).log2(), (e2 / e3).log2());
    assert!(
        (o1 - 4.0).abs() < 0.15 && (o2 - 4.0).abs() < 0.15,
        "orders {o1}, {o2}"
    );
}

#[test]
fn dopri5_meets_its_tolerance_on_a_smooth_loop() {
    let opts = Dopri5Options {
        rtol: 1e-9,
        atol: 1e-12,
        ..Dopri5Options::default()
    };
    let (q, qd) = spring_final(Integrator::Dopri5(opts), ControlMode::Continuous, 5.0);
    assert!((q[0] - 5.0f64.cos()).abs() < 1e-7, "{q:?}");
    assert!((qd[0] + 5.0f64.sin()).abs() < 1e-7, "{qd:?}");
}

#[test]
fn sampled_mode_holds_the_torque() {
    // ZOH spring at 1 kHz: the held torque lags half a sample; the result is close to the
    // continuous solution (O(Ts)) but not equal to it.
    let (q, _) = spring_final(
        Integrator::Rk4 { dt: 1e-4 },
        ControlMode::Sampled { rate_hz: 1000.0 },
        2.0,
    );
    let err = (q[0] - 2.0f64.cos()).abs();
    assert!(err < 2e-3 && err > 1e-7, "{err}");
    // dt must divide the sample period.
    let reference = |_t: f64| Reference::hold([0.0]);
    let disturbance = |_t: f64| [0.0];
    let cl = ClosedLoop {
        plant: &UnitMass,
        nominal: &UnitMass,
        controller: &Spring,
        reference: &reference,
        disturbance: &disturbance,
    };
    let cfg = SimConfig {
        duration: 1.0,
        integrator: Integrator::Rk4 { dt: 3e-4 },
        mode: ControlMode::Sampled { rate_hz: 1000.0 },
        ..SimConfig::default()
    };
    let e = simulate(
        &cl,
        &InitialState {
            q: [1.0],
            qd: [0.0],
        },
        &cfg,
    )
    .unwrap_err();
    assert!(
        matches!(e, SimError::Config(_)) && e.to_string().contains("divide"),
        "{e}"
    );
}

fn q0_case1() -> [f64; 3] {
    let r = paper::reference(0.0);
    core::array::from_fn(|i| r.q[i] + paper::CASE1_INITIAL_ERROR[i])
}

#[test]
fn absurd_gains_diverge_with_a_report_not_a_panic() {
    let mut g = PaperGains::paper_table2();
    g.reaching.k4 = [1e9; 3]; // RK4 at dt = 1e-4 is unstable for this stiffness
    let nominal = Scaled::new(Specialized, 0.8).unwrap();
    let ctrl = fasmdob_nftsmc(nominal, &g).unwrap();
    let reference = paper::reference;
    let disturbance = paper::external_disturbance;
    let cl = ClosedLoop {
        plant: &Specialized,
        nominal: &nominal,
        controller: &ctrl,
        reference: &reference,
        disturbance: &disturbance,
    };
    let cfg = SimConfig {
        duration: 1.0,
        ..SimConfig::default()
    };
    let init = InitialState {
        q: q0_case1(),
        qd: [0.0; 3],
    };
    let e = simulate(&cl, &init, &cfg).unwrap_err();
    let t = e.time().expect("a run-time error has a time");
    assert!((0.0..0.01).contains(&t), "stopped at {t}: {e}");
    let msg = e.to_string();
    assert!(msg.contains("t = ") && msg.contains("q = ["), "{msg}");
    assert!(
        matches!(e, SimError::Diverged { .. } | SimError::Control { .. }),
        "{e:?}"
    );
}

#[test]
fn singular_nominal_and_plant_inertia_are_reported() {
    let bad = Params {
        link2_izz: -50.0,
        ..Params::default()
    };
    let reference = paper::reference;
    let disturbance = paper::external_disturbance;
    let init = InitialState {
        q: [0.0; 3],
        qd: [0.0; 3],
    };
    let cfg = SimConfig {
        duration: 0.1,
        ..SimConfig::default()
    };
    // Nominal model not positive definite: the observer's H0⁻¹ fails in the controller.
    let nominal = Model::new(bad.with_inertia_scaled(0.8)).unwrap();
    let ctrl = fasmdob_nftsmc(nominal.clone(), &PaperGains::paper_table2()).unwrap();
    let cl = ClosedLoop {
        plant: &Specialized,
        nominal: &nominal,
        controller: &ctrl,
        reference: &reference,
        disturbance: &disturbance,
    };
    let e = simulate(&cl, &init, &cfg).unwrap_err();
    assert!(
        matches!(
            e,
            SimError::Control {
                source: ControlError::SingularInertia(_),
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(e.time(), Some(0.0));
    assert!(e.to_string().contains("not positive definite"), "{e}");
    // Plant not positive definite.
    let plant = Model::new(bad).unwrap();
    let nominal = Scaled::new(Specialized, 0.8).unwrap();
    let ctrl = fasmdob_nftsmc(nominal, &PaperGains::paper_table2()).unwrap();
    let cl = ClosedLoop {
        plant: &plant,
        nominal: &nominal,
        controller: &ctrl,
        reference: &reference,
        disturbance: &disturbance,
    };
    let e = simulate(&cl, &init, &cfg).unwrap_err();
    assert!(matches!(e, SimError::PlantSingular { .. }), "{e:?}");
}

/// `T = H₀⁻¹(d − ΔH q̈ − ΔC q̇)` (7) from the matrices, against the simulator's `T`.
#[test]
fn lumped_disturbance_matches_definition() {
    let plant = Model::new(Params::default()).unwrap();
    let nominal = Model::new(Params::default().with_inertia_scaled(0.8)).unwrap();
    let ctrl = fasmdob_nftsmc(nominal.clone(), &PaperGains::paper_table2()).unwrap();
    let reference = paper::reference;
    let disturbance = paper::external_disturbance;
    let cl = ClosedLoop {
        plant: &plant,
        nominal: &nominal,
        controller: &ctrl,
        reference: &reference,
        disturbance: &disturbance,
    };
    let cfg = SimConfig {
        duration: 0.5,
        record_interval: Some(0.05),
        ..SimConfig::default()
    };
    let out = simulate(
        &cl,
        &InitialState {
            q: q0_case1(),
            qd: [0.0; 3],
        },
        &cfg,
    )
    .unwrap();
    assert!(out.records.len() >= 10);
    for r in &out.records {
        let (h, c) = plant.mass_and_coriolis(&r.q, &r.qd);
        let (h0, c0) = nominal.mass_and_coriolis(&r.q, &r.qd);
        let mut rhs = [0.0; 3];
        for i in 0..3 {
            rhs[i] = r.d[i];
            for j in 0..3 {
                rhs[i] -= (h[i][j] - h0[i][j]) * r.qdd[j] + (c[i][j] - c0[i][j]) * r.qd[j];
            }
        }
        let h0m = nalgebra::Matrix3::from_fn(|i, j| h0[i][j]);
        let t = h0m.lu().solve(&nalgebra::Vector3::from(rhs)).unwrap();
        for i in 0..3 {
            assert!(
                (t[i] - r.t_true[i]).abs() < 1e-9 * (1.0 + t[i].abs()),
                "t = {}: T[{i}] {} vs {}",
                r.t,
                t[i],
                r.t_true[i]
            );
        }
    }
}

#[test]
fn short_closed_loop_run_tracks_the_reference() {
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
    let cfg = SimConfig {
        duration: 4.0,
        record_interval: Some(0.01),
        ..SimConfig::default()
    };
    let out = simulate(
        &cl,
        &InitialState {
            q: q0_case1(),
            qd: [0.0; 3],
        },
        &cfg,
    )
    .unwrap();
    let m = &out.metrics;
    assert!(m.converged.iter().all(|&c| c), "{m:?}");
    assert!(
        m.convergence_time.iter().all(|&t| t > 1.0 && t < 3.5),
        "{m:?}"
    );
    let last = out.records.last().unwrap();
    for i in 0..3 {
        assert!((last.q[i] - paper::reference(last.t).q[i]).abs() < 1e-3);
        let th = last.diag.t_hat.unwrap()[i];
        assert!(
            (th - last.t_true[i]).abs() < 0.05,
            "T̂ {th} vs T {}",
            last.t_true[i]
        );
    }
    // The observer converged within the first 0.5 s (paper: 0.05–0.12 s).
    let oc = m.observer_convergence_time.as_ref().unwrap();
    assert!(oc.iter().all(|&t| t < 0.5), "{oc:?}");
}

/// `τ = −10 q` and `ż = τ`: the state integrates the torque the controller is told was
/// applied.
struct StiffSpring;

impl Controller<1> for StiffSpring {
    type State = Z;
    fn initial_state(&self, _m: &Measurement<1>, _r: &Reference<1>) -> Z {
        Z([0.0])
    }
    fn torque(
        &self,
        m: &Measurement<1>,
        _r: &Reference<1>,
        _x: &Z,
    ) -> Result<[f64; 1], ControlError> {
        Ok([-10.0 * m.q[0]])
    }
    fn state_derivative(
        &self,
        _m: &Measurement<1>,
        _r: &Reference<1>,
        _x: &Z,
        tau: &[f64; 1],
        _qdd: &[f64; 1],
    ) -> Result<Z, ControlError> {
        Ok(Z([tau[0]]))
    }
    /// `z` is reported as `s`, so that the test can read it.
    fn diagnostics(&self, m: &Measurement<1>, _r: &Reference<1>, x: &Z) -> Diagnostics<1> {
        Diagnostics {
            s: Some(x.0),
            ..Diagnostics::new(m.q, m.qd)
        }
    }
}

/// The actuator limit (docs/bounds.md, "Actuator limits"): with `τ̄ = 1` and `q(0) = 1`
/// the commanded `−10q` saturates for the whole 0.5 s, so the plant moves as
/// `q = 1 − t²/2`, the controller state integrates the *applied* torque (`z = −t`), and
/// the metrics report the commanded peak, a saturated fraction of 1 and the last
/// saturation at the end. Feeding the commanded torque to the state would give `z ≈ −4.4`.
#[test]
fn the_plant_and_the_controller_state_get_the_saturated_torque() {
    use fxt_verify::sim::Actuators;
    let reference = |_t: f64| Reference::hold([0.0]);
    let disturbance = |_t: f64| [0.0];
    let cl = ClosedLoop {
        plant: &UnitMass,
        nominal: &UnitMass,
        controller: &StiffSpring,
        reference: &reference,
        disturbance: &disturbance,
    };
    let cfg = SimConfig {
        duration: 0.5,
        integrator: Integrator::Rk4 { dt: 1e-3 },
        record_interval: Some(0.5),
        actuators: Actuators {
            torque_limit: vec![1.0],
            rate_limit: vec![],
        },
        ..SimConfig::default()
    };
    let init = InitialState {
        q: [1.0],
        qd: [0.0],
    };
    let out = simulate(&cl, &init, &cfg).unwrap();
    let (q, qd) = out.final_state;
    assert!((q[0] - 0.875).abs() < 1e-9, "q = {q:?}");
    assert!((qd[0] + 0.5).abs() < 1e-9, "qd = {qd:?}");
    let last = out.records.last().unwrap();
    assert!((last.tau[0] + 1.0).abs() < 1e-12, "applied {:?}", last.tau);
    let m = &out.metrics;
    assert!((m.max_abs_torque[0] - 10.0).abs() < 1e-12, "{m:?}");
    assert!((m.saturated_fraction[0] - 1.0).abs() < 1e-9, "{m:?}");
    assert!((m.last_saturation[0] - 0.5).abs() < 1e-9, "{m:?}");
    // The controller state: z(0.5) = −0.5 (applied), not ∫ −10 q dt ≈ −4.79.
    let z = last.diag.s.unwrap()[0];
    assert!(
        (last.t - 0.5).abs() < 1e-12 && (z + 0.5).abs() < 1e-9,
        "z = {z}"
    );
    // A rate limit outside sampled mode is refused.
    let bad = SimConfig {
        actuators: Actuators {
            torque_limit: vec![1.0],
            rate_limit: vec![5.0],
        },
        ..cfg
    };
    let e = simulate(&cl, &init, &bad).unwrap_err().to_string();
    assert!(e.contains("rate limit needs sampled mode"), "{e}");
}

/// A run that leaves the bounds inside a step stops with the time of that step's end,
/// the coordinate and its value, and the state at the step's start: the last one that
/// passed, every number finite (not the non-finite state after the step).
#[test]
fn divergence_reports_the_last_finite_state_and_the_time() {
    let mut g = PaperGains::paper_table2();
    g.reaching.k4 = [1e9; 3]; // RK4 at dt = 1e-4 is unstable for this stiffness
    let nominal = Scaled::new(Specialized, 0.8).unwrap();
    let ctrl = fasmdob_nftsmc(nominal, &g).unwrap();
    let (reference, disturbance) = (paper::reference, paper::external_disturbance);
    let cl = ClosedLoop {
        plant: &Specialized,
        nominal: &nominal,
        controller: &ctrl,
        reference: &reference,
        disturbance: &disturbance,
    };
    let mut cfg = SimConfig {
        duration: 1.0,
        ..SimConfig::default()
    };
    // Only the state's bounds stop the run: the torque may grow until the state overflows.
    cfg.bounds.max_abs_tau = 1e300;
    let init = InitialState {
        q: q0_case1(),
        qd: [0.0; 3],
    };
    let e = simulate(&cl, &init, &cfg).unwrap_err();
    let SimError::Diverged {
        at,
        failed_at,
        reason,
    } = &e
    else {
        panic!("expected a divergence, got {e:?}");
    };
    assert!(at.is_finite(), "{at:?}");
    assert!(at.t < *failed_at && *failed_at < 0.01, "{e}");
    let b = &cfg.bounds;
    assert!(at.q.iter().all(|q| q.abs() <= b.max_abs_q), "{at:?}");
    assert!(at.qd.iter().all(|v| v.abs() <= b.max_abs_qd), "{at:?}");
    assert!(
        reason.contains("q[") || reason.contains("qd[") || reason.contains("stage"),
        "{reason}"
    );
    assert_eq!(e.time(), Some(*failed_at));
    let msg = e.to_string();
    assert!(msg.contains("last finite state: t = "), "{msg}");
    assert!(
        !msg.contains("q = [NaN") && !msg.contains("qd = [NaN"),
        "{msg}"
    );
}
