//! Time signals of the form `offset + a_sin·sin(ωt) + a_cos·cos(ωt)` per coordinate: the
//! shape of the paper's reference (44) and disturbance (45), and of FXT's default
//! scenarios.

use crate::controller::Reference;
use crate::math::sin_cos;

/// `offset + a_sin·sin(ωt) + a_cos·cos(ωt)` for each of `N` coordinates, one `ω`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Harmonic<const N: usize> {
    /// Constant part.
    pub offset: [f64; N],
    /// Amplitude of `sin(ωt)`.
    pub a_sin: [f64; N],
    /// Amplitude of `cos(ωt)`.
    pub a_cos: [f64; N],
    /// `ω` (rad/s).
    pub omega: f64,
}

impl<const N: usize> Harmonic<N> {
    /// The zero signal.
    pub const ZERO: Self = Self {
        offset: [0.0; N],
        a_sin: [0.0; N],
        a_cos: [0.0; N],
        omega: 0.0,
    };

    /// Value, first and second derivative at `t` (a reference trajectory).
    #[inline]
    pub fn reference(&self, t: f64) -> Reference<N> {
        let (s, c) = sin_cos(self.omega * t);
        let w = self.omega;
        let mut r = Reference {
            q: [0.0; N],
            qd: [0.0; N],
            qdd: [0.0; N],
        };
        for i in 0..N {
            r.q[i] = self.offset[i] + self.a_sin[i] * s + self.a_cos[i] * c;
            r.qd[i] = w * (self.a_sin[i] * c - self.a_cos[i] * s);
            r.qdd[i] = -w * w * (self.a_sin[i] * s + self.a_cos[i] * c);
        }
        r
    }

    /// Third derivative at `t` (the jerk of a reference).
    #[inline]
    pub fn jerk(&self, t: f64) -> [f64; N] {
        let (s, c) = sin_cos(self.omega * t);
        let w3 = self.omega * self.omega * self.omega;
        core::array::from_fn(|i| -w3 * (self.a_sin[i] * c - self.a_cos[i] * s))
    }

    /// Value at `t`.
    #[inline]
    pub fn value(&self, t: f64) -> [f64; N] {
        let (s, c) = sin_cos(self.omega * t);
        core::array::from_fn(|i| self.offset[i] + self.a_sin[i] * s + self.a_cos[i] * c)
    }

    /// Every amplitude and the offset multiplied by `k`.
    pub fn scaled(mut self, k: f64) -> Self {
        for i in 0..N {
            self.offset[i] *= k;
            self.a_sin[i] *= k;
            self.a_cos[i] *= k;
        }
        self
    }

    /// The same signal played `k` times faster (`ω → kω`).
    pub fn sped_up(mut self, k: f64) -> Self {
        self.omega *= k;
        self
    }
}
