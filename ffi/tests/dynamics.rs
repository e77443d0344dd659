//! The C functions give the Rust functions' numbers (bit for bit: the same code) at random
//! states, with the URDF numbers and with a `Params` struct, and the controller through
//! the C ABI gives the Rust controller's torque and state derivative.

use fxt_control::{Controller, Dynamics, GeneratedModel, Measurement, Reference};
use fxt_ffi::paper_robot as m;
use fxt_ffi::{CGains, CMeasurement, CReference};

/// xorshift64*: uniform numbers in [-2, 2).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        4.0 * u - 2.0
    }
    fn vec(&mut self) -> [f64; 3] {
        [self.next(), self.next(), self.next()]
    }
}

fn flat(h: &[[f64; 3]; 3]) -> [f64; 9] {
    core::array::from_fn(|k| h[k / 3][k % 3])
}

#[test]
fn c_dynamics_equal_rust_at_random_states() {
    let spec = <m::G as GeneratedModel<3>>::specialized();
    let mut params = [0.0; m::PARAM_COUNT];
    assert_eq!(
        unsafe { m::fxt_paper_robot_params_default(params.as_mut_ptr()) },
        0
    );
    let param = <m::G as GeneratedModel<3>>::parametric(&params, 1.0).expect("36 numbers");
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..200 {
        let (q, qd, a) = (rng.vec(), rng.vec(), rng.vec());
        let (mut h, mut c, mut v, mut w) = ([0.0; 9], [0.0; 9], [0.0; 3], [0.0; 3]);
        unsafe {
            assert_eq!(
                m::fxt_paper_robot_mass_matrix(q.as_ptr(), h.as_mut_ptr()),
                0
            );
            assert_eq!(h, flat(&spec.mass_matrix(&q)));
            let p = params.as_ptr();
            assert_eq!(
                m::fxt_paper_robot_params_mass_matrix(p, q.as_ptr(), h.as_mut_ptr()),
                0
            );
            assert_eq!(h, flat(&param.mass_matrix(&q)));
            assert_eq!(
                m::fxt_paper_robot_coriolis_matrix(q.as_ptr(), qd.as_ptr(), c.as_mut_ptr()),
                0
            );
            assert_eq!(c, flat(&spec.coriolis_matrix(&q, &qd)));
            assert_eq!(
                m::fxt_paper_robot_mass_and_coriolis(
                    q.as_ptr(),
                    qd.as_ptr(),
                    h.as_mut_ptr(),
                    c.as_mut_ptr()
                ),
                0
            );
            let (hh, cc) = spec.mass_and_coriolis(&q, &qd);
            assert_eq!((h, c), (flat(&hh), flat(&cc)));
            assert_eq!(m::fxt_paper_robot_gravity(q.as_ptr(), v.as_mut_ptr()), 0);
            assert_eq!(v, spec.gravity_torque(&q));
            let tau = spec.inverse_dynamics(&q, &qd, &a);
            assert_eq!(
                m::fxt_paper_robot_inverse_dynamics(
                    q.as_ptr(),
                    qd.as_ptr(),
                    a.as_ptr(),
                    v.as_mut_ptr()
                ),
                0
            );
            assert_eq!(v, tau);
            assert_eq!(
                m::fxt_paper_robot_params_inverse_dynamics(
                    p,
                    q.as_ptr(),
                    qd.as_ptr(),
                    a.as_ptr(),
                    v.as_mut_ptr()
                ),
                0
            );
            assert_eq!(v, param.inverse_dynamics(&q, &qd, &a));
            assert_eq!(
                m::fxt_paper_robot_forward_dynamics(
                    q.as_ptr(),
                    qd.as_ptr(),
                    tau.as_ptr(),
                    v.as_mut_ptr()
                ),
                0
            );
            assert_eq!(v, spec.forward_dynamics(&q, &qd, &tau).expect("SPD H"));
            assert_eq!(
                m::fxt_paper_robot_params_forward_dynamics(
                    p,
                    q.as_ptr(),
                    qd.as_ptr(),
                    tau.as_ptr(),
                    v.as_mut_ptr()
                ),
                0
            );
            assert_eq!(v, param.forward_dynamics(&q, &qd, &tau).expect("SPD H"));
            assert_eq!(
                m::fxt_paper_robot_base_twist(
                    q.as_ptr(),
                    qd.as_ptr(),
                    w.as_mut_ptr(),
                    v.as_mut_ptr()
                ),
                0
            );
            assert_eq!(Some((w, v)), spec.floating_base_twist(&q, &qd));
        }
    }
}

#[test]
fn c_controller_equals_rust_controller() {
    let gains = CGains::from_rust(
        &fxt_control::FasmdobGains::paper_table2(),
        &fxt_control::NftsmGains::paper_table2(),
        &fxt_control::ArctanReachingGains::paper_table2(),
    );
    let rust = fxt_control::ObserverBasedController::new(
        fxt_control::Scaled::new(<m::G as GeneratedModel<3>>::specialized(), 0.8).expect("f > 0"),
        fxt_control::SlidingModeLaw::new(
            fxt_control::NftsmSurface::new(fxt_control::NftsmGains::paper_table2())
                .expect("Table 2 is defined"),
            fxt_control::ArctanReachingLaw::new(fxt_control::ArctanReachingGains::paper_table2())
                .expect("Table 2 is defined"),
        ),
        fxt_control::Fasmdob::new(fxt_control::FasmdobGains::paper_table2())
            .expect("Table 2 is defined"),
    );
    let mut rng = Rng(7);
    for _ in 0..50 {
        let (q, qd, qdd) = (rng.vec(), rng.vec(), rng.vec());
        let t = rng.next().abs();
        let r: Reference<3> = fxt_control::paper::reference(t);
        let cm = CMeasurement { t, q, qd, qdd };
        let cr = CReference {
            q: r.q,
            qd: r.qd,
            qdd: r.qdd,
        };
        let mm = Measurement { t, q, qd };
        let mut ctl = core::mem::MaybeUninit::<m::Controller>::uninit();
        let ctl = unsafe {
            assert_eq!(
                m::fxt_paper_robot_controller_init(ctl.as_mut_ptr(), &gains, 0.8, &cm, &cr),
                0
            );
            ctl.assume_init()
        };
        let x = rust.initial_state(&mm, &r);
        let want_tau = rust.torque(&mm, &r, &x).expect("finite");
        let mut tau = [0.0; 3];
        assert_eq!(
            unsafe { m::fxt_paper_robot_controller_torque(&ctl, &cm, &cr, tau.as_mut_ptr()) },
            0
        );
        // The C ABI's nominal model goes through the stage cache (one LDLᵀ of H per
        // state): equal to rounding, not bit for bit.
        for i in 0..3 {
            assert!((tau[i] - want_tau[i]).abs() <= 1e-10 * want_tau[i].abs().max(1.0));
        }
        let want_dx = rust
            .state_derivative(&mm, &r, &x, &tau, &qdd)
            .expect("finite");
        let mut dx = [0.0; m::STATE_LEN];
        assert_eq!(
            unsafe {
                m::fxt_paper_robot_controller_derivative(
                    &ctl,
                    &cm,
                    &cr,
                    tau.as_ptr(),
                    dx.as_mut_ptr(),
                )
            },
            0
        );
        for (i, v) in dx.iter().enumerate() {
            let want = fxt_control::StateVector::get(&want_dx, i);
            assert!(
                (v - want).abs() <= 1e-9 * want.abs().max(1.0),
                "dx[{i}]: {v} vs {want}"
            );
        }
    }
}

/// A controller initialised with `gains` at a fixed state, and that state.
fn initialised(gains: &m::Gains) -> (m::Controller, CMeasurement<3>, CReference<3>) {
    let r: Reference<3> = fxt_control::paper::reference(0.5);
    let cm = CMeasurement {
        t: 0.5,
        q: [0.1, 0.3, -0.3],
        qd: [0.1, 0.2, 0.3],
        qdd: [0.0; 3],
    };
    let cr = CReference {
        q: r.q,
        qd: r.qd,
        qdd: r.qdd,
    };
    let mut ctl = core::mem::MaybeUninit::<m::Controller>::uninit();
    let status =
        unsafe { m::fxt_paper_robot_controller_init(ctl.as_mut_ptr(), gains, 0.8, &cm, &cr) };
    assert_eq!(status, 0);
    (unsafe { ctl.assume_init() }, cm, cr)
}

fn torque(ctl: &m::Controller, cm: &CMeasurement<3>, cr: &CReference<3>) -> (i32, [f64; 3]) {
    let mut tau = [f64::NAN; 3];
    let status = unsafe { m::fxt_paper_robot_controller_torque(ctl, cm, cr, tau.as_mut_ptr()) };
    (status, tau)
}

#[test]
fn gains_changed_after_init_are_validated_again() {
    let table2 = CGains::from_rust(
        &fxt_control::FasmdobGains::paper_table2(),
        &fxt_control::NftsmGains::paper_table2(),
        &fxt_control::ArctanReachingGains::paper_table2(),
    );
    let mut other = table2;
    other.surface.g1[0] = 0.6;
    other.surface.omega_e[1] = 0.2;
    let (fresh, cm, cr) = initialised(&other);
    let want = torque(&fresh, &cm, &cr);
    assert_eq!(want.0, 0);

    // Valid gains written in place: the same torque as a controller initialised with them.
    let (mut ctl, _, _) = initialised(&table2);
    assert_ne!(torque(&ctl, &cm, &cr).1, want.1);
    ctl.gains = other;
    assert_eq!(torque(&ctl, &cm, &cr), want);
    // `_step` stores them as validated (fingerprint and H1, H2 as the init's).
    let mut tau = [0.0; 3];
    let status =
        unsafe { m::fxt_paper_robot_controller_step(&mut ctl, &cm, &cr, 1e-3, tau.as_mut_ptr()) };
    assert_eq!(status, 0);
    assert_eq!(tau, want.1);
    assert_eq!(ctl.gains_fingerprint, fresh.gains_fingerprint);
    assert_eq!((ctl.h1, ctl.h2), (fresh.h1, fresh.h2));

    // A gain that makes the law undefined, written in place: refused, nothing written.
    let (mut ctl, _, _) = initialised(&table2);
    ctl.gains.surface.omega_e[2] = 0.0;
    assert_eq!(torque(&ctl, &cm, &cr).0, fxt_ffi::Status::BadGain as i32);
    let before = ctl;
    let status =
        unsafe { m::fxt_paper_robot_controller_step(&mut ctl, &cm, &cr, 1e-3, tau.as_mut_ptr()) };
    assert_eq!(status, fxt_ffi::Status::BadGain as i32);
    assert_eq!(ctl, before);
}

#[test]
fn gains_fingerprint_changes_with_any_single_gain() {
    let g = CGains::from_rust(
        &fxt_control::FasmdobGains::paper_table2(),
        &fxt_control::NftsmGains::paper_table2(),
        &fxt_control::ArctanReachingGains::paper_table2(),
    );
    let base = fxt_ffi::controller::gains_fingerprint(&g);
    let mut changed = g;
    changed.reaching.v3[2] = f64::from_bits(0.5f64.to_bits() ^ 1); // last bit of the last gain
    assert_ne!(fxt_ffi::controller::gains_fingerprint(&changed), base);
    let mut changed = g;
    changed.observer.omega_obs[0] = -g.observer.omega_obs[0]; // the sign bit of the first
    assert_ne!(fxt_ffi::controller::gains_fingerprint(&changed), base);
    let mut swapped = g;
    (swapped.reaching.k4[0], swapped.reaching.k4[1]) = (g.reaching.k4[1], g.reaching.k4[0]);
    assert_ne!(fxt_ffi::controller::gains_fingerprint(&swapped), base);
}
