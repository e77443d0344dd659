//! The exact least bound `T* = ∫ dV/(aV + bV^p + cV^q)` by adaptive Gauss–Kronrod
//! quadrature in `x = ln V`, plus the closed forms used to test it.
//!
//! With `V = eˣ` the integral becomes
//!
//! ```text
//! ∫_{ln lo}^{ln hi} f(x) dx,    f(x) = 1 / (a + b e^{(p−1)x} + c e^{(q−1)x})
//! ```
//!
//! `f` is smooth, positive and unimodal (its denominator is a sum of exponentials, hence
//! convex in `x`), bounded by `1/a`, and decays like `e^{−(p−1)x}/b` for `x → +∞` and like
//! `e^{(1−q)x}/c` for `x → −∞`. Infinite ends are cut where these analytic tail bounds fall
//! below `10⁻¹⁸` of a certified lower bound of the integral, so truncation is negligible;
//! the finite range is split into pieces no wider than the local decay length
//! (`1/(1−q)` left of the peak, `1/(p−1)` right of it) and refined adaptively with the
//! 15-point Kronrod rule until `Σ|K₁₅ − G₇| ≤ 10⁻¹³·I` (a pessimistic estimate: for
//! smooth integrands the Kronrod value is far more accurate). Tested against closed forms
//! to `10⁻¹¹` relative (`tests::*`).

/// Kronrod nodes (15-point rule, QUADPACK `qk15`); `XGK[1]`, `XGK[3]`, `XGK[5]`, `XGK[7]`
/// are the 7-point Gauss nodes.
const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
/// Kronrod weights.
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_2,
    0.140_653_259_715_525_9,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_8,
];
/// Gauss weights for `XGK[1]`, `XGK[3]`, `XGK[5]` and the centre.
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// `(K₁₅, |K₁₅ − G₇|)` on `[lo, hi]`.
pub(crate) fn gk15(f: &impl Fn(f64) -> f64, lo: f64, hi: f64) -> (f64, f64) {
    let c = 0.5 * (lo + hi);
    let h = 0.5 * (hi - lo);
    let fc = f(c);
    let mut k = fc * WGK[7];
    let mut g = fc * WG[3];
    for j in 0..7 {
        let dx = h * XGK[j];
        let s = f(c - dx) + f(c + dx);
        k += WGK[j] * s;
        if j % 2 == 1 {
            g += WG[j / 2] * s;
        }
    }
    (k * h, ((k - g) * h).abs())
}

/// Globally adaptive Gauss–Kronrod over the given initial pieces: bisects the piece with
/// the largest error estimate until the total estimate is `≤ rel·|I|` (or a piece limit).
pub(crate) fn adaptive(f: &impl Fn(f64) -> f64, breaks: &[f64], rel: f64) -> f64 {
    let mut pieces: Vec<(f64, f64, f64, f64)> = breaks
        .windows(2)
        .filter(|w| w[1] > w[0])
        .map(|w| {
            let (v, e) = gk15(f, w[0], w[1]);
            (w[0], w[1], v, e)
        })
        .collect();
    const MAX_PIECES: usize = 50_000;
    loop {
        let total: f64 = pieces.iter().map(|p| p.2).sum();
        let err: f64 = pieces.iter().map(|p| p.3).sum();
        if err <= rel * total.abs() || pieces.len() >= MAX_PIECES || !total.is_finite() {
            return total;
        }
        // Bisect every piece whose error exceeds the mean share (batch refinement).
        let share = err / pieces.len() as f64;
        let mut next = Vec::with_capacity(pieces.len() * 2);
        for &(lo, hi, v, e) in &pieces {
            if e > share && hi - lo > 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
                let mid = 0.5 * (lo + hi);
                let (v1, e1) = gk15(f, lo, mid);
                let (v2, e2) = gk15(f, mid, hi);
                next.push((lo, mid, v1, e1));
                next.push((mid, hi, v2, e2));
            } else {
                next.push((lo, hi, v, e));
            }
        }
        if next.len() == pieces.len() {
            return total;
        }
        pieces = next;
    }
}

/// `∫_lo^hi dV/(aV + bV^p + cV^q)` for `0 ≤ lo < hi ≤ ∞`, `a, b, c ≥ 0`, `q < 1 < p`.
///
/// Returns `∞` if the integral diverges (an infinite end without the term that makes it
/// converge: `b > 0` at `∞`, `c > 0` at `0`), `NaN` for invalid input.
pub fn comparison_integral(a: f64, b: f64, p: f64, c: f64, q: f64, lo: f64, hi: f64) -> f64 {
    let finite = [a, b, p, c, q, lo].iter().all(|v| v.is_finite());
    if !finite || hi.is_nan() || a < 0.0 || b < 0.0 || c < 0.0 || lo < 0.0 || hi <= lo {
        return f64::NAN;
    }
    if !(p > 1.0 && q < 1.0) {
        return f64::NAN;
    }
    if (hi.is_infinite() && b == 0.0) || (lo == 0.0 && c == 0.0) {
        return f64::INFINITY;
    }
    let (lb, lc) = (b.ln(), c.ln()); // −∞ for zero coefficients: exp(−∞) = 0
    let f = |x: f64| 1.0 / (a + (lb + (p - 1.0) * x).exp() + (lc + (q - 1.0) * x).exp());
    // Peak of f (minimum of the convex denominator without `a`), clamped into the range.
    let mut x0 = if b > 0.0 && c > 0.0 {
        ((1.0 - q) * c / ((p - 1.0) * b)).ln() / (p - q)
    } else {
        0.0
    };
    let (xl, xh) = (if lo > 0.0 { lo.ln() } else { f64::NEG_INFINITY }, hi.ln());
    x0 = x0.clamp(xl.max(-1e300), xh.min(1e300));
    // Certified lower bound of the integral (f unimodal: min on an interval is at an end).
    let w0 = (xh.min(x0 + 1.0) - xl.max(x0 - 1.0)).max(0.0);
    let i_low = w0 * f(xl.max(x0 - 1.0)).min(f(xh.min(x0 + 1.0)));
    let eps = 1e-18 * i_low.max(f64::MIN_POSITIVE);
    let x_hi = if hi.is_infinite() {
        (-(eps * b * (p - 1.0)).ln() / (p - 1.0)).max(x0 + 1.0)
    } else {
        xh
    };
    let x_lo = if lo == 0.0 {
        ((eps * c * (1.0 - q)).ln() / (1.0 - q)).min(x0 - 1.0)
    } else {
        xl
    };
    // Initial pieces: local decay lengths on each side of the peak, at most ~4000.
    let mut breaks = Vec::new();
    let left = 1.0 / (1.0 - q);
    let right = 1.0 / (p - 1.0);
    let push_range = |breaks: &mut Vec<f64>, from: f64, to: f64, width: f64| {
        if to <= from {
            return;
        }
        let n = ((to - from) / width).ceil().clamp(1.0, 2000.0) as usize;
        for k in 0..n {
            breaks.push(from + (to - from) * k as f64 / n as f64);
        }
    };
    let mid = x0.clamp(x_lo, x_hi);
    push_range(&mut breaks, x_lo, mid, left);
    push_range(&mut breaks, mid, x_hi, right);
    breaks.push(x_hi);
    breaks.dedup();
    adaptive(&f, &breaks, 1e-13)
}

/// Closed form of `∫₀^∞ dV/(bV^p + cV^q)` (`a = 0`, `q < 1 < p`): with
/// `m = (1−q)/(p−q) ∈ (0, 1)`, the substitution `t = (b/c)V^{p−q}` gives the Beta integral
/// `∫₀^∞ t^{m−1}/(1+t) dt = π/sin(πm)`:
///
/// ```text
/// T* = (c/b)^m π / (c (p−q) sin(πm))
/// ```
pub fn beta_closed_form(b: f64, p: f64, c: f64, q: f64) -> f64 {
    let m = (1.0 - q) / (p - q);
    (c / b).powf(m) * std::f64::consts::PI / (c * (p - q) * (std::f64::consts::PI * m).sin())
}

/// `ln(1 + a/c)/a = ∫₀¹ dw/(aw + c)` for `a ≥ 0`, `c > 0` (`1/c` at `a = 0`), computed
/// without cancellation.
pub fn log_term(a: f64, c: f64) -> f64 {
    let r = a / c;
    if r.abs() < 1e-8 {
        (1.0 - 0.5 * r + r * r / 3.0) / c
    } else {
        r.ln_1p() / a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn kronrod_rule_is_exact_for_polynomials_up_to_degree_22() {
        // Validates the constants: K15 is exact to degree 3·7+1 = 22, G7 to degree 13.
        for deg in 0..=22 {
            let f = |x: f64| x.powi(deg);
            let (k, _) = gk15(&f, 0.0, 1.0);
            let exact = 1.0 / (deg as f64 + 1.0);
            assert!(rel(k, exact) < 1e-14, "degree {deg}: {k} vs {exact}");
        }
        for deg in 0..=13 {
            let f = |x: f64| x.powi(deg);
            let (k, e) = gk15(&f, -1.0, 2.0);
            assert!(
                e < 1e-12 * k.abs().max(1.0),
                "degree {deg}: G7 differs by {e}"
            );
        }
    }

    #[test]
    fn a_zero_matches_beta_function() {
        for &(b, p, c, q) in &[
            (1.0, 1.1, 1.0, 0.85),
            (0.4665, 1.1, 1.0, 0.85),
            (3.0, 2.0, 0.2, 0.5),
            (1e3, 1.05, 1e-2, 0.99),
            (1e-3, 4.0, 50.0, 0.1),
            (2.1435, 1.1, 1.0706, 0.75),
        ] {
            let num = comparison_integral(0.0, b, p, c, q, 0.0, f64::INFINITY);
            let cf = beta_closed_form(b, p, c, q);
            assert!(rel(num, cf) < 1e-11, "({b},{p},{c},{q}): {num} vs {cf}");
        }
    }

    /// `p = 2 − q` makes `u = V^{1−q}` turn the integral into `∫du/(c + au + bu²)/(1−q)`.
    fn quadratic_closed_form(a: f64, b: f64, c: f64, q: f64) -> f64 {
        let d = a * a - 4.0 * b * c;
        let i = if d < 0.0 {
            let s = (-d).sqrt();
            2.0 / s * (std::f64::consts::FRAC_PI_2 - (a / s).atan())
        } else if d > 0.0 {
            let s = d.sqrt();
            // ln((a+s)/(a−s)) with (a+s)(a−s) = 4bc, free of cancellation.
            ((a + s) * (a + s) / (4.0 * b * c)).ln() / s
        } else {
            2.0 / a
        };
        i / (1.0 - q)
    }

    #[test]
    fn p_equals_two_minus_q_matches_quadratic_closed_form() {
        for &(a, b, c, q) in &[
            (1.0, 1.0, 1.0, 0.5),
            (20.0, 0.5, 1.0, 0.85),
            (0.01, 3.0, 2.0, 0.3),
            (100.0, 1.0, 1.0, 0.5), // d > 0
            (1e4, 1e-2, 1e-2, 0.9),
            (2.0, 1.0, 1.0, 0.0 + 1e-3),
        ] {
            let num = comparison_integral(a, b, 2.0 - q, c, q, 0.0, f64::INFINITY);
            let cf = quadratic_closed_form(a, b, c, q);
            assert!(rel(num, cf) < 1e-11, "({a},{b},{c},{q}): {num} vs {cf}");
        }
    }

    #[test]
    fn b_zero_on_unit_interval_matches_log_form() {
        // ∫₀¹ dV/(aV + cV^q) = ln(1 + a/c)/(a(1−q)), the first half of the split bounds.
        for &(a, c, q) in &[
            (1.0, 1.0, 0.5),
            (20.0, 1.0, 0.85),
            (1e-6, 3.0, 0.2),
            (1e5, 0.1, 0.9),
        ] {
            let num = comparison_integral(a, 0.0, 1.5, c, q, 0.0, 1.0);
            let cf = log_term(a, c) / (1.0 - q);
            assert!(rel(num, cf) < 1e-11, "({a},{c},{q}): {num} vs {cf}");
            // and ∫₁^∞ dV/(bV^p) = 1/(b(p−1))
            let num = comparison_integral(0.0, 2.0, 1.3, 0.0, q, 1.0, f64::INFINITY);
            assert!(rel(num, 1.0 / (2.0 * 0.3)) < 1e-11, "{num}");
        }
    }

    #[test]
    fn divergent_and_invalid_inputs() {
        assert_eq!(
            comparison_integral(1.0, 0.0, 1.5, 1.0, 0.5, 0.0, f64::INFINITY),
            f64::INFINITY
        );
        assert_eq!(
            comparison_integral(1.0, 1.0, 1.5, 0.0, 0.5, 0.0, f64::INFINITY),
            f64::INFINITY
        );
        assert!(comparison_integral(-1.0, 1.0, 1.5, 1.0, 0.5, 0.0, f64::INFINITY).is_nan());
        assert!(comparison_integral(1.0, 1.0, 0.9, 1.0, 0.5, 0.0, f64::INFINITY).is_nan());
        assert!(comparison_integral(f64::NAN, 1.0, 1.5, 1.0, 0.5, 0.0, 1.0).is_nan());
    }

    #[test]
    fn log_term_is_smooth_at_zero() {
        let c = 2.0;
        assert!(rel(log_term(0.0, c), 0.5) < 1e-15);
        assert!(rel(log_term(1e-9, c), (1e-9f64 / c).ln_1p() / 1e-9) < 1e-12);
        assert!(rel(log_term(3.0, c), (2.5f64).ln() / 3.0) < 1e-15);
    }
}
