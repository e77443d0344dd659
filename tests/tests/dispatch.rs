//! Run-time instruction-set dispatch of large generated functions (`fxt_control::cpu`,
//! `fxt_codegen::emit::DISPATCH_MIN_OPS`): the baseline copy and the AVX2 copy are the
//! same source and must return bit-identical results, and the `Dynamics` method must
//! return the same as both. (The reference tests exercise the dispatched methods, i.e.
//! the AVX2 copy on a CPU that has it; this test also pins the baseline copy to it.)

use fxt_control::Dynamics;
use fxt_verify::timing::sample_states;

fn bits<const N: usize>(m: &[[f64; N]; N]) -> Vec<u64> {
    m.iter().flatten().map(|x| x.to_bits()).collect()
}

fn vbits<const N: usize>(v: &[f64; N]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Compares the trait method, the baseline copy and (when the CPU allows) the AVX2 copy
/// of every dispatched function of `$m` at pseudo-random states.
macro_rules! check_model {
    ($m:expr, $dof:expr) => {{
        let m = $m;
        let avx2 = fxt_control::cpu::has_avx2_fma();
        for (k, (q, qd)) in sample_states::<{ $dof }>(16, 7).into_iter().enumerate() {
            let qdd: [f64; $dof] = core::array::from_fn(|i| 0.3 * qd[i] - 0.1 * q[i]);
            let tau: [f64; $dof] = core::array::from_fn(|i| 0.5 * q[i] + qd[i]);
            let (h, c) = m.mass_and_coriolis_baseline(&q, &qd);
            let (th, tc) = m.mass_and_coriolis(&q, &qd);
            assert_eq!(bits(&th), bits(&h), "state {k}: H, trait vs baseline");
            assert_eq!(bits(&tc), bits(&c), "state {k}: C, trait vs baseline");
            let (hbb, bb) = m.mass_and_bias_baseline(&q, &qd);
            let (thb, tb) = m.mass_and_bias(&q, &qd);
            assert_eq!(
                bits(&thb),
                bits(&hbb),
                "state {k}: H of H + bias, trait vs baseline"
            );
            assert_eq!(vbits(&tb), vbits(&bb), "state {k}: bias, trait vs baseline");
            let hb = m.mass_matrix_baseline(&q);
            let cb = m.coriolis_matrix_baseline(&q, &qd);
            let ib = m.inverse_dynamics_baseline(&q, &qd, &qdd);
            let fb = m.forward_dynamics_baseline(&q, &qd, &tau).unwrap();
            assert_eq!(
                bits(&m.mass_matrix(&q)),
                bits(&hb),
                "state {k}: mass_matrix"
            );
            assert_eq!(
                bits(&m.coriolis_matrix(&q, &qd)),
                bits(&cb),
                "state {k}: coriolis_matrix"
            );
            assert_eq!(
                vbits(&m.inverse_dynamics(&q, &qd, &qdd)),
                vbits(&ib),
                "state {k}: inverse"
            );
            assert_eq!(
                vbits(&m.forward_dynamics(&q, &qd, &tau).unwrap()),
                vbits(&fb),
                "state {k}: forward"
            );
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                // SAFETY: the CPU supports AVX2 and FMA (checked above).
                let (ah, ac) = unsafe { m.mass_and_coriolis_avx2(&q, &qd) };
                assert_eq!(bits(&ah), bits(&h), "state {k}: H, AVX2 vs baseline");
                assert_eq!(bits(&ac), bits(&c), "state {k}: C, AVX2 vs baseline");
                let (abh, ab) = unsafe { m.mass_and_bias_avx2(&q, &qd) };
                assert_eq!(
                    bits(&abh),
                    bits(&hbb),
                    "state {k}: H + bias, AVX2 vs baseline"
                );
                assert_eq!(vbits(&ab), vbits(&bb), "state {k}: bias, AVX2 vs baseline");
                let ai = unsafe { m.inverse_dynamics_avx2(&q, &qd, &qdd) };
                assert_eq!(
                    vbits(&ai),
                    vbits(&ib),
                    "state {k}: inverse, AVX2 vs baseline"
                );
                let af = unsafe { m.forward_dynamics_avx2(&q, &qd, &tau) }.unwrap();
                assert_eq!(
                    vbits(&af),
                    vbits(&fb),
                    "state {k}: forward, AVX2 vs baseline"
                );
            }
            // A sanity anchor, so that agreeing garbage would not pass: H is symmetric
            // positive on the diagonal.
            for i in 0..$dof {
                assert!(h[i][i] > 0.0, "state {k}: H[{i}][{i}] = {}", h[i][i]);
                for j in 0..$dof {
                    assert_eq!(h[i][j].to_bits(), h[j][i].to_bits());
                }
            }
        }
        avx2
    }};
}

#[test]
fn floating_7dof_paths_agree_bit_for_bit() {
    use fxt_tests::floating_7dof as m;
    let avx2 = check_model!(m::Specialized, m::DOF);
    check_model!(m::Model::default(), m::DOF);
    if !avx2 {
        eprintln!("this CPU has no AVX2/FMA: only the baseline copy was compared");
    }
}

#[test]
fn dual_iiwa_paths_agree_bit_for_bit() {
    use fxt_tests::dual_iiwa as m;
    check_model!(m::Specialized, m::DOF);
}
