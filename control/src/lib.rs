//! # fxt-control
//!
//! The run-time half of FXT: the trait every generated dynamics model implements
//! ([`Dynamics`]), and the control laws of the paper (FASMDOB observer, NFTSM surface,
//! arctangent reaching law, NFTSMC) with the baselines it compares against.
//!
//! Everything here is `no_std` and allocation-free: states and gains are fixed-size
//! arrays `[f64; N]` with the model's degrees of freedom `N` as a const generic.
//!
//! ## Structure
//!
//! A controller is a [`TrackingLaw`] (surface + reaching law, or the FTC (46)) plus a
//! [`DisturbanceObserver`] on a nominal model, composed by [`ObserverBasedController`]:
//!
//! | paper                         | law                                              | observer            |
//! |-------------------------------|--------------------------------------------------|---------------------|
//! | FASMDOB-NFTSMC (21)           | [`NftsmSurface`] + [`ArctanReachingLaw`]          | [`Fasmdob`]         |
//! | NFTSMC, Case 3                | same                                             | [`NoObserver`]      |
//! | FASMDOB without adaptation, Fig. 7 | same                                        | [`Fasmdob::fixed_gain`] |
//! | FTDOB / FXTDOB, Figs. 6, 18   | same                                             | [`Ftdob`]           |
//! | FTC (46), Case 4              | [`FtcLaw`]                                       | any                 |
//! | FXTNTSMC \[37\], Case 4         | [`fxtntsmc::law`] (Zuo surface + double power)   | any                 |
//!
//! See [`nftsmc`] for ready-made constructors and [`paper`] for Table 2, (44) and (45).
//!
//! ## Where the implementation departs from the printed equations
//!
//! Each decision is documented (with its reason) next to the code and has a test:
//!
//! | decision | documented in | test |
//! |---|---|---|
//! | `σ` (9) contains `dê/dt` (so (A2) `σ = T̂ − T` holds); needs `q̈` — plant or [`AccelerationEstimator`] | [`fasmdob`] | `fasmdob::tests::sigma_equals_t_hat_minus_t`, `converges_with_plant_acceleration` |
//! | branch of (14) chosen by `\|e\| ≥ ω_e` only (the `s̃ = 0` clause is not used) | [`nftsm`] | `nftsm::tests::branch_is_chosen_by_threshold_only` |
//! | `H₁`, `H₂` after (14) are correct (C¹ at `±ω_e`) | [`nftsm`] | `nftsm::tests::xi_and_slope_continuous_at_threshold`, `xi_continuous_for_random_gains` |
//! | `T̂` enters the torque as `−T̂` ((17), (21), (46) print `+T̂`) | [`composed`] | `closed_loop_identity::estimate_sign_cancels_and_plus_sign_doubles` |
//! | factor `b₁` in `d/dt sig^{b₁}(e)` ((17), (21), (23) drop it); `K₁ė` ((23) drops it) | [`nftsm`] | `closed_loop_identity::b1_factor_is_required`, `reaching_law_identity_exact_model` |
//! | reaching-law exponents follow (18): `v₁ < 1` on `L₁`, `v₂ > 1` on `L₂`; (18)'s LHS is `ṡ` | [`reaching`] | `closed_loop_identity::reaching_law_identity_exact_model` |
//! | `P(s)` evaluated as `L₃ arctan(1/(L₄\|s\|^{v₃}))` | [`reaching`] | `reaching::tests::p_identity_and_large_s` |
//! | FTC (46): `s₁(0)` kept in the state, floored; exponent clamped | [`ftc`] | `ftc::tests::defaults_validate_and_guards_hold`, `baselines::ftc_s1_dynamics` |
//! | FTDOB = (generalized) super-twisting observer; FXTNTSMC = Zuo (2015) form | [`ftdob`], [`fxtntsmc`] | `ftdob::tests::*`, `baselines::fxtntsmc_sliding_dynamics` |
//! | gain ranges are advisory; only undefined values are errors | [`gains`] | `paper::tests::table2_violates_only_b1_bound` |
//!
//! Finding: with Table 2's `B₁ = 0.3` (outside the paper's bound `B₁ < 2(g₂−1)/π`),
//! `H₁ < 0` and the origin of the sliding motion is repelling; the error settles near
//! `±5.1·10⁻⁵`, the size of the tracking errors the paper reports ([`nftsm`],
//! `nftsm::tests::table2_sliding_motion_has_spurious_equilibrium`,
//! `closed_loop_sim::paper_setup_table2_fasmdob_nftsmc`).
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]

pub mod cpu;
pub mod dynamics;
pub mod generated;
pub mod math;
pub mod params;

pub mod accel;
pub mod composed;
pub mod controller;
pub mod fasmdob;
pub mod ftc;
pub mod ftdob;
pub mod fxtntsmc;
pub mod gains;
pub mod law;
pub mod nftsm;
pub mod nftsmc;
pub mod nominal;
pub mod observer;
pub mod paper;
pub mod reaching;
pub mod shared;
pub mod signal;
pub mod state;

pub use accel::AccelerationEstimator;
pub use composed::ObserverBasedController;
pub use controller::{
    tracking_errors, AccelerationSource, ControlError, Controller, Diagnostics, Measurement,
    Reference,
};
pub use dynamics::{Dynamics, SingularInertia};
pub use fasmdob::{Adaptation, Fasmdob, FasmdobGains, FasmdobState, ObserverSurface};
pub use ftc::{FtcGains, FtcLaw, FtcState};
pub use ftdob::{Ftdob, FtdobGains, FtdobState};
pub use fxtntsmc::FxtntsmcGains;
pub use gains::{GainCheck, GainError, GainSet, Severity};
pub use generated::{CoordinateInfo, CoordinateKind, GeneratedModel};
pub use law::{ReachingLaw, SlidingModeLaw, SlidingSurface, TrackingLaw};
pub use nftsm::{NftsmGains, NftsmSurface};
pub use nominal::Scaled;
pub use observer::{DisturbanceObserver, NoObserver, ObserverInput};
pub use params::ParamsError;
pub use reaching::{
    ArctanReachingGains, ArctanReachingLaw, DoublePowerReachingGains, DoublePowerReachingLaw,
};
pub use shared::{Shared, StageCache};
pub use signal::Harmonic;
pub use state::{ControllerState, NoState, StateLabel, StateVector};
