//! # fxt-control
//!
//! The run-time half of FXT: the trait every generated dynamics model implements
//! ([`Dynamics`]), and the control laws of the paper (FASMDOB observer, NFTSM surface,
//! arctangent reaching law, NFTSMC) with the baselines it compares against.
//!
//! Everything here is `no_std` and allocation-free: states and gains are fixed-size
//! arrays `[f64; N]` with the model's degrees of freedom `N` as a const generic.
//!
//! ## Layout
//!
//! Every public type is re-exported at the crate root (`fxt_control::Fasmdob`,
//! `fxt_control::NftsmSurface`, …); the modules group the files by what they are:
//!
//! | module | what it holds |
//! |---|---|
//! | [`model`] | the [`Dynamics`] and [`GeneratedModel`] traits, the nominal model [`Scaled`], the per-state cache [`Shared`]/[`StageCache`] |
//! | [`observers`] | the [`DisturbanceObserver`] trait; [`observers::fasmdob`] (paper (8)–(11)), [`observers::ftdob`] (baseline), [`observers::acceleration_estimator`] (`q̈` from sampled `q̇`) |
//! | [`laws`] | the [`TrackingLaw`], [`SlidingSurface`] and [`ReachingLaw`] traits; [`laws::nftsm_surface`] (paper (13)–(16) and its equilibrium `e*`), [`laws::reaching_laws`] ((18)–(19) and double power), [`laws::ftc`] ((46)), [`laws::zuo_fxtntsmc`] (\[37\]) |
//! | [`controller`] | the [`Controller`] trait and its inputs and outputs; [`controller::observer_based`] (law + observer), [`controller::presets`] (the paper's controllers, ready-made), [`controller::state`] (controller states) |
//! | [`gains`] | gain checks against the paper's ranges ([`GainSet`]) |
//! | [`paper`], [`signal`] | Table 2, the trajectory (44) and disturbance (45); the [`Harmonic`] signals they are made of |
//! | [`math`], [`cpu`] | `sig`, powers and trigonometry for `std` and `no_std`; CPU feature detection. Generated model code calls both by these paths. |
//!
//! Three names are close and mean different things: the NFTSM *surface* (13) is
//! [`laws::nftsm_surface`]; the NFTSM *controller* (NFTSMC, (21)), surface plus reaching law
//! plus observer, is built in [`controller::presets`]; the FXTNTSMC baseline \[37\], a
//! different surface from Zuo (2015), is [`laws::zuo_fxtntsmc`].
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
//! | FXTNTSMC \[37\], Case 4         | [`laws::zuo_fxtntsmc::law`] (Zuo surface + double power) | any         |
//!
//! See [`controller::presets`] for ready-made constructors and [`paper`] for Table 2, (44)
//! and (45).
//!
//! ## Where the implementation departs from the printed equations
//!
//! Each decision is documented (with its reason) next to the code and has a test:
//!
//! | decision | documented in | test |
//! |---|---|---|
//! | `σ` (9) contains `dê/dt` (so (A2) `σ = T̂ − T` holds); needs `q̈` — plant or [`AccelerationEstimator`] | [`observers::fasmdob`] | `fasmdob::tests::sigma_equals_t_hat_minus_t`, `converges_with_plant_acceleration` |
//! | branch of (14) chosen by `\|e\| ≥ ω_e` only (the `s̃ = 0` clause is not used) | [`laws::nftsm_surface`] | `nftsm_surface::tests::branch_is_chosen_by_threshold_only` |
//! | `H₁`, `H₂` after (14) are correct (C¹ at `±ω_e`) | [`laws::nftsm_surface`] | `nftsm_surface::tests::xi_and_slope_continuous_at_threshold`, `xi_continuous_for_random_gains` |
//! | `T̂` enters the torque as `−T̂` ((17), (21), (46) print `+T̂`) | [`controller::observer_based`] | `closed_loop_identity::estimate_sign_cancels_and_plus_sign_doubles` |
//! | factor `b₁` in `d/dt sig^{b₁}(e)` ((17), (21), (23) drop it); `K₁ė` ((23) drops it) | [`laws::nftsm_surface`] | `closed_loop_identity::b1_factor_is_required`, `reaching_law_identity_exact_model` |
//! | reaching-law exponents follow (18): `v₁ < 1` on `L₁`, `v₂ > 1` on `L₂`; (18)'s LHS is `ṡ` | [`laws::reaching_laws`] | `closed_loop_identity::reaching_law_identity_exact_model` |
//! | `P(s)` evaluated as `L₃ arctan(1/(L₄\|s\|^{v₃}))` | [`laws::reaching_laws`] | `reaching_laws::tests::p_identity_and_large_s` |
//! | FTC (46): `s₁(0)` kept in the state, floored; exponent clamped | [`laws::ftc`] | `ftc::tests::defaults_validate_and_guards_hold`, `baselines::ftc_s1_dynamics` |
//! | FTDOB = (generalized) super-twisting observer; FXTNTSMC = Zuo (2015) form | [`observers::ftdob`], [`laws::zuo_fxtntsmc`] | `ftdob::tests::*`, `baselines::fxtntsmc_sliding_dynamics` |
//! | gain ranges are advisory; only undefined values are errors | [`gains`] | `paper::tests::table2_violates_only_b1_bound` |
//!
//! Finding: with Table 2's `B₁ = 0.3` (outside the paper's bound `B₁ < 2(g₂−1)/π`),
//! `H₁ < 0` and the origin of the sliding motion is repelling; the error settles near
//! `±e* = ±5.1·10⁻⁵` ([`NftsmSurface::sliding_equilibrium`]), the size of the tracking errors
//! the paper reports ([`laws::nftsm_surface`],
//! `nftsm_surface::tests::table2_sliding_motion_has_spurious_equilibrium`,
//! `closed_loop_sim::paper_setup_table2_fasmdob_nftsmc`).
#![cfg_attr(not(feature = "std"), no_std)]
#![forbid(unsafe_code)]

// Paths the generated model code names (`::fxt_control::math::sin_cos`,
// `::fxt_control::cpu::has_avx2_fma`): keep them at the crate root.
pub mod cpu;
pub mod math;
pub mod params;

pub mod controller;
pub mod gains;
pub mod laws;
pub mod model;
pub mod observers;
pub mod paper;
pub mod signal;

pub use controller::observer_based::ObserverBasedController;
pub use controller::state::{ControllerState, NoState, StateLabel, StateVector};
pub use controller::{
    tracking_errors, AccelerationSource, ControlError, Controller, Diagnostics, Measurement,
    Reference,
};
pub use gains::{GainCheck, GainError, GainSet, Severity};
pub use laws::ftc::{FtcGains, FtcLaw, FtcState};
pub use laws::nftsm_surface::{NftsmGains, NftsmSurface};
pub use laws::reaching_laws::{
    ArctanReachingGains, ArctanReachingLaw, DoublePowerReachingGains, DoublePowerReachingLaw,
};
pub use laws::zuo_fxtntsmc::FxtntsmcGains;
pub use laws::{ReachingLaw, SlidingModeLaw, SlidingSurface, TrackingLaw};
pub use model::dynamics::{Dynamics, SingularInertia};
pub use model::generated::{CoordinateInfo, CoordinateKind, GeneratedModel};
pub use model::nominal::Scaled;
pub use model::stage_cache::{Shared, StageCache};
pub use observers::acceleration_estimator::AccelerationEstimator;
pub use observers::fasmdob::{Adaptation, Fasmdob, FasmdobGains, FasmdobState, ObserverSurface};
pub use observers::ftdob::{Ftdob, FtdobGains, FtdobState};
pub use observers::{DisturbanceObserver, NoObserver, ObserverInput};
pub use params::ParamsError;
pub use signal::Harmonic;
