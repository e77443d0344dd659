//! The run monitor: metrics, recording, and the checks that stop a run.

use super::*;

/// The run's bookkeeping: metrics, recording, and the checks that stop it.
pub(super) struct Monitor<'c, 'a, const N: usize, P, NM, C: Controller<N>, R, D> {
    pub(super) cl: &'c ClosedLoop<'a, P, NM, C, R, D>,
    pub(super) cfg: &'c SimConfig,
    pub(super) acc: MetricsAccumulator<N>,
    pub(super) records: Vec<Record<N>>,
    pub(super) next_record: f64,
    pub(super) t_hat_idx: Option<[usize; N]>,
}

impl<'c, 'a, const N: usize, P, NM, C, R, D> Monitor<'c, 'a, N, P, NM, C, R, D>
where
    P: Dynamics<N>,
    NM: Dynamics<N>,
    C: Controller<N>,
    R: Fn(f64) -> Reference<N>,
    D: Fn(f64) -> [f64; N],
{
    /// A checkpoint at fine-grid index `k` and state `y`, to roll coarse steps back to.
    pub(super) fn checkpoint(&self, k: usize, y: SimState<N, C::State>) -> Checkpoint<N, C::State> {
        Checkpoint {
            k,
            y,
            acc: self.acc.clone(),
            records: self.records.len(),
            next_record: self.next_record,
        }
    }

    /// Rolls the bookkeeping back to checkpoint `c`; returns its grid index and state.
    pub(super) fn restore(&mut self, c: Checkpoint<N, C::State>) -> (usize, SimState<N, C::State>) {
        (self.acc, self.next_record) = (c.acc, c.next_record);
        self.records.truncate(c.records);
        (c.k, c.y)
    }

    pub(super) fn new(cl: &'c ClosedLoop<'a, P, NM, C, R, D>, cfg: &'c SimConfig) -> Self {
        let cap = cfg
            .record_interval
            .map(|r| {
                ((cfg.duration / r) as usize)
                    .saturating_add(2)
                    .min(10_000_000)
            })
            .unwrap_or(0);
        Self {
            cl,
            cfg,
            acc: MetricsAccumulator::with_probe(cfg.windows, cfg.probe.clone()),
            records: Vec::with_capacity(cap),
            next_record: 0.0,
            t_hat_idx: t_hat_indices::<N, C::State>(),
        }
    }

    /// The run's output, ending in state `y`.
    pub(super) fn finish<X>(self, stats: RunStats, y: &SimState<N, X>) -> SimOutput<N> {
        SimOutput {
            metrics: self.acc.finish(),
            records: self.records,
            stats,
            final_state: (y.q, y.qd),
        }
    }

    /// Observes the sample `(t, q, q̇, x)` with applied torque `τ` and plant `q̈`,
    /// weighted by the following step `w`.
    #[inline]
    pub(super) fn sample(
        &mut self,
        t: f64,
        q: &[f64; N],
        qd: &[f64; N],
        x: &C::State,
        st: &Stage<N>,
        w: f64,
    ) -> Result<(), SimError> {
        let (tau, tau_cmd) = (&st.tau, &st.tau_cmd);
        if let Some((i, v)) = tau_cmd
            .iter()
            .enumerate()
            .find(|(_, v)| v.is_nan() || v.abs() > self.cfg.bounds.max_abs_tau)
        {
            return Err(SimError::Diverged {
                at: StateReport::boxed(t, q, qd, Some(tau_cmd)),
                failed_at: t,
                reason: format!(
                    "|tau[{i}]| = {v:e} exceeds max_abs_tau = {:e}",
                    self.cfg.bounds.max_abs_tau
                ),
            });
        }
        let f0 = self
            .cl
            .nominal
            .forward_dynamics(q, qd, tau)
            .map_err(|source| SimError::NominalSingular {
                at: StateReport::boxed(t, q, qd, Some(tau)),
                source,
            })?;
        let mut t_true = [0.0; N];
        for i in 0..N {
            t_true[i] = st.qdd[i] - f0[i];
        }
        let r = st.reference;
        let mut e = [0.0; N];
        for i in 0..N {
            e[i] = q[i] - r.q[i];
        }
        let est = self.t_hat_idx.map(|idx| {
            let mut v = [0.0; N];
            for i in 0..N {
                v[i] = t_true[i] - x.get(idx[i]);
            }
            v
        });
        self.acc.push(t, &e, tau_cmd, est.as_ref(), w);
        self.acc.push_saturation(t, tau_cmd, tau, w);
        if self.acc.probe_wants_s() {
            let m = Measurement { t, q: *q, qd: *qd };
            let s = self.cl.controller.sliding_variable(&m, &r, x);
            let sample = metrics::ProbeSample {
                e: &e,
                tau,
                t_true: &t_true,
                est_err: est.as_ref(),
                s: s.as_ref(),
            };
            self.acc.push_probe(t, &sample, w);
        }
        if let Some(interval) = self.cfg.record_interval {
            if t >= self.next_record - 1e-9 * interval {
                let m = Measurement { t, q: *q, qd: *qd };
                self.records.push(Record {
                    t,
                    q: *q,
                    qd: *qd,
                    reference: r,
                    tau: *tau,
                    d: (self.cl.disturbance)(t),
                    qdd: st.qdd,
                    t_true,
                    diag: self.cl.controller.diagnostics(&m, &r, x),
                });
                self.next_record = ((t / interval + 1e-9).floor() + 1.0) * interval;
            }
        }
        Ok(())
    }

    /// The state `(q, q̇, x)` at time `t`, after a step from `before` (time, `q`, `q̇`:
    /// the last state that passed), must be finite and bounded. The error reports
    /// `before` as the last finite state, `t` as the time of failure, and the coordinate
    /// and value that failed.
    #[inline]
    pub(super) fn check(
        &self,
        before: (f64, &[f64; N], &[f64; N]),
        t: f64,
        q: &[f64; N],
        qd: &[f64; N],
        x: Option<&C::State>,
    ) -> Result<(), SimError> {
        let b = &self.cfg.bounds;
        let fail = |reason: String| {
            Err(SimError::Diverged {
                at: StateReport::boxed(before.0, before.1, before.2, None),
                failed_at: t,
                reason,
            })
        };
        for i in 0..N {
            if q[i].is_nan() || q[i].abs() > b.max_abs_q {
                return fail(format!(
                    "|q[{i}]| = {:e} exceeds max_abs_q = {:e} (or is NaN)",
                    q[i], b.max_abs_q
                ));
            }
            if qd[i].is_nan() || qd[i].abs() > b.max_abs_qd {
                return fail(format!(
                    "|qd[{i}]| = {:e} exceeds max_abs_qd = {:e} (or is NaN)",
                    qd[i], b.max_abs_qd
                ));
            }
        }
        if let Some(x) = x {
            if !x.is_finite() {
                if let Some((i, v)) = x.first_non_finite() {
                    let l = C::State::label(i);
                    return fail(format!(
                        "controller state {}[{}] is not finite ({v})",
                        l.name, l.index
                    ));
                }
            }
        }
        Ok(())
    }
}
