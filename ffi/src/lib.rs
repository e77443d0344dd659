//! # fxt-ffi
//!
//! The C ABI of FXT: for every generated model of `fxt-generated` (one per file pair in
//! `model/`), `extern "C"` functions prefixed `fxt_<model>_` for the dynamics of (1) —
//! `H(q)`, `C(q, q̇)`, `g(q)`, inverse and forward dynamics, the free-floating base twist,
//! with the URDF's numbers folded in or with a `Params` struct — and the paper's
//! FASMDOB-NFTSMC controller (8)–(21) as a fixed-size struct with `init`, `torque`,
//! `derivative` and `step` functions. The header `include/fxt_ffi.h` is written by
//! [`header::render`] and kept fresh by the `header` test; `docs/c-api.md` is the user guide.
//!
//! **Errors.** Every entry point returns an `fxt_status` ([`Status`]): it checks its
//! pointers, the finiteness of its inputs, the model tag of its structs and the gains, and
//! writes its outputs only on success. Nothing is meant to panic; as a last resort each
//! entry point runs under `catch_unwind` and reports [`Status::Internal`]. Decision: the
//! library keeps `panic = "unwind"` (so that the guard works) rather than `abort`, which
//! would turn a bug into the death of the flight software's process.
//!
//! **Memory and threads.** No heap, no globals: every function works on the caller's
//! structs and arrays only, so calls on different structs may run concurrently.
//!
//! **Per model.** The build script lists the models of `fxt-generated` and invokes
//! `c_model!` once for each, so a model added to `model/` gets its functions (and, after
//! `FXT_BLESS=1 cargo test -p fxt-ffi --test header`, its section of the header).

pub mod controller;
pub mod dynamics;
pub mod header;
pub mod io;
pub mod status;

pub use controller::{CController, CGains, CMeasurement, CReference};
pub use header::ModelDesc;
pub use status::{fxt_status_message, Status};

/// The functions and types of one model (the build script's invocations are in
/// `$OUT_DIR/c_models.rs`).
macro_rules! c_model {
    (
        $m:ident, $tag:literal,
        mass_matrix = $mass_matrix:ident,
        coriolis_matrix = $coriolis_matrix:ident,
        mass_and_coriolis = $mass_and_coriolis:ident,
        gravity = $gravity:ident,
        inverse_dynamics = $inverse_dynamics:ident,
        forward_dynamics = $forward_dynamics:ident,
        base_twist = $base_twist:ident,
        params_default = $params_default:ident,
        params_mass_matrix = $params_mass_matrix:ident,
        params_coriolis_matrix = $params_coriolis_matrix:ident,
        params_gravity = $params_gravity:ident,
        params_inverse_dynamics = $params_inverse_dynamics:ident,
        params_forward_dynamics = $params_forward_dynamics:ident,
        params_base_twist = $params_base_twist:ident,
        gains_check = $gains_check:ident,
        controller_init = $controller_init:ident,
        controller_torque = $controller_torque:ident,
        controller_derivative = $controller_derivative:ident,
        controller_step = $controller_step:ident
    ) => {
        /// The C functions and structs of this model (see the header for their contracts).
        #[allow(clippy::missing_safety_doc)]
        pub mod $m {
            use crate::controller::{self, CController, CGains, CMeasurement, CReference};
            use crate::dynamics;
            use crate::status::guard;
            use fxt_control::StateVector;
            use fxt_generated::$m as model;

            /// The model's marker type.
            pub type G = model::Generated;
            /// Degrees of freedom.
            pub const DOF: usize = model::DOF;
            /// Number of URDF parameters (`fxt_<model>_params`).
            pub const PARAM_COUNT: usize = model::PARAM_COUNT;
            /// Length of the controller state `x`.
            pub const STATE_LEN: usize = <controller::State<DOF> as StateVector>::LEN;
            /// Tag of an initialised controller of this model.
            pub const TAG: u64 = $tag;
            /// `fxt_<model>_gains`.
            pub type Gains = CGains<DOF>;
            /// `fxt_<model>_controller`.
            pub type Controller = CController<DOF, STATE_LEN>;
            /// `fxt_<model>_measurement`.
            pub type Measurement = CMeasurement<DOF>;
            /// `fxt_<model>_reference`.
            pub type Reference = CReference<DOF>;

            fn urdf() -> model::Specialized {
                model::Specialized
            }

            /// What the header says about this model.
            pub fn describe() -> crate::ModelDesc {
                crate::header::describe::<G, DOF, STATE_LEN>(
                    stringify!($m),
                    TAG,
                    core::mem::size_of::<Gains>(),
                    core::mem::size_of::<Controller>(),
                )
            }

            #[no_mangle]
            pub unsafe extern "C" fn $mass_matrix(q: *const f64, h_out: *mut f64) -> i32 {
                guard(|| unsafe { dynamics::mass_matrix(&urdf(), q, h_out) })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $coriolis_matrix(
                q: *const f64,
                qd: *const f64,
                c_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe { dynamics::coriolis_matrix(&urdf(), q, qd, c_out) })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $mass_and_coriolis(
                q: *const f64,
                qd: *const f64,
                h_out: *mut f64,
                c_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe { dynamics::mass_and_coriolis(&urdf(), q, qd, h_out, c_out) })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $gravity(q: *const f64, g_out: *mut f64) -> i32 {
                guard(|| unsafe { dynamics::gravity(&urdf(), q, g_out) })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $inverse_dynamics(
                q: *const f64,
                qd: *const f64,
                qdd: *const f64,
                tau_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe { dynamics::inverse_dynamics(&urdf(), q, qd, qdd, tau_out) })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $forward_dynamics(
                q: *const f64,
                qd: *const f64,
                tau: *const f64,
                qdd_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe { dynamics::forward_dynamics(&urdf(), q, qd, tau, qdd_out) })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $base_twist(
                q: *const f64,
                qd: *const f64,
                omega_out: *mut f64,
                v_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe { dynamics::base_twist(&urdf(), q, qd, omega_out, v_out) })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $params_default(params_out: *mut f64) -> i32 {
                guard(|| {
                    crate::io::non_null(params_out)?;
                    let v: [f64; PARAM_COUNT] = model::Params::URDF.to_array();
                    unsafe { crate::io::write(params_out, &v) };
                    Ok(())
                })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $params_mass_matrix(
                params: *const f64,
                q: *const f64,
                h_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe {
                    let m = dynamics::parametric::<G, DOF, PARAM_COUNT>(params)?;
                    dynamics::mass_matrix(&m, q, h_out)
                })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $params_coriolis_matrix(
                params: *const f64,
                q: *const f64,
                qd: *const f64,
                c_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe {
                    let m = dynamics::parametric::<G, DOF, PARAM_COUNT>(params)?;
                    dynamics::coriolis_matrix(&m, q, qd, c_out)
                })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $params_gravity(
                params: *const f64,
                q: *const f64,
                g_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe {
                    let m = dynamics::parametric::<G, DOF, PARAM_COUNT>(params)?;
                    dynamics::gravity(&m, q, g_out)
                })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $params_inverse_dynamics(
                params: *const f64,
                q: *const f64,
                qd: *const f64,
                qdd: *const f64,
                tau_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe {
                    let m = dynamics::parametric::<G, DOF, PARAM_COUNT>(params)?;
                    dynamics::inverse_dynamics(&m, q, qd, qdd, tau_out)
                })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $params_forward_dynamics(
                params: *const f64,
                q: *const f64,
                qd: *const f64,
                tau: *const f64,
                qdd_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe {
                    let m = dynamics::parametric::<G, DOF, PARAM_COUNT>(params)?;
                    dynamics::forward_dynamics(&m, q, qd, tau, qdd_out)
                })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $params_base_twist(
                params: *const f64,
                q: *const f64,
                qd: *const f64,
                omega_out: *mut f64,
                v_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe {
                    let m = dynamics::parametric::<G, DOF, PARAM_COUNT>(params)?;
                    dynamics::base_twist(&m, q, qd, omega_out, v_out)
                })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $gains_check(gains: *const Gains) -> i32 {
                guard(|| unsafe { controller::gains_check(gains) })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $controller_init(
                c: *mut Controller,
                gains: *const Gains,
                nominal_factor: f64,
                m0: *const Measurement,
                r0: *const Reference,
            ) -> i32 {
                guard(|| unsafe {
                    controller::controller_init::<G, DOF, STATE_LEN>(
                        c,
                        TAG,
                        gains,
                        nominal_factor,
                        m0,
                        r0,
                    )
                })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $controller_torque(
                c: *const Controller,
                m: *const Measurement,
                r: *const Reference,
                tau_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe {
                    controller::controller_torque::<G, DOF, STATE_LEN>(c, TAG, m, r, tau_out)
                })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $controller_derivative(
                c: *const Controller,
                m: *const Measurement,
                r: *const Reference,
                tau: *const f64,
                dx_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe {
                    controller::controller_derivative::<G, DOF, STATE_LEN>(
                        c, TAG, m, r, tau, dx_out,
                    )
                })
            }

            #[no_mangle]
            pub unsafe extern "C" fn $controller_step(
                c: *mut Controller,
                m: *const Measurement,
                r: *const Reference,
                dt: f64,
                tau_out: *mut f64,
            ) -> i32 {
                guard(|| unsafe {
                    controller::controller_step::<G, DOF, STATE_LEN>(c, TAG, m, r, dt, tau_out)
                })
            }
        }
    };
}

include!(concat!(env!("OUT_DIR"), "/c_models.rs"));

/// Every model's description, in the build script's (alphabetical) order.
pub fn models() -> Vec<ModelDesc> {
    let list: &[fn() -> ModelDesc] = &include!(concat!(env!("OUT_DIR"), "/c_model_list.rs"));
    list.iter().map(|describe| describe()).collect()
}
