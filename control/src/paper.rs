//! The paper's simulation setup: Table 2 gains, trajectory (44), disturbance (45), nominal
//! model factor and initial errors of Cases 1–4.

use crate::controller::Reference;
use crate::gains::{GainCheck, GainSet};
use crate::laws::nftsm_surface::NftsmGains;
use crate::laws::reaching_laws::ArctanReachingGains;
use crate::observers::fasmdob::FasmdobGains;
use crate::signal::Harmonic;

/// All gains of the proposed controller (Table 2 groups them in one table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperGains<const N: usize> {
    /// FASMDOB (8)–(11).
    pub observer: FasmdobGains<N>,
    /// NFTSM surface (13)–(16).
    pub surface: NftsmGains<N>,
    /// Arctan reaching law (18)–(19).
    pub reaching: ArctanReachingGains<N>,
}

impl PaperGains<3> {
    /// Table 2.
    pub fn paper_table2() -> Self {
        Self {
            observer: FasmdobGains::paper_table2(),
            surface: NftsmGains::paper_table2(),
            reaching: ArctanReachingGains::paper_table2(),
        }
    }
}

impl<const N: usize> PaperGains<N> {
    /// Every range check of the three gain sets (Table 2 fails only `B₁ < 2(g₂−1)/π`).
    pub fn checks(&self) -> impl Iterator<Item = GainCheck> + '_ {
        self.observer
            .checks()
            .chain(self.surface.checks())
            .chain(self.reaching.checks())
    }
}

/// `H₀ = 0.8H`, `C₀ = 0.8C` (Section 5); use with [`Scaled`](crate::Scaled).
pub const NOMINAL_FACTOR: f64 = 0.8;

/// Initial tracking error of Cases 1, 3 and the FXTNTSMC comparison: `e(0) = [−0.3, 0.3, 0.3]ᵀ`.
pub const CASE1_INITIAL_ERROR: [f64; 3] = [-0.3, 0.3, 0.3];

/// Initial positions of Case 2: `q(0) = 0`, `[−0.2, 0.2, 0.2]`, `[−0.5, 0.5, 0.5]`.
pub const CASE2_INITIAL_POSITIONS: [[f64; 3]; 3] = [[0.0; 3], [-0.2, 0.2, 0.2], [-0.5, 0.5, 0.5]];

/// Desired trajectory (44): `q_d = [0.3cos t + 0.1sin t, 0.1sin t − 0.3, 0.1sin t − 0.3cos t]`.
pub const REFERENCE: Harmonic<3> = Harmonic {
    offset: [0.0, -0.3, 0.0],
    a_sin: [0.1, 0.1, 0.1],
    a_cos: [0.3, 0.0, -0.3],
    omega: 1.0,
};

/// External disturbance (45), N·m: `d = [8 + 3sin(t/4), 8 + 3cos(t/4), 8 + 3cos(t/4)]`.
pub const DISTURBANCE: Harmonic<3> = Harmonic {
    offset: [8.0; 3],
    a_sin: [3.0, 0.0, 0.0],
    a_cos: [0.0, 3.0, 3.0],
    omega: 0.25,
};

/// Desired trajectory (44) with its first two derivatives.
pub fn reference(t: f64) -> Reference<3> {
    REFERENCE.reference(t)
}

/// External disturbance `d(t)` (45), N·m.
pub fn external_disturbance(t: f64) -> [f64; 3] {
    DISTURBANCE.value(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gains::Severity;

    #[test]
    fn table2_violates_only_b1_bound() {
        let g = PaperGains::paper_table2();
        let mut n = 0;
        for c in g.checks().filter(|c| !c.ok) {
            assert_eq!((c.gains, c.field, c.value), ("NftsmGains", "big_b1", 0.3));
            assert_eq!(c.severity, Severity::Advisory);
            n += 1;
        }
        assert_eq!(n, 3);
        // 2(g2 − 1)/π = 0.19099 < B1 = 0.3; L3 = 1 > 2/π is fine.
        let bound = 2.0 * (g.surface.g2[0] - 1.0) / core::f64::consts::PI;
        assert!((bound - 0.19099).abs() < 1e-5 && g.surface.big_b1[0] > bound);
        assert!(g.reaching.l3[0] > core::f64::consts::FRAC_2_PI);
    }

    #[test]
    fn reference_derivatives_are_consistent() {
        let h = 1e-6;
        for &t in &[0.0, 0.7, 3.0, 11.0] {
            let (a, b, r) = (reference(t - h), reference(t + h), reference(t));
            for i in 0..3 {
                assert!(((b.q[i] - a.q[i]) / (2.0 * h) - r.qd[i]).abs() < 1e-8);
                assert!(((b.qd[i] - a.qd[i]) / (2.0 * h) - r.qdd[i]).abs() < 1e-8);
            }
        }
        assert_eq!(external_disturbance(0.0), [8.0, 11.0, 11.0]);
    }
}
