//! A small builder for Clarabel conic programs `min cᵀx  s.t.  b − Ax ∈ K`, and the
//! reciprocal-sum terms the bounds reduce to.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// A linear form `Σ coef·x[var]`.
pub type Lin = Vec<(usize, f64)>;

/// `Σ aᵢ·Lᵢ` of linear forms.
pub fn combine(parts: &[(f64, &Lin)]) -> Lin {
    let mut out: Lin = Vec::new();
    for (k, l) in parts {
        for &(v, c) in l.iter() {
            match out.iter_mut().find(|(w, _)| *w == v) {
                Some(e) => e.1 += k * c,
                None => out.push((v, k * c)),
            }
        }
    }
    out.retain(|&(_, c)| c != 0.0);
    out
}

/// Value of a linear form at `x`.
pub fn eval(l: &Lin, x: &[f64]) -> f64 {
    l.iter().map(|&(v, c)| c * x[v]).sum()
}

/// One convex term of a bound.
#[derive(Clone, Debug)]
pub enum Term {
    /// `w / den(x)`, `den` positive linear.
    Recip {
        /// Weight `w > 0`.
        w: f64,
        /// Denominator.
        den: Lin,
    },
    /// `w / (x^θ y^{1−θ})` (geometric mean in a power cone).
    PowRecip {
        /// Weight.
        w: f64,
        /// First factor.
        x: Lin,
        /// Second factor.
        y: Lin,
        /// Exponent θ ∈ (0, 1).
        theta: f64,
    },
}

impl Term {
    /// The term's value at `x`.
    pub fn value(&self, x: &[f64]) -> f64 {
        match self {
            Term::Recip { w, den } => w / eval(den, x),
            Term::PowRecip {
                w,
                x: a,
                y: b,
                theta,
            } => w / (eval(a, x).powf(*theta) * eval(b, x).powf(1.0 - theta)),
        }
    }
}

/// `min cᵀx` subject to rows `b − Ax` in a list of cones.
#[derive(Default)]
pub struct Program {
    /// Number of variables.
    pub n: usize,
    /// Objective.
    pub c: Vec<f64>,
    rows: Vec<Lin>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
    /// Number of second-order and power cones (for reports).
    pub n_cones: usize,
}

/// Solver outcome.
pub struct Solution {
    /// Clarabel status.
    pub status: SolverStatus,
    /// Primal solution.
    pub x: Vec<f64>,
    /// Iterations.
    pub iterations: u32,
}

impl Program {
    /// A new variable (objective coefficient 0).
    pub fn var(&mut self) -> usize {
        self.n += 1;
        self.c.push(0.0);
        self.n - 1
    }

    /// `lhs·x ≤ rhs`.
    pub fn leq(&mut self, lhs: Lin, rhs: f64) {
        self.rows.push(lhs);
        self.b.push(rhs);
        self.cones.push(SupportedConeT::NonnegativeConeT(1));
    }

    /// `τ·y(x) ≥ 1`, `τ, y ≥ 0` as the second-order cone `‖(2, τ − y)‖ ≤ τ + y`.
    pub fn recip(&mut self, tau: usize, y: &Lin) {
        let neg = |l: &Lin| l.iter().map(|&(v, c)| (v, -c)).collect::<Lin>();
        let mut r0 = neg(y);
        r0.push((tau, -1.0));
        let mut r1 = y.clone();
        r1.push((tau, -1.0));
        self.rows.extend([r0, r1, Vec::new()]);
        self.b.extend([0.0, 0.0, 2.0]);
        self.cones.push(SupportedConeT::SecondOrderConeT(3));
        self.n_cones += 1;
    }

    /// `x(z)·y(z) ≥ 1`, `x, y ≥ 0` (both linear forms) as the second-order cone
    /// `‖(2, x − y)‖ ≤ x + y`.
    pub fn hyperbolic(&mut self, x: &Lin, y: &Lin) {
        let neg = |l: &Lin| l.iter().map(|&(v, c)| (v, -c)).collect::<Lin>();
        let sum = combine(&[(1.0, x), (1.0, y)]);
        let diff = combine(&[(1.0, x), (-1.0, y)]);
        self.rows.extend([neg(&sum), neg(&diff), Vec::new()]);
        self.b.extend([0.0, 0.0, 2.0]);
        self.cones.push(SupportedConeT::SecondOrderConeT(3));
        self.n_cones += 1;
    }

    /// `u² ≤ x·y`, `x, y ≥ 0` (rotated second-order cone `‖(x − y, 2u)‖ ≤ x + y`).
    pub fn geo_mean2(&mut self, x: &Lin, y: &Lin, u: usize) {
        let neg = |l: &Lin| l.iter().map(|&(v, c)| (v, -c)).collect::<Lin>();
        let sum = combine(&[(1.0, x), (1.0, y)]);
        let diff = combine(&[(1.0, x), (-1.0, y)]);
        self.rows.extend([neg(&sum), neg(&diff), vec![(u, -2.0)]]);
        self.b.extend([0.0, 0.0, 0.0]);
        self.cones.push(SupportedConeT::SecondOrderConeT(3));
        self.n_cones += 1;
    }

    /// `x^θ y^{1−θ} ≥ c` for a constant `c ≥ 0` (power cone with a constant third entry).
    pub fn power_at_least(&mut self, x: &Lin, y: &Lin, c: f64, theta: f64) {
        let neg = |l: &Lin| l.iter().map(|&(v, c)| (v, -c)).collect::<Lin>();
        self.rows.extend([neg(x), neg(y), Vec::new()]);
        self.b.extend([0.0, 0.0, c]);
        self.cones.push(SupportedConeT::PowerConeT(theta));
        self.n_cones += 1;
    }

    /// `(x, y, z) ∈ K_pow(θ)`: `x^θ y^{1−θ} ≥ |z|`, `x, y ≥ 0`.
    pub fn power(&mut self, x: &Lin, y: &Lin, z: usize, theta: f64) {
        let neg = |l: &Lin| l.iter().map(|&(v, c)| (v, -c)).collect::<Lin>();
        self.rows.extend([neg(x), neg(y), vec![(z, -1.0)]]);
        self.b.extend([0.0, 0.0, 0.0]);
        self.cones.push(SupportedConeT::PowerConeT(theta));
        self.n_cones += 1;
    }

    /// Adds `Σ terms ≤ scale·t` with per-term normalisation at the reference point `x_ref`
    /// (each cone sees `y = den/den(x_ref) ≈ 1`, so cones of very different magnitudes stay
    /// well scaled). Returns the term variables.
    pub fn sum_leq(&mut self, terms: &[Term], t: usize, scale: f64, x_ref: &[f64]) {
        let mut row: Lin = vec![(t, -1.0)];
        for term in terms {
            let tau = self.var();
            match term {
                Term::Recip { w, den } => {
                    let d0 = eval(den, x_ref);
                    let y: Lin = den.iter().map(|&(v, c)| (v, c / d0)).collect();
                    self.recip(tau, &y);
                    row.push((tau, w / d0 / scale));
                }
                Term::PowRecip { w, x, y, theta } => {
                    let (x0, y0) = (eval(x, x_ref), eval(y, x_ref));
                    let xs: Lin = x.iter().map(|&(v, c)| (v, c / x0)).collect();
                    let ys: Lin = y.iter().map(|&(v, c)| (v, c / y0)).collect();
                    let zeta = self.var();
                    self.power(&xs, &ys, zeta, *theta);
                    self.recip(tau, &vec![(zeta, 1.0)]);
                    row.push((tau, w / (x0.powf(*theta) * y0.powf(1.0 - theta)) / scale));
                }
            }
        }
        self.leq(row, 0.0);
    }

    /// Solves with Clarabel (default tolerances, quiet).
    pub fn solve(&self) -> Solution {
        let m = self.rows.len();
        let (mut ii, mut jj, mut vv) = (Vec::new(), Vec::new(), Vec::new());
        for (r, row) in self.rows.iter().enumerate() {
            for &(v, c) in row {
                ii.push(r);
                jj.push(v);
                vv.push(c);
            }
        }
        let a = CscMatrix::new_from_triplets(m, self.n, ii, jj, vv);
        let p = CscMatrix::zeros((self.n, self.n));
        let settings = DefaultSettings {
            verbose: std::env::var_os("FXT_CLARABEL_VERBOSE").is_some(),
            max_iter: 300,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&p, &self.c, &a, &self.b, &self.cones, settings);
        solver.solve();
        Solution {
            status: solver.solution.status,
            x: solver.solution.x.clone(),
            iterations: solver.solution.iterations,
        }
    }
}
