use super::observer::{observer_coefficients, observer_forms, paper_system};
use super::reaching::reaching_forms;
use super::*;
use fxt_control::{ArctanReachingGains, FasmdobGains, NftsmGains};
use std::f64::consts::FRAC_PI_2;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// xorshift64* in `[lo, hi)`.
struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.uniform(lo.ln(), hi.ln()).exp()
    }
}

/// A random gain set inside every range the paper states.
fn random_gains(r: &mut Rng) -> PaperGains<1> {
    let mut g = PaperGains::<1> {
        observer: FasmdobGains::paper_table2_uniform(0),
        surface: NftsmGains {
            k1: [1.0],
            k2: [1.0],
            k3: [1.0],
            b1: [1.2],
            g1: [0.7],
            g2: [1.3],
            big_b1: [0.1],
            omega_e: [0.05],
        },
        reaching: ArctanReachingGains {
            k4: [1.0],
            l1: [1.0],
            l2: [1.0],
            v1: [0.5],
            v2: [1.2],
            l3: [1.0],
            l4: [1.0],
            v3: [0.5],
        },
    };
    let o = &mut g.observer;
    o.alpha_s[0] = r.log_uniform(1e-2, 1e2);
    o.beta_s[0] = r.log_uniform(1e-2, 1e2);
    o.k_s[0] = r.log_uniform(1e-2, 1e3);
    o.k1[0] = r.log_uniform(1e-2, 1e3);
    o.mu[0] = r.log_uniform(1e-2, 1e2);
    o.eta[0] = r.uniform(1.02, 3.0);
    o.gamma[0] = r.uniform(0.05, 0.98);
    let s = &mut g.surface;
    s.k1[0] = r.log_uniform(1e-2, 1e2);
    s.k2[0] = r.log_uniform(1e-2, 1e2);
    s.k3[0] = r.log_uniform(1e-2, 1e2);
    s.b1[0] = r.uniform(1.02, 3.0);
    s.g1[0] = r.uniform(0.51, 0.99);
    let c = &mut g.reaching;
    c.k4[0] = r.log_uniform(1e-2, 1e2);
    c.l1[0] = r.log_uniform(1e-2, 1e2);
    c.l2[0] = r.log_uniform(1e-2, 1e2);
    c.v1[0] = r.uniform(0.02, 0.98);
    c.v2[0] = r.uniform(1.02, 3.0);
    c.l3[0] = r.uniform(0.64, 5.0);
    g
}

fn random_constants(r: &mut Rng) -> ProofConstants {
    ProofConstants {
        gamma0: r.uniform(0.05, 0.95),
        rho_v: r.uniform(0.05, 0.95),
        eta_s: r.uniform(0.05, 0.95),
    }
}

fn phases(b: &Bounds) -> [&PhaseBound; 5] {
    [
        &b.observer,
        &b.observer_paper_system,
        &b.reaching,
        &b.sliding_e1,
        &b.sliding_e2,
    ]
}

fn all_forms(b: &Bounds) -> impl Iterator<Item = &FormBound> {
    phases(b).into_iter().flat_map(|p| p.forms.iter().flatten())
}

/// Table 2 and 50 random gain sets with random proof constants.
fn samples() -> Vec<(PaperGains<1>, ProofConstants)> {
    let mut r = Rng(7);
    let mut v = vec![(
        gains_file_resize(&PaperGains::paper_table2()),
        ProofConstants::default(),
    )];
    for _ in 0..50 {
        v.push((random_gains(&mut r), random_constants(&mut r)));
    }
    v
}

fn gains_file_resize(g: &PaperGains<3>) -> PaperGains<1> {
    fxt_sim::gains_file::resize::<3, 1>(g)
}

#[test]
fn corrected_formulas_are_the_printed_pairings_of_the_comparison_systems() {
    // Each corrected closed form (written out as in the paper) equals the split of its
    // form's comparison system that the paper's printed formula evaluates: linear term
    // below 1 for (A16) and (39), above 1 for (31)/(33), no linear term for (43).
    for (g, k) in samples() {
        let b = bounds(&g, &k);
        let paper_obs = observer_forms(&paper_system(&g.observer, 0), k.rho_v);
        for (f, s) in b.observer.forms[0].iter().zip(&paper_obs) {
            assert!(
                rel(f.corrected, s.split_low_linear()) < 1e-12,
                "{}",
                f.label
            );
        }
        for f in &b.reaching.forms[0] {
            let split = f.system.split_high_linear();
            assert!(
                rel(f.corrected, split) < 1e-12,
                "{}: {} vs {split}",
                f.label,
                f.corrected
            );
            // and that split is the sum of its two sub-integrals, by quadrature.
            let s = f.system;
            let lo = Comparison {
                a: 0.0,
                b: 0.0,
                ..s
            }
            .integral(0.0, 1.0);
            let hi = Comparison { c: 0.0, ..s }.integral(1.0, f64::INFINITY);
            assert!(rel(lo + hi, split) < 1e-10, "{}", f.label);
        }
        let e1 = &b.sliding_e1.forms[0][0];
        assert!(rel(e1.corrected, e1.system.split_low_linear()) < 1e-12);
        let e2 = &b.sliding_e2.forms[0][0];
        assert!(rel(e2.corrected, e2.system.split_at(1.0)) < 1e-12);
    }
}

#[test]
fn table2_printed_formulas_are_negative_corrected_are_not() {
    let b = bounds(&PaperGains::paper_table2(), &ProofConstants::default());
    for i in 0..3 {
        // (A16)/(A17), (31)/(33), (43): negative as printed.
        for f in b.observer.forms[i].iter().chain(&b.reaching.forms[i]) {
            assert!(f.as_printed < 0.0, "{}: {}", f.label, f.as_printed);
        }
        assert!(b.sliding_e2.as_printed[i] < 0.0);
        // (39) is right as printed.
        assert_eq!(b.sliding_e1.as_printed[i], b.sliding_e1.corrected[i]);
        assert!(b.sliding_e1.as_printed[i] > 0.0);
    }
    // Reaching, corrected = printed (33) with its signs fixed, gamma0 = 0.5, K5 = 2K4,
    // P = L3 pi/2: coordinate 0 (K4 = L1 = L2 = 1) by hand, T_s2 dominates.
    let l1 = 2f64.powf(0.75) / FRAC_PI_2;
    let l2 = 2f64.powf(1.1) / FRAC_PI_2;
    let t_s2 = 2.0 * (1.0 + 2.0 / l2).ln() / (2.0 * 0.2) + 2.0 / (0.5 * l1 * 0.5);
    assert!(rel(b.reaching.corrected[0], t_s2) < 1e-12);
    for (got, want) in b.reaching.corrected.iter().zip([11.984, 5.992, 5.992]) {
        assert!((got - want).abs() < 5e-4, "corrected T_m {got} vs {want}");
    }
    // Observer (A11): K_v4 = 2^-0.1 (capped), K_v2 = 1 (capped), K_v3 = 20; T_v2 dominates.
    let t_v2 = 2.0 * (21f64).ln() / (20.0 * 0.3) + 2.0 / (0.5 * 2f64.powf(-0.1) * 0.2);
    assert!(rel(b.observer.corrected[0], t_v2) < 1e-12);
    // (A11)'s own tightest split: at most the split at 1 with the linear term on both
    // sides (4.06 s), at least its exact bound (3.969 s).
    let p = &b.observer_paper_system;
    assert!(p.tightest[0] <= 4.06 && p.tightest[0] >= p.exact[0]);
    assert!((p.exact[0] - 3.969).abs() < 1e-3, "{}", p.exact[0]);
}

#[test]
fn exact_tightest_corrected_are_ordered_for_random_valid_gains() {
    let mut r = Rng(0x5eed);
    for n in 0..300 {
        let g = random_gains(&mut r);
        let k = random_constants(&mut r);
        let b = bounds(&g, &k);
        for f in all_forms(&b) {
            let tol = 1.0 + 1e-12;
            assert!(
                f.exact > 0.0 && f.exact.is_finite(),
                "set {n}, {}: exact {}",
                f.label,
                f.exact
            );
            assert!(
                f.exact <= f.tightest * tol && f.tightest <= f.corrected * tol,
                "set {n}, {}: exact {} tightest {} corrected {} ({:?})",
                f.label,
                f.exact,
                f.tightest,
                f.corrected,
                f.system
            );
        }
        for p in phases(&b) {
            assert!(p.exact[0] <= p.tightest[0] * (1.0 + 1e-12));
            assert!(p.tightest[0] <= p.corrected[0] * (1.0 + 1e-12));
        }
        // The direct observer system dominates (A11)'s coefficient-wise.
        assert!(b.observer.exact[0] <= b.observer_paper_system.exact[0] * (1.0 + 1e-12));
    }
}

#[test]
fn exact_bound_is_the_settling_time_of_the_comparison_ode() {
    // Independent of the quadrature: integrate V̇ = −(aV + bV^p + cV^q) in x = ln V with RK4
    // from V0 = 1e8 down to V = 1e-8 and compare the elapsed time with ∫_{1e-8}^{1e8}.
    for s in [
        Comparison {
            a: 2.0,
            b: 1.3646,
            p: 1.1,
            c: 1.0706,
            q: 0.75,
        },
        Comparison {
            a: 0.0,
            b: 0.5,
            p: 1.6,
            c: 2.0,
            q: 0.3,
        },
        Comparison {
            a: 20.0,
            b: 0.47,
            p: 1.1,
            c: 1.0,
            q: 0.85,
        },
    ] {
        let rhs = |x: f64| -s.rate(x.exp()) / x.exp();
        let (x_end, mut x, mut t) = ((1e-8f64).ln(), (1e8f64).ln(), 0.0);
        while x > x_end {
            // Step so that x changes by about 0.01 (the ODE is stiff near V = 0).
            let h = 0.01 / rhs(x).abs();
            let k1 = rhs(x);
            let k2 = rhs(x + 0.5 * h * k1);
            let k3 = rhs(x + 0.5 * h * k2);
            let k4 = rhs(x + h * k3);
            let dx = h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            if x + dx < x_end {
                t += h * (x_end - x) / dx; // last partial step (linear)
                break;
            }
            x += dx;
            t += h;
        }
        let quad = s.integral(1e-8, 1e8);
        assert!(rel(t, quad) < 1e-6, "{s:?}: ODE {t} vs quadrature {quad}");
        assert!(quad < s.least_bound());
    }
}

#[test]
fn lemma1_corrected_form_is_the_a_zero_split_bound() {
    // Lemma 1 (3) corrected: T ≤ 1/(αη(p−1)) + 1/(βη(1−v)) for V̇ ≤ −η(αV^p + βV^v).
    let (alpha, beta, p, v, eta) = (1.7, 0.4, 1.4, 0.6, 0.5);
    let s = Comparison {
        a: 0.0,
        b: eta * alpha,
        p,
        c: eta * beta,
        q: v,
    };
    let corrected = 1.0 / (alpha * eta * (p - 1.0)) + 1.0 / (beta * eta * (1.0 - v));
    let printed = 1.0 / (alpha * eta * (1.0 - p)) + 1.0 / (beta * eta * (1.0 - v));
    assert!(rel(s.split_low_linear(), corrected) < 1e-14);
    assert!(rel(s.split_at(1.0), corrected) < 1e-14);
    assert!(s.least_bound() < s.tightest() && s.tightest() < corrected);
    // The printed first term is negative: it subtracts time.
    assert!(1.0 / (alpha * eta * (1.0 - p)) < 0.0 && printed < corrected);
    assert!(
        rel(
            s.least_bound(),
            beta_closed_form(eta * alpha, p, eta * beta, v)
        ) < 1e-11
    );
}

#[test]
fn forms_move_the_split_constant_onto_one_term_each() {
    let base = Comparison {
        a: 2.0,
        b: 3.0,
        p: 1.1,
        c: 5.0,
        q: 0.85,
    };
    let obs = observer_forms(&base, 0.3);
    assert_eq!(
        [obs[0].a, obs[1].b, obs[2].c],
        [0.3 * 2.0, 0.3 * 3.0, 0.3 * 5.0]
    );
    let rea = reaching_forms(&base, 0.4);
    assert_eq!(
        [rea[0].a, rea[1].c, rea[2].b],
        [0.4 * 2.0, 0.4 * 5.0, 0.4 * 3.0]
    );
    for f in obs.iter().chain(&rea) {
        let changed = [f.a != base.a, f.b != base.b, f.c != base.c];
        assert_eq!(changed.iter().filter(|c| **c).count(), 1, "{f:?}");
    }
}

#[test]
fn observer_mu_correction_only_below_one() {
    let mut g = FasmdobGains::<1>::paper_table2_uniform(0);
    let c = observer_coefficients(&g, 0);
    assert_eq!(c.mu_factors, [1.0; 3]);
    g.mu[0] = 0.25;
    let c = observer_coefficients(&g, 0);
    assert!(rel(c.mu_factors[0], 0.25f64.powf(1.1)) < 1e-15);
    assert!(rel(c.mu_factors[2], 0.25) < 1e-15);
    let s = paper_system(&g, 0);
    assert!(rel(s.a, c.kv3 * 0.25) < 1e-15 && rel(s.b, c.kv4 * 0.25f64.powf(1.1)) < 1e-15);
}

#[test]
fn constants_checks_and_regions() {
    let k = ProofConstants {
        rho_v: 1.5,
        ..Default::default()
    };
    let bad: Vec<_> = k.checks().into_iter().filter(|c| !c.ok).collect();
    assert_eq!(bad.len(), 1);
    assert_eq!(bad[0].name, "rho_v");
    let g = PaperGains::paper_table2();
    let d = DisturbanceBounds {
        t_max: vec![10.0; 3],
        t_rate_max: vec![1.0; 3],
        t_jump: vec![],
        time_scale: crate::bounds::PREMISE_TIME_SCALE,
    };
    let r = regions(&g, &ProofConstants::default(), &d);
    // Direct observer region: min(χ/((1−ρ)K_s), (χ/((1−ρ)α))^{1/η}, (χ/((1−ρ)β))^{1/γ})
    // = min(1/20, (1/7.5)^{1/1.2}, (1/7.5)^{1/0.7}).
    let sigma = (1.0f64 / 20.0).min((1.0f64 / 7.5).powf(1.0 / 0.7));
    assert!(rel(r.observer_sigma[0], sigma) < 1e-14);
    // (A18) of V3 cannot fall below χ/√(1−ρ) = √2: the floor the direct region removes.
    assert!(r.observer_sigma_paper[0] >= 2f64.sqrt());
    // Π_s at χ = 1: ½ + ½^1.1 + ½^0.85 + 10.
    let pi = 0.5 + 0.5f64.powf(1.1) + 0.5f64.powf(0.85) + 10.0;
    assert!(rel(r.pi_s[0], pi) < 1e-14);
    // (34) without observer, form (27): χ̄/(K4(1−γ0)) = 20 bounds the min from above.
    assert!(r.reaching_s_without_observer[0] <= 20.0 * (1.0 + 1e-14));
    assert!(r.reaching_s[0] < r.reaching_s_without_observer[0]);
    assert!(r.sliding_e_printed.iter().all(|e| *e > 0.0 && *e <= 0.05));
}
