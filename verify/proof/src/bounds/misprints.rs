//! The misprints in the paper's bound formulas, with their corrections (derivations in
//! `docs/bounds.md`; each correction has a test in `bounds::tests`).

use serde::Serialize;

/// A misprint in a bound formula of the paper, and its correction.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Misprint {
    /// Equation.
    pub location: &'static str,
    /// As printed.
    pub printed: &'static str,
    /// Corrected.
    pub corrected: &'static str,
    /// Why / effect.
    pub effect: &'static str,
}

/// Every misprint in the bound formulas.
pub const MISPRINTS: &[Misprint] = &[
    Misprint {
        location: "Lemma 1 (3)",
        printed: "T <= 1/(alpha eta (1-p)) + 1/(beta eta (1-v))",
        corrected: "T <= 1/(alpha eta (p-1)) + 1/(beta eta (1-v))",
        effect: "with p > 1 the printed first term is negative; integrating V' = -eta(alpha V^p + beta V^v) over [1,inf) gives 1/(alpha eta (p-1))",
    },
    Misprint {
        location: "(25)-(26)",
        printed: "(v1+1)/2 > 1 and 0 < (v2+1)/2 < 1",
        corrected: "(v1+1)/2 < 1 < (v2+1)/2, since 0 < v1 < 1 < v2 (18) (Table 2: v1 = 0.5, v2 = 1.2)",
        effect: "with the true exponents the integrals written in (31) diverge; their closed forms are still valid bounds once the signs are fixed (next entry)",
    },
    Misprint {
        location: "(31), (33): T_s1, T_s2, T_s3",
        printed: "2 ln(1 + K5/L4)/(K5(1-v2)) + 2/(L3(v1-1)) (gamma0 placed per form)",
        corrected: "2 ln(1 + K5/L4)/(K5(v2-1)) + 2/(L3(1-v1)) (signs fixed, pairing kept; L3, L4 here = Lambda1, Lambda2 of (26))",
        effect: "= int_0^1 dV/(Lambda1 V^q) + int_1^inf dV/(K5 V + Lambda2 V^p), a valid bound; as printed both terms are negative for Table 2",
    },
    Misprint {
        location: "(26)",
        printed: "L3i = (L1i/Pi) 2^((v1i+1)/2), L4i = (L2i/Pi) 2^((v2i+1)/2)",
        corrected: "rename to Lambda1, Lambda2 (they clash with the gains L3, L4 of (19)); (26) holds with '<=' for P(s) <= L3 pi/2",
        effect: "notation; the bounds use the worst case P = L3 pi/2",
    },
    Misprint {
        location: "(43): T_e2",
        printed: "2/(2^((b1+1)/2) K2 eta_s (1-b1)) + 2/(2^((g1+1)/2) K3 eta_s (1-g1))",
        corrected: "2/(2^((b1+1)/2) K2 eta_s (b1-1)) + 2/(2^((g1+1)/2) K3 eta_s (1-g1))",
        effect: "inherited from Lemma 1 (3); the printed first term is negative",
    },
    Misprint {
        location: "(42)",
        printed: "|e| <= min(omega, ...): the Case 2 region capped at omega",
        corrected: "the Case 2 region where it is >= omega_e; below omega_e the inner branch of (14) decides (exact F)",
        effect: "Case 2 (|e| >= omega_e) says nothing inside omega_e, and nothing brings e inside omega_e when its own region is larger",
    },
    Misprint {
        location: "(A16), (A17): T_v1, T_v2, T_v3",
        printed: "2 ln(1 + K_v3/K_v2)/(K_v3 (gamma-1)) + 2/(rho_v K_v4 (1-eta)) (rho_v placed per form)",
        corrected: "2 ln(1 + K_v3/K_v2)/(K_v3 (1-gamma)) + 2/(rho_v K_v4 (eta-1)) (rho_v placed per form)",
        effect: "both printed terms are negative (gamma < 1 < eta)",
    },
    Misprint {
        location: "(A10)-(A11)",
        printed: "(1/2)chi_tilde^2 in place of chi_tilde^2/(2 mu)",
        corrected: "multiply K_v4, K_v2, K_v3 by min(1, mu^((eta+1)/2)), min(1, mu^((gamma+1)/2)), min(1, mu)",
        effect: "(A11) holds as printed only for mu >= 1 (Table 2: mu = 7, 4, 5, no change)",
    },
    Misprint {
        location: "(A6)",
        printed: "by Young's inequality, k1 chi_tilde chi_hat <= -k1 chi_tilde^2 + k1 chi^2",
        corrected: "true because chi_hat >= 0 (it is equivalent to chi_tilde <= chi), not by Young's inequality",
        effect: "none; the observer's direct bound uses the same chi_hat >= 0",
    },
    Misprint {
        location: "(A7)",
        printed: "- (|T_dot| - chi)|sigma|",
        corrected: "+ (|T_dot| - chi)|sigma| <= 0",
        effect: "sign slip; (A8) is right",
    },
    Misprint {
        location: "after (A14)",
        printed: "rho_v > 0",
        corrected: "0 < rho_v < 1",
        effect: "(A12)-(A14) and (A18) need 1 - rho_v > 0",
    },
    Misprint {
        location: "(39): T_e1",
        printed: "2/(2K1(1-g1)) ln(1 + 2K1/(2^((g1+1)/2) K3)) + 2/(2^((b1+1)/2) K2 (b1-1))",
        corrected: "unchanged (correct)",
        effect: "none",
    },
];
