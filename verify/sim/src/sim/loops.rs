//! The integration loops: continuous RK4 (with coarse steps once settled), continuous
//! DOPRI5, and sampled control with the plant integrated under a held torque.

use super::*;

/// The integration loops, with the bounds of [`simulate`] stated once.
impl<const N: usize, P, NM, C, R, D> ClosedLoop<'_, P, NM, C, R, D>
where
    P: Dynamics<N>,
    NM: Dynamics<N>,
    C: Controller<N>,
    R: Fn(f64) -> Reference<N>,
    D: Fn(f64) -> [f64; N],
{
    /// The controller's torque at `m` (a failure is reported with the state).
    #[inline]
    fn torque(
        &self,
        m: &Measurement<N>,
        r: &Reference<N>,
        x: &C::State,
    ) -> Result<[f64; N], SimError> {
        self.controller
            .torque(m, r, x)
            .map_err(|source| SimError::Control {
                at: StateReport::boxed(m.t, &m.q, &m.qd, None),
                source,
            })
    }

    /// The plant's `q̈` under `τ + d` (a singular plant is reported with the state).
    #[inline]
    fn plant_acceleration(
        &self,
        t: f64,
        q: &[f64; N],
        qd: &[f64; N],
        tau: &[f64; N],
        d: &[f64; N],
    ) -> Result<[f64; N], SimError> {
        let u: [f64; N] = core::array::from_fn(|i| tau[i] + d[i]);
        self.plant
            .forward_dynamics(q, qd, &u)
            .map_err(|source| SimError::PlantSingular {
                at: StateReport::boxed(t, q, qd, Some(tau)),
                source,
            })
    }

    /// Controller torque, plant acceleration (under `sat(τ)`) and controller-state
    /// derivative (fed the applied torque) at `(t, y)`.
    #[inline]
    fn rhs(
        &self,
        sig: &mut Signals<N>,
        act: &Actuation<N>,
        t: f64,
        y: &SimState<N, C::State>,
    ) -> Result<(SimState<N, C::State>, Stage<N>), SimError> {
        let m = Measurement {
            t,
            q: y.q,
            qd: y.qd,
        };
        let (r, d) = sig.at(t, self.reference, self.disturbance);
        let tau_cmd = self.torque(&m, &r, &y.x)?;
        let tau = act.saturate(&tau_cmd);
        let qdd = self.plant_acceleration(t, &y.q, &y.qd, &tau, &d)?;
        let dx = self
            .controller
            .state_derivative(&m, &r, &y.x, &tau, &qdd)
            .map_err(|source| SimError::Control {
                at: StateReport::boxed(t, &y.q, &y.qd, Some(&tau)),
                source,
            })?;
        Ok((
            SimState {
                q: y.qd,
                qd: qdd,
                x: dx,
            },
            Stage {
                reference: r,
                tau,
                tau_cmd,
                qdd,
            },
        ))
    }

    pub(super) fn continuous_rk4(
        &self,
        init: &InitialState<N>,
        cfg: &SimConfig,
        dt: f64,
    ) -> Result<SimOutput<N>, SimError> {
        let mut mon = Monitor::new(self, cfg);
        let act = Actuation::<N>::new(cfg)?;
        let mut y = initial_sim_state(self.controller, init, &(self.reference)(0.0));
        let fine_steps = (cfg.duration / dt).round().max(1.0) as usize;
        let mut evals = 0usize;
        let mut steps = 0usize;
        let mut sig = Signals::new();
        let mut k = 0usize; // position on the fine grid t = k·dt
        let mut stride = CoarseStride::for_grid(cfg, dt);
        let mut checkpoint: Option<Checkpoint<N, C::State>> = None;
        loop {
            let t = k as f64 * dt;
            if k >= fine_steps {
                // The end state, sampled here so that a limit it crosses still rolls the
                // coarse steps back.
                let (_, st) = self.rhs(&mut sig, &act, t, &y)?;
                mon.sample(t, &y.q, &y.qd, &y.x, &st, 0.0)?;
            }
            let coarse_ok = mon.acc.probe_coarse_ok();
            if !coarse_ok {
                if let Some(c) = checkpoint.take() {
                    stride.rolled_back(c.k, k);
                    (k, y) = mon.restore(c);
                    continue;
                }
            }
            if k >= fine_steps {
                break;
            }
            let coarse = coarse_ok && stride.coarse();
            if coarse && checkpoint.is_none() {
                checkpoint = Some(mon.checkpoint(k, y));
            }
            // Coarse steps are whole multiples of dt, so the grid stays k·dt and stage 4
            // lands on the next grid time exactly (h = t_next − t). They go on to the first
            // coarse grid time at or after the horizon (less than `settled_dt` past it): a
            // shorter last step changes the discretised sliding mode's chattering, which
            // shows as a jump of `T` at the end of every run ([`CoarseStride`]).
            let n = if coarse { stride.current() } else { 1 };
            let t_next = (k + n) as f64 * dt;
            let h = t_next - t;
            let (k1, st) = self.rhs(&mut sig, &act, t, &y)?;
            mon.sample(t, &y.q, &y.qd, &y.x, &st, h)?;
            let mut f = |t: f64, y: &SimState<N, C::State>| {
                evals += 1;
                self.rhs(&mut sig, &act, t, y).map(|(dy, _)| dy)
            };
            let before = y;
            y = match rk4_step(&mut f, t, &y, &k1, h) {
                Ok(y) => y,
                // A coarse step that fails (non-finite state) is rolled back like an exit.
                Err(_) if coarse => {
                    mon.acc.mark_outside();
                    continue;
                }
                Err(e) => {
                    return Err(e.within_step(StateReport::new(t, &before.q, &before.qd, None)))
                }
            };
            match mon.check((t, &before.q, &before.qd), t_next, &y.q, &y.qd, Some(&y.x)) {
                Err(_) if coarse => {
                    mon.acc.mark_outside();
                    continue;
                }
                r => r?,
            }
            k += n;
            steps += 1;
            stride.advanced(n, k, mon.acc.probe_coarse_ok());
        }
        let stats = RunStats {
            steps,
            rhs_evaluations: evals + steps + 1,
            coarse_from: checkpoint.map(|c| c.k as f64 * dt),
            ..RunStats::default()
        };
        Ok(mon.finish(stats, &y))
    }

    pub(super) fn continuous_dopri5(
        &self,
        init: &InitialState<N>,
        cfg: &SimConfig,
        o: &Dopri5Options,
    ) -> Result<SimOutput<N>, SimError> {
        let mut mon = Monitor::new(self, cfg);
        let act = Actuation::<N>::new(cfg)?;
        let mut y = initial_sim_state(self.controller, init, &(self.reference)(0.0));
        let t_end = cfg.duration;
        let evals = Cell::new(0usize);
        // Side outputs (reference, τ, q̈) of the most recent right-hand-side evaluation:
        // after a trial step that is the FSAL stage at (t + h, y₅).
        let last: Cell<Option<Stage<N>>> = Cell::new(None);
        let mut sig = Signals::new();
        let (mut k1, mut st) = self.rhs(&mut sig, &act, 0.0, &y)?;
        let mut f = |t: f64, y: &SimState<N, C::State>| {
            evals.set(evals.get() + 1);
            self.rhs(&mut sig, &act, t, y).map(|(dy, st)| {
                last.set(Some(st));
                dy
            })
        };
        let mut t = 0.0;
        let mut h = o.h_init.min(o.h_max);
        let mut err_prev = 1.0;
        let mut stats = Dopri5Stats::default();
        while t < t_end * (1.0 - 1e-12) {
            let remaining = t_end - t;
            let at_min = h <= o.h_min;
            let step = if h >= remaining {
                remaining
            } else {
                h.max(o.h_min).min(remaining)
            };
            match dopri5_trial(&mut f, t, &y, &k1, step, o) {
                Ok(trial) if trial.err <= 1.0 || step <= o.h_min || remaining <= o.h_min => {
                    if trial.err > 1.0 {
                        stats.forced += 1;
                    }
                    mon.sample(t, &y.q, &y.qd, &y.x, &st, step)?;
                    let Some(next) = last.take() else {
                        return Err(SimError::Config("internal: FSAL stage missing".into()));
                    };
                    let (t0, before) = (t, y);
                    t = if step == remaining { t_end } else { t + step };
                    y = trial.y;
                    k1 = trial.k7;
                    st = next;
                    mon.check((t0, &before.q, &before.qd), t, &y.q, &y.qd, Some(&y.x))?;
                    stats.accepted += 1;
                    h = next_step(step, trial.err.clamp(1e-10, 1.0), err_prev, true).min(o.h_max);
                    if trial.err > 1.0 {
                        h = o.h_min;
                    }
                    err_prev = trial.err.max(1e-4);
                }
                Ok(trial) => {
                    stats.rejected += 1;
                    h = next_step(step, trial.err, err_prev, false).max(o.h_min);
                }
                // A failing stage inside a trial step: retry smaller unless already at h_min.
                Err(e) if !at_min && step > o.h_min && matches!(e, SimError::Control { .. }) => {
                    stats.rejected += 1;
                    h = (0.2 * step).max(o.h_min);
                }
                Err(e) => return Err(e.within_step(StateReport::new(t, &y.q, &y.qd, None))),
            }
        }
        mon.sample(t, &y.q, &y.qd, &y.x, &st, 0.0)?;
        Ok(mon.finish(
            RunStats {
                steps: stats.accepted,
                rejected: stats.rejected,
                forced: stats.forced,
                rhs_evaluations: evals.get() + 1,
                ..RunStats::default()
            },
            &y,
        ))
    }

    pub(super) fn sampled(
        &self,
        init: &InitialState<N>,
        cfg: &SimConfig,
        rate_hz: f64,
    ) -> Result<SimOutput<N>, SimError> {
        let ctrl = self.controller;
        let mut mon = Monitor::new(self, cfg);
        let mut act = Actuation::<N>::new(cfg)?;
        let ts = 1.0 / rate_hz;
        let samples = (cfg.duration * rate_hz).round().max(1.0) as usize;
        let source = ctrl.acceleration_source();
        let mut estimator = acceleration_estimator::<N>(source)?;
        let mut y = initial_sim_state(ctrl, init, &(self.reference)(0.0));
        let mut hold = PlantHold {
            evals: 0,
            stats: RunStats::default(),
            dopri: Dopri5Stats::default(),
            h_adapt: match cfg.integrator {
                Integrator::Dopri5(o) => o.h_init.min(o.h_max),
                Integrator::Rk4 { dt } => dt,
            },
        };
        for k in 0..=samples {
            let t = k as f64 * ts;
            let m = act.measure(&Measurement {
                t,
                q: y.q,
                qd: y.qd,
            });
            let r = (self.reference)(t);
            let d = (self.disturbance)(t);
            let tau_cmd = self.torque(&m, &r, &y.x)?;
            let tau = act.hold(&tau_cmd, ts);
            let qdd_plant = self.plant_acceleration(t, &y.q, &y.qd, &tau, &d)?;
            let st = Stage {
                reference: r,
                tau,
                tau_cmd,
                qdd: qdd_plant,
            };
            let w = if k == samples { 0.0 } else { ts };
            mon.sample(t, &y.q, &y.qd, &y.x, &st, w)?;
            if k == samples {
                break;
            }
            let qdd_obs = match (&mut estimator, source) {
                (Some(est), _) => est.update(&m.qd, ts),
                (None, Some(AccelerationSource::Plant)) => qdd_plant,
                _ => [0.0; N],
            };
            ctrl.euler_update(&m, &r, &mut y.x, &tau, &qdd_obs, ts)
                .map_err(|source| SimError::Control {
                    at: StateReport::boxed(t, &y.q, &y.qd, Some(&tau)),
                    source,
                })?;
            // Plant alone over [t, t + ts] with τ held.
            let p = SimState {
                q: y.q,
                qd: y.qd,
                x: NoState,
            };
            let held = match cfg.integrator {
                Integrator::Rk4 { dt } => self.hold_rk4(&mut hold, p, &tau, t, ts, dt),
                Integrator::Dopri5(o) => {
                    self.hold_dopri5(&mut hold, p, &tau, t, (k + 1) as f64 * ts, ts, &o)
                }
            };
            let p = held.map_err(|e| e.within_step(StateReport::new(t, &m.q, &m.qd, None)))?;
            y.q = p.q;
            y.qd = p.qd;
            mon.check(
                (t, &m.q, &m.qd),
                (k + 1) as f64 * ts,
                &y.q,
                &y.qd,
                Some(&y.x),
            )?;
            hold.stats.control_samples += 1;
        }
        let mut stats = hold.stats;
        stats.rejected = hold.dopri.rejected;
        stats.forced = hold.dopri.forced;
        stats.rhs_evaluations = hold.evals;
        Ok(mon.finish(stats, &y))
    }

    /// The plant's state derivative with `tau` held (no controller state).
    #[inline]
    fn held_plant(
        &self,
        t: f64,
        p: &SimState<N, NoState>,
        tau: &[f64; N],
    ) -> Result<SimState<N, NoState>, SimError> {
        let d = (self.disturbance)(t);
        self.plant_acceleration(t, &p.q, &p.qd, tau, &d)
            .map(|qdd| SimState {
                q: p.qd,
                qd: qdd,
                x: NoState,
            })
    }

    /// The plant alone over `[t, t + ts]` with `tau` held, in fixed RK4 steps `dt`.
    fn hold_rk4(
        &self,
        hold: &mut PlantHold,
        mut p: SimState<N, NoState>,
        tau: &[f64; N],
        t: f64,
        ts: f64,
        dt: f64,
    ) -> Result<SimState<N, NoState>, SimError> {
        let mut f = |t: f64, p: &SimState<N, NoState>| {
            hold.evals += 1;
            self.held_plant(t, p, tau)
        };
        let n = (ts / dt).round() as usize;
        for j in 0..n {
            let tj = t + j as f64 * dt;
            let k1 = f(tj, &p)?;
            p = rk4_step(&mut f, tj, &p, &k1, dt)?;
            hold.stats.steps += 1;
        }
        Ok(p)
    }

    /// The plant alone over `[t, t1]` with `tau` held, by adaptive Dormand–Prince steps
    /// whose size carries over between sample intervals (`hold.h_adapt`).
    #[allow(clippy::too_many_arguments)]
    fn hold_dopri5(
        &self,
        hold: &mut PlantHold,
        mut p: SimState<N, NoState>,
        tau: &[f64; N],
        t: f64,
        t1: f64,
        ts: f64,
        o: &Dopri5Options,
    ) -> Result<SimState<N, NoState>, SimError> {
        let mut f = |t: f64, p: &SimState<N, NoState>| {
            hold.evals += 1;
            self.held_plant(t, p, tau)
        };
        let mut tt = t;
        let mut k1 = f(tt, &p)?;
        let mut err_prev = 1.0;
        while tt < t1 - 1e-12 * ts {
            let step = hold.h_adapt.max(o.h_min).min(t1 - tt);
            let trial = dopri5_trial(&mut f, tt, &p, &k1, step, o)?;
            if trial.err <= 1.0 || step <= o.h_min {
                if trial.err > 1.0 {
                    hold.dopri.forced += 1;
                }
                tt = if step >= t1 - tt { t1 } else { tt + step };
                p = trial.y;
                k1 = trial.k7;
                hold.dopri.accepted += 1;
                // Keep the controller's step for the next interval unless the
                // interval end truncated it.
                if step == hold.h_adapt.max(o.h_min) || trial.err > 0.5 {
                    hold.h_adapt =
                        next_step(step, trial.err.max(1e-10), err_prev, true).min(o.h_max);
                }
                err_prev = trial.err.max(1e-4);
            } else {
                hold.dopri.rejected += 1;
                hold.h_adapt = next_step(step, trial.err, err_prev, false).max(o.h_min);
            }
        }
        hold.stats.steps = hold.dopri.accepted;
        Ok(p)
    }
}

/// Counters and carried step size of a sampled run's plant integration.
struct PlantHold {
    /// Right-hand-side evaluations.
    evals: usize,
    /// The run's counters (steps, control samples).
    stats: RunStats,
    /// Adaptive-step counters.
    dopri: Dopri5Stats,
    /// The adaptive step carried to the next sample interval.
    h_adapt: f64,
}

/// The acceleration estimator a controller asks for, if any.
fn acceleration_estimator<const N: usize>(
    source: Option<AccelerationSource>,
) -> Result<Option<AccelerationEstimator<N>>, SimError> {
    Ok(match source {
        Some(AccelerationSource::Estimated { cutoff_hz }) => Some(
            AccelerationEstimator::<N>::new(cutoff_hz)
                .map_err(|e| SimError::Config(format!("acceleration estimator: {e}")))?,
        ),
        _ => None,
    })
}

pub(super) fn initial_sim_state<const N: usize, C: Controller<N>>(
    ctrl: &C,
    init: &InitialState<N>,
    r0: &Reference<N>,
) -> SimState<N, C::State> {
    let m0 = Measurement {
        t: 0.0,
        q: init.q,
        qd: init.qd,
    };
    SimState {
        q: init.q,
        qd: init.qd,
        x: ctrl.initial_state(&m0, r0),
    }
}
