//! ns per call through the C ABI against the same Rust call, on the paper's robot:
//! the mass matrix, the forward dynamics and the controller torque, the cost of
//! validating the gains (done once, by `_controller_init`) and of the fingerprint of the
//! gains that each controller call compares with the one stored at validation.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fxt_control::{Dynamics, GeneratedModel};
use fxt_ffi::paper_robot as m;
use fxt_ffi::{CGains, CMeasurement, CReference};

fn table2() -> m::Gains {
    CGains::from_rust(
        &fxt_control::FasmdobGains::paper_table2(),
        &fxt_control::NftsmGains::paper_table2(),
        &fxt_control::ArctanReachingGains::paper_table2(),
    )
}

fn bench(c: &mut Criterion) {
    let model = <m::G as GeneratedModel<3>>::specialized();
    let q = [0.1, 0.3, -0.3];
    let qd = [0.1, 0.2, 0.3];
    let tau = [1.0, -2.0, 0.5];
    let mut out9 = [0.0; 9];
    let mut out3 = [0.0; 3];
    c.bench_function("mass_matrix rust", |b| {
        b.iter(|| model.mass_matrix(black_box(&q)))
    });
    c.bench_function("mass_matrix c_abi", |b| {
        b.iter(|| unsafe {
            m::fxt_paper_robot_mass_matrix(black_box(q.as_ptr()), out9.as_mut_ptr())
        })
    });
    c.bench_function("forward_dynamics rust", |b| {
        b.iter(|| model.forward_dynamics(black_box(&q), black_box(&qd), black_box(&tau)))
    });
    c.bench_function("forward_dynamics c_abi", |b| {
        b.iter(|| unsafe {
            m::fxt_paper_robot_forward_dynamics(
                black_box(q.as_ptr()),
                black_box(qd.as_ptr()),
                black_box(tau.as_ptr()),
                out3.as_mut_ptr(),
            )
        })
    });
    let meas = CMeasurement {
        t: 0.0,
        q,
        qd,
        qdd: [0.0; 3],
    };
    let r = fxt_control::paper::reference(0.0);
    let reference = CReference {
        q: r.q,
        qd: r.qd,
        qdd: r.qdd,
    };
    let gains = table2();
    let mut ctl = core::mem::MaybeUninit::<m::Controller>::uninit();
    let status = unsafe {
        m::fxt_paper_robot_controller_init(ctl.as_mut_ptr(), &gains, 0.8, &meas, &reference)
    };
    assert_eq!(status, 0);
    let ctl = unsafe { ctl.assume_init() };
    let rust = fxt_control::ObserverBasedController::new(
        fxt_control::Scaled::new(model, 0.8).expect("f > 0"),
        fxt_control::SlidingModeLaw::new(
            fxt_control::NftsmSurface::new(fxt_control::NftsmGains::paper_table2())
                .expect("Table 2 is defined"),
            fxt_control::ArctanReachingLaw::new(fxt_control::ArctanReachingGains::paper_table2())
                .expect("Table 2 is defined"),
        ),
        fxt_control::Fasmdob::new(fxt_control::FasmdobGains::paper_table2())
            .expect("Table 2 is defined"),
    );
    let x = {
        use fxt_control::Controller;
        let mm = fxt_control::Measurement { t: 0.0, q, qd };
        rust.initial_state(&mm, &r)
    };
    c.bench_function("controller_torque rust (controller built once)", |b| {
        use fxt_control::Controller;
        let mm = fxt_control::Measurement { t: 0.0, q, qd };
        b.iter(|| rust.torque(black_box(&mm), black_box(&r), black_box(&x)))
    });
    c.bench_function(
        "controller_torque rust (the C ABI's nominal model: Shared, a StageCache per call)",
        |b| {
            use fxt_control::Controller;
            let mm = fxt_control::Measurement { t: 0.0, q, qd };
            let (law, observer) = (*rust.law(), *rust.observer());
            b.iter(|| {
                let cache = fxt_control::StageCache::new();
                let nominal =
                    fxt_control::Scaled::new(fxt_control::Shared::new(model, &cache), 0.8)
                        .expect("f > 0");
                let shared = fxt_control::ObserverBasedController::new(nominal, law, observer);
                shared.torque(black_box(&mm), black_box(&r), black_box(&x))
            })
        },
    );
    c.bench_function("gains_check c_abi (validation, once per init)", |b| {
        b.iter(|| unsafe { m::fxt_paper_robot_gains_check(black_box(&gains)) })
    });
    c.bench_function("gains_fingerprint (per controller call)", |b| {
        b.iter(|| fxt_ffi::controller::gains_fingerprint(black_box(&gains)))
    });
    c.bench_function("controller_torque c_abi", |b| {
        b.iter(|| unsafe {
            m::fxt_paper_robot_controller_torque(
                black_box(&ctl),
                black_box(&meas),
                black_box(&reference),
                out3.as_mut_ptr(),
            )
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
