//! Error reporting and state layout of the composed controllers.

mod common;

use common::ConstInertia;
use fxt_control::controller::presets::{fasmdob_nftsmc, FasmdobNftsmc};
use fxt_control::paper::{self, PaperGains};
use fxt_control::{ControlError, Controller, Measurement, StateVector};

fn model() -> ConstInertia<3> {
    ConstInertia {
        h: [[2.0, 0.3, 0.1], [0.3, 1.0, 0.2], [0.1, 0.2, 0.5]],
    }
}

#[test]
fn state_layout_and_labels() {
    let ctrl = fasmdob_nftsmc(model(), &PaperGains::paper_table2()).unwrap();
    let m = Measurement {
        t: 0.0,
        q: [0.1, 0.2, 0.3],
        qd: [0.4, 0.5, 0.6],
    };
    let x = ctrl.initial_state(&m, &paper::reference(0.0));
    type S = <FasmdobNftsmc<ConstInertia<3>, 3> as Controller<3>>::State;
    assert_eq!(S::LEN, 9);
    let names: Vec<_> = (0..S::LEN)
        .map(|i| (S::label(i).name, S::label(i).index))
        .collect();
    assert_eq!(names[0], ("phi", 0));
    assert_eq!(names[4], ("t_hat", 1));
    assert_eq!(names[8], ("chi_hat", 2));
    // φ(0) = q̇(0), T̂(0) = χ̂(0) = 0.
    assert_eq!(x.observer.phi, m.qd);
    let mut buf = [0.0; 9];
    x.copy_to(&mut buf);
    assert_eq!(&buf[..3], &m.qd);
    assert!(buf[3..].iter().all(|&v| v == 0.0));
    let d = ctrl.diagnostics(&m, &paper::reference(0.0), &x);
    assert!(d.s.is_some() && d.s_tilde.is_some() && d.t_hat.is_some() && d.chi_hat.is_some());
    assert_eq!(d.e_hat, Some([0.0; 3]));
    assert_eq!(ctrl.name(), "FASMDOB-NFTSMC");
}

#[test]
fn errors_name_the_quantity() {
    let ctrl = fasmdob_nftsmc(model(), &PaperGains::paper_table2()).unwrap();
    let r = paper::reference(0.0);
    let mut m = Measurement {
        t: 0.0,
        q: [0.0; 3],
        qd: [0.0; 3],
    };
    let x = ctrl.initial_state(&m, &r);
    m.qd[1] = f64::NAN;
    match ctrl.torque(&m, &r, &x) {
        Err(ControlError::NonFinite {
            quantity, index, ..
        }) => {
            assert_eq!(quantity, "sliding variable s");
            assert_eq!(index, 1);
        }
        other => panic!("{other:?}"),
    }
    // Singular nominal inertia surfaces as SingularInertia from the observer's f₀.
    let singular = ConstInertia {
        h: [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
    };
    let ctrl = fasmdob_nftsmc(singular, &PaperGains::paper_table2()).unwrap();
    let m = Measurement {
        t: 0.0,
        q: [0.0; 3],
        qd: [0.0; 3],
    };
    let x = ctrl.initial_state(&m, &r);
    let tau = ctrl.torque(&m, &r, &x).unwrap();
    let err = ctrl
        .state_derivative(&m, &r, &x, &tau, &[0.0; 3])
        .unwrap_err();
    assert!(matches!(err, ControlError::SingularInertia(s) if s.pivot == 1));
    let msg = err.to_string();
    assert!(msg.contains("pivot 1"), "{msg}");
    #[cfg(feature = "std")]
    {
        let e: &dyn std::error::Error = &err;
        assert!(e.source().is_some());
    }
}

#[test]
fn gain_error_messages_name_field_index_value() {
    let mut g = PaperGains::paper_table2();
    g.surface.omega_e[2] = -0.05;
    let err = fasmdob_nftsmc(model(), &g).map(|_| ()).unwrap_err();
    assert_eq!((err.field, err.index, err.value), ("omega_e", 2, -0.05));
    let msg = err.to_string();
    assert!(msg.contains("NftsmGains.omega_e[2] = -0.05"), "{msg}");
    assert!(msg.contains("undefined"), "{msg}");
}
