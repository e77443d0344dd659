//! Recorded samples and their CSV form.

use fxt_control::{Diagnostics, Reference};
use std::io::{self, Write};

/// One recorded sample.
#[derive(Clone, Copy, Debug)]
pub struct Record<const N: usize> {
    /// Time (s).
    pub t: f64,
    /// Positions `q`.
    pub q: [f64; N],
    /// Velocities `q̇`.
    pub qd: [f64; N],
    /// Reference `q_d, q̇_d, q̈_d` (44).
    pub reference: Reference<N>,
    /// Applied torque `τ`.
    pub tau: [f64; N],
    /// External disturbance `d` (45).
    pub d: [f64; N],
    /// Plant acceleration `q̈`.
    pub qdd: [f64; N],
    /// Exact lumped disturbance `T` (7).
    pub t_true: [f64; N],
    /// Controller diagnostics (`e`, `s`, `T̂`, `χ̂` …).
    pub diag: Diagnostics<N>,
}

/// A named per-coordinate signal of a [`TimeSeries`].
#[derive(Clone, Debug, PartialEq)]
pub struct Signal {
    /// Column stem, e.g. `"tau"` (columns `tau_1 … tau_N`).
    pub name: &'static str,
    /// Description with unit, for plots.
    pub description: &'static str,
    /// `data[k * n + i]`: sample `k`, coordinate `i`.
    pub data: Vec<f64>,
}

/// Recorded samples as columns (the model size erased), for CSV and plots.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeSeries {
    /// Number of coordinates.
    pub n: usize,
    /// Coordinate names of the model.
    pub coordinates: Vec<String>,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Signals, in CSV column order.
    pub signals: Vec<Signal>,
}

impl TimeSeries {
    /// Columns from records. Optional diagnostics (`s`, `T̂`, `χ̂` …) are included when
    /// the controller provides them (decided on the first record).
    pub fn from_records<const N: usize>(records: &[Record<N>], coordinates: &[&str]) -> Self {
        let mut signals: Vec<Signal> = Vec::new();
        let mut add =
            |name: &'static str, description: &'static str, f: &dyn Fn(&Record<N>) -> [f64; N]| {
                let mut data = Vec::with_capacity(records.len() * N);
                for r in records {
                    data.extend_from_slice(&f(r));
                }
                signals.push(Signal {
                    name,
                    description,
                    data,
                });
            };
        add("q", "position q (rad)", &|r| r.q);
        add("qd", "velocity dq/dt (rad/s)", &|r| r.qd);
        add("q_ref", "reference q_d (rad)", &|r| r.reference.q);
        add("qd_ref", "reference dq_d/dt (rad/s)", &|r| r.reference.qd);
        add("e", "tracking error e = q - q_d (rad)", &|r| r.diag.e);
        add("ed", "velocity error (rad/s)", &|r| r.diag.ed);
        add("tau", "control torque tau (N m)", &|r| r.tau);
        add("d", "external disturbance d (N m)", &|r| r.d);
        add("qdd", "acceleration (rad/s^2)", &|r| r.qdd);
        add("T", "lumped disturbance T (rad/s^2)", &|r| r.t_true);
        let first = records.first().map(|r| r.diag);
        let has = |f: fn(&Diagnostics<N>) -> bool| first.as_ref().is_some_and(f);
        let nan = [f64::NAN; N];
        if has(|d| d.t_hat.is_some()) {
            add("T_hat", "disturbance estimate T_hat (rad/s^2)", &|r| {
                r.diag.t_hat.unwrap_or(nan)
            });
            add("T_err", "estimation error T - T_hat (rad/s^2)", &|r| {
                let th = r.diag.t_hat.unwrap_or(nan);
                core::array::from_fn(|i| r.t_true[i] - th[i])
            });
        }
        if has(|d| d.chi_hat.is_some()) {
            add("chi_hat", "adaptive gain chi_hat", &|r| {
                r.diag.chi_hat.unwrap_or(nan)
            });
        }
        if has(|d| d.e_hat.is_some()) {
            add("e_hat", "observer velocity error e_hat (rad/s)", &|r| {
                r.diag.e_hat.unwrap_or(nan)
            });
        }
        if has(|d| d.s.is_some()) {
            add("s", "sliding variable s", &|r| r.diag.s.unwrap_or(nan));
        }
        if has(|d| d.s_tilde.is_some()) {
            add("s_tilde", "conventional surface s_tilde", &|r| {
                r.diag.s_tilde.unwrap_or(nan)
            });
        }
        if has(|d| d.inner_branch.is_some()) {
            add("inner", "inner branch of (14) active (0/1)", &|r| {
                let b = r.diag.inner_branch.unwrap_or([false; N]);
                core::array::from_fn(|i| if b[i] { 1.0 } else { 0.0 })
            });
        }
        if has(|d| d.reaching_gain.is_some()) {
            add("inv_p", "reaching gain 1/P(s)", &|r| {
                r.diag.reaching_gain.unwrap_or(nan)
            });
        }
        Self {
            n: N,
            coordinates: coordinates.iter().map(|s| s.to_string()).collect(),
            t: records.iter().map(|r| r.t).collect(),
            signals,
        }
    }

    /// The signal named `name`.
    pub fn signal(&self, name: &str) -> Option<&Signal> {
        self.signals.iter().find(|s| s.name == name)
    }

    /// Coordinate `i` of signal `name` as a column.
    pub fn column(&self, name: &str, i: usize) -> Option<Vec<f64>> {
        let s = self.signal(name)?;
        (i < self.n).then(|| s.data.iter().skip(i).step_by(self.n).copied().collect())
    }

    /// CSV header: `t`, then `<signal>_<i>` with 1-based coordinates (as in the paper).
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["t".to_string()];
        for s in &self.signals {
            for i in 0..self.n {
                h.push(format!("{}_{}", s.name, i + 1));
            }
        }
        h
    }

    /// Writes the CSV (full precision, `NaN` for missing values).
    pub fn write_csv<W: Write>(&self, mut w: W) -> io::Result<()> {
        writeln!(w, "{}", self.header().join(","))?;
        let mut line = String::new();
        for (k, t) in self.t.iter().enumerate() {
            line.clear();
            line.push_str(&format!("{t}"));
            for s in &self.signals {
                for v in &s.data[k * self.n..(k + 1) * self.n] {
                    line.push(',');
                    line.push_str(&format!("{v:e}"));
                }
            }
            writeln!(w, "{line}")?;
        }
        Ok(())
    }
}
