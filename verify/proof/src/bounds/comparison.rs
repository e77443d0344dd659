//! The scalar comparison system behind every bound of the paper, and its closed-form
//! bounds.
//!
//! ```text
//! V̇ ≤ −a V − b V^p − c V^q,      q < 1 < p,  a ≥ 0,  b, c > 0
//! ```
//!
//! Its solutions reach `V = 0` from any `V(0)` within the **exact least bound**
//! `T* = ∫₀^∞ dV/(aV + bV^p + cV^q)` (attained from `V(0) → ∞`, so no valid bound of
//! this system is smaller). Splitting the integral at a point `V*` and dropping one power
//! on each side gives closed forms (`w = V^{1−q}`, `u = V^{1−p}`):
//!
//! ```text
//! ∫₀^{V*} dV/(aV + cV^q)  = ln(1 + a V*^{1−q}/c) / (a(1−q))         (→ V*^{1−q}/(c(1−q)) for a = 0)
//! ∫_{V*}^∞ dV/(aV + bV^p) = ln(1 + a V*^{1−p}/b) / (a(p−1))         (→ V*^{1−p}/(b(p−1)) for a = 0)
//! ```
//!
//! * [`Comparison::split_low_linear`]: split at `V* = 1`, the linear term kept only below
//!   1: `ln(1 + a/c)/(a(1−q)) + 1/(b(p−1))`. This is what (A16), (39) and the corrected
//!   Lemma 1 (3) evaluate.
//! * [`Comparison::split_high_linear`]: split at 1, the linear term kept only above 1:
//!   `1/(c(1−q)) + ln(1 + a/b)/(a(p−1))`. This is the pairing the paper prints in (31)
//!   and (33) once their signs are fixed.
//! * [`Comparison::split_at`]: the linear term kept on both sides, any `V*`; always below
//!   both mixed splits at the same point.
//! * [`Comparison::tightest`]: [`Comparison::split_at`] at its minimiser. The derivative
//!   in `V*` is `1/(aV* + cV*^q) − 1/(aV* + bV*^p)`, which changes sign exactly where the
//!   two powers are equal, `V* = (c/b)^{1/(p−q)}`; so this is the best bound of the
//!   split family, and `exact ≤ tightest ≤ split_at(1) ≤ both mixed splits`.

use super::quadrature::{comparison_integral, log_term};
use serde::Serialize;

/// The comparison system `V̇ ≤ −aV − bV^p − cV^q` (`q < 1 < p`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// Linear coefficient `a ≥ 0`.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub a: f64,
    /// Coefficient `b > 0` of the high power.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub b: f64,
    /// High power `p > 1`.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub p: f64,
    /// Coefficient `c > 0` of the low power.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub c: f64,
    /// Low power `q < 1`.
    #[serde(serialize_with = "fxt_sim::json::number")]
    pub q: f64,
}

impl Comparison {
    /// `aV + bV^p + cV^q`, the guaranteed decay rate at `V`.
    pub fn rate(&self, v: f64) -> f64 {
        self.a * v + self.b * v.powf(self.p) + self.c * v.powf(self.q)
    }

    /// Every coefficient times `k` (its bounds scale by `1/k`).
    pub fn scaled(&self, k: f64) -> Self {
        Self {
            a: k * self.a,
            b: k * self.b,
            c: k * self.c,
            ..*self
        }
    }

    /// `T* = ∫₀^∞ dV/(aV + bV^p + cV^q)`, the exact least bound (quadrature, `< 10⁻¹¹` rel.).
    pub fn least_bound(&self) -> f64 {
        self.integral(0.0, f64::INFINITY)
    }

    /// `∫_lo^hi dV/(aV + bV^p + cV^q)`.
    pub fn integral(&self, lo: f64, hi: f64) -> f64 {
        comparison_integral(self.a, self.b, self.p, self.c, self.q, lo, hi)
    }

    /// `∫₀^{V*} dV/(aV + cV^q) = ln(1 + aV*^{1−q}/c)/(a(1−q))`.
    pub fn low_part(&self, v_star: f64) -> f64 {
        let w = v_star.powf(1.0 - self.q);
        w * log_term(self.a * w, self.c) / (1.0 - self.q)
    }

    /// `∫_{V*}^∞ dV/(aV + bV^p) = ln(1 + aV*^{1−p}/b)/(a(p−1))`.
    pub fn high_part(&self, v_star: f64) -> f64 {
        let u = v_star.powf(1.0 - self.p);
        u * log_term(self.a * u, self.b) / (self.p - 1.0)
    }

    /// Split at `V*`, the linear term kept on both sides.
    pub fn split_at(&self, v_star: f64) -> f64 {
        self.low_part(v_star) + self.high_part(v_star)
    }

    /// `ln(1 + a/c)/(a(1−q)) + 1/(b(p−1))`: split at 1, linear term below 1 only
    /// ((A16), (39), corrected Lemma 1 (3)).
    pub fn split_low_linear(&self) -> f64 {
        self.low_part(1.0) + 1.0 / (self.b * (self.p - 1.0))
    }

    /// `1/(c(1−q)) + ln(1 + a/b)/(a(p−1))`: split at 1, linear term above 1 only (the
    /// pairing printed in (31), (33)).
    pub fn split_high_linear(&self) -> f64 {
        1.0 / (self.c * (1.0 - self.q)) + self.high_part(1.0)
    }

    /// `V* = (c/b)^{1/(p−q)}`, where the two powers are equal: the minimiser of
    /// [`Comparison::split_at`].
    pub fn optimal_split_point(&self) -> f64 {
        (self.c / self.b).powf(1.0 / (self.p - self.q))
    }

    /// [`Comparison::split_at`] its minimiser: the tightest closed form of the split family.
    pub fn tightest(&self) -> f64 {
        self.split_at(self.optimal_split_point())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn parts_are_the_sub_integrals() {
        for s in [
            Comparison {
                a: 2.0,
                b: 0.7,
                p: 1.1,
                c: 1.3,
                q: 0.75,
            },
            Comparison {
                a: 0.0,
                b: 3.0,
                p: 1.6,
                c: 0.2,
                q: 0.6,
            },
            Comparison {
                a: 40.0,
                b: 1e-2,
                p: 2.5,
                c: 50.0,
                q: 0.1,
            },
        ] {
            for v in [0.01, 1.0, 7.0] {
                let low = Comparison { b: 0.0, ..s }.integral(0.0, v);
                let high = Comparison { c: 0.0, ..s }.integral(v, f64::INFINITY);
                assert!(rel(s.low_part(v), low) < 1e-10, "{s:?} low at {v}");
                assert!(rel(s.high_part(v), high) < 1e-10, "{s:?} high at {v}");
            }
        }
    }

    #[test]
    fn optimal_split_point_minimises_and_orders_the_bounds() {
        let s = Comparison {
            a: 1.5,
            b: 0.4,
            p: 1.2,
            c: 2.0,
            q: 0.7,
        };
        let v = s.optimal_split_point();
        let t = s.tightest();
        for k in [0.5, 0.9, 0.99, 1.01, 1.1, 2.0] {
            assert!(s.split_at(v * k) > t, "split at {k} V* beats V*");
        }
        assert!(s.least_bound() < t);
        assert!(t <= s.split_at(1.0));
        assert!(s.split_at(1.0) < s.split_low_linear());
        assert!(s.split_at(1.0) < s.split_high_linear());
    }
}
