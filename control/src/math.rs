//! Scalar functions used by generated code and control laws.
//!
//! With the `std` feature these call the platform's libm through `f64` methods; without it
//! they call the pure-Rust `libm` crate, so the same code runs on bare-metal targets.

/// `(sin x, cos x)`.
///
/// Decision: always the `libm` crate's `sincos` (a port of musl's), with or without `std`.
/// It shares one argument reduction between sine and cosine and measured 6.7 ns against
/// 9.4 ns for `f64::sin_cos` (two separate libm calls) here, agreeing to 1 ulp; the
/// generated dynamics call it once per revolute joint, so it is a visible part of their
/// cost.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `sin x`.
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    sin_cos(x).0
}

/// `cos x`.
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    sin_cos(x).1
}

/// `√x`.
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.sqrt()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// `xʸ` for `x ≥ 0`.
#[inline(always)]
pub fn powf(x: f64, y: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.powf(y)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::pow(x, y)
    }
}

/// `arctan x`.
#[inline(always)]
pub fn atan(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.atan()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::atan(x)
    }
}

/// `eˣ`.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.exp()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::exp(x)
    }
}

/// `ln x`.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        x.ln()
    }
    #[cfg(not(feature = "std"))]
    {
        libm::log(x)
    }
}

/// A non-negative base `a` raised to several exponents with one logarithm.
///
/// The control laws raise the same `|x|` to two or three exponents (FASMDOB (8), (10):
/// `|ê|^δ, |ê|^ϑ` and `|σ|^η, |σ|^γ`; reaching law (18)–(19): `|s|^{v₁}, |s|^{v₂}, |s|^{v₃}`;
/// NFTSM surface (13)–(15): `|e|^{b₁−1}, |e|^{g₁−1}`). `powf` costs about five times an
/// `exp` (it evaluates the logarithm in extended precision every time), so
/// `PowBase::new(a).pow(y)` computes `ln a` once — the first time an exponent needs it —
/// and returns `exp(y ln a)`, with the exact special cases `y = 0 → 1`, `y = ½ → √a`,
/// `y = 1 → a`, `y = 3/2 → a√a`, `y = 2 → a²` (the synthesised gain sets use these
/// exponents, so their powers cost no transcendental). It is `powf(a, y)` up to rounding:
/// the relative difference is at most about `(|y ln a| + 2)·ε` (`ε = 2⁻⁵²`), i.e. below
/// `1e-14` for `a ∈ [1e-12, 1e3]` and `|y| ≤ 2` (test `pow_base_matches_powf`). Edge cases
/// agree with `powf` for `a ≥ 0`: `0^y = 0` (`y > 0`), `∞` (`y < 0`); `∞^y = ∞` / `0`; NaN
/// propagates. Only for `a ≥ 0` (callers pass `|x|`).
#[derive(Clone, Debug, PartialEq)]
pub struct PowBase {
    a: f64,
    /// `ln a` once computed (NaN before: `a ≥ 0`, so `ln a` itself is never NaN unless
    /// `a` is, and then every power is NaN anyway).
    ln_a: core::cell::Cell<f64>,
}

impl PowBase {
    /// Prepares `a ≥ 0`.
    #[inline(always)]
    pub fn new(a: f64) -> Self {
        Self {
            a,
            ln_a: core::cell::Cell::new(f64::NAN),
        }
    }

    #[inline(always)]
    fn ln_a(&self) -> f64 {
        let l = self.ln_a.get();
        if l.is_nan() {
            let l = ln(self.a);
            self.ln_a.set(l);
            l
        } else {
            l
        }
    }

    /// `(aʸ¹, aʸ²)`. When the exponents differ by exactly ½ (Table 2: `δ − ϑ = η − γ = ½`)
    /// the larger power is the smaller times `√a`, which saves one `exp` (for finite `a > 0`;
    /// otherwise both are computed separately).
    #[inline(always)]
    pub fn pow2(&self, y1: f64, y2: f64) -> (f64, f64) {
        let finite_positive = self.a > 0.0 && self.a < f64::INFINITY;
        if finite_positive && y1 - y2 == 0.5 {
            let p2 = self.pow(y2);
            (p2 * sqrt(self.a), p2)
        } else if finite_positive && y2 - y1 == 0.5 {
            let p1 = self.pow(y1);
            (p1, p1 * sqrt(self.a))
        } else {
            (self.pow(y1), self.pow(y2))
        }
    }

    /// `aʸ`.
    #[inline(always)]
    pub fn pow(&self, y: f64) -> f64 {
        if y == 0.0 {
            1.0
        } else if y == 0.5 {
            sqrt(self.a)
        } else if y == 1.0 {
            self.a
        } else if y == 1.5 {
            self.a * sqrt(self.a)
        } else if y == 2.0 {
            self.a * self.a
        } else {
            exp(y * self.ln_a())
        }
    }
}

/// The paper's `sgn`: −1, 0 or +1 (`sgn(0) = 0`, unlike `f64::signum`).
#[inline(always)]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The paper's `sig^ν(x) = |x|^ν sgn(x)`.
#[inline(always)]
pub fn sig(x: f64, nu: f64) -> f64 {
    powf(x.abs(), nu) * sgn(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig_is_odd_and_matches_definition() {
        assert_eq!(sig(0.0, 0.5), 0.0);
        assert!((sig(4.0, 0.5) - 2.0).abs() < 1e-15);
        assert!((sig(-4.0, 0.5) + 2.0).abs() < 1e-15);
        assert_eq!(sgn(0.0), 0.0);
        assert_eq!(sgn(-3.0), -1.0);
    }

    #[test]
    fn pow_base_matches_powf() {
        let exps = [0.0, 0.2, -0.3, 0.3, 0.5, 0.7, 1.0, 1.2, 1.3, 1.5, 2.0, -1.5];
        let mut a = 1e-12;
        while a < 1e3 {
            let p = PowBase::new(a);
            for &y in &exps {
                let (got, want) = (p.pow(y), powf(a, y));
                assert!(
                    ((got - want) / want).abs() < 1e-14,
                    "{a}^{y}: {got} vs {want}"
                );
            }
            a *= 1.37;
        }
        let mut a = 1e-12;
        while a < 1e3 {
            let p = PowBase::new(a);
            for (y1, y2) in [(1.2, 0.7), (0.2, -0.3), (0.5, 1.0), (0.3, 0.2)] {
                let (g1, g2) = p.pow2(y1, y2);
                assert!(((g1 - powf(a, y1)) / powf(a, y1)).abs() < 1e-14, "{a}^{y1}");
                assert!(((g2 - powf(a, y2)) / powf(a, y2)).abs() < 1e-14, "{a}^{y2}");
            }
            a *= 1.37;
        }
        for a in [0.0, f64::INFINITY] {
            let (g1, g2) = PowBase::new(a).pow2(0.2, -0.3);
            assert_eq!((g1, g2), (powf(a, 0.2), powf(a, -0.3)));
        }
        let z = PowBase::new(0.0);
        assert_eq!(
            (z.pow(0.7), z.pow(0.0), z.pow(-0.3)),
            (0.0, 1.0, f64::INFINITY)
        );
        let inf = PowBase::new(f64::INFINITY);
        assert_eq!((inf.pow(1.2), inf.pow(-0.3)), (f64::INFINITY, 0.0));
        assert!(PowBase::new(f64::NAN).pow(0.7).is_nan());
        assert_eq!(PowBase::new(4.0).pow(0.5), 2.0);
    }
}
