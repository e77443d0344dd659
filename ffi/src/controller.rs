//! The FASMDOB-NFTSMC controller (paper (8)–(21)) behind plain C structs of fixed size.
//!
//! * [`CGains`]: the gains, one value per coordinate, validated by
//!   `fxt_<model>_gains_check` and `_controller_init` (a gain that makes the law undefined
//!   gives [`Status::BadGain`]; the paper's advisory ranges are not enforced, as in Rust).
//! * [`CController`]: the validated gains, the nominal factor `f` (`H₀ = fH`, `C₀ = fC`),
//!   the constants `H₁`, `H₂` of (14) derived from the gains, and the controller state `x`
//!   (`φ`, `T̂`, `χ̂` of FASMDOB, [`StateVector`] order), tagged by `_controller_init` so
//!   that an uninitialised or foreign struct is refused.
//!
//! The Rust controller is rebuilt from the struct on each call: the struct holds only
//! numbers, so the caller may copy it with `memcpy` (an integrator does, for its stages) and
//! place it in static memory. The gains are validated once, by `_controller_init`, which
//! also stores a fingerprint of their bits ([`gains_fingerprint`]); a call whose gains
//! still have that fingerprint builds the law with the `from_validated` constructors of
//! `fxt_control` (no checks, no derivation), and a call whose gains were changed since
//! validates them again (as the init does). The nominal model is the constant-folded
//! `Specialized` model scaled by `f`, evaluated once per state through a [`StageCache`] on
//! the stack, exactly as `verify simulate` builds it.

use crate::io::{non_null, read_finite, read_struct, with_struct, write};
use crate::status::Status;
use fxt_control::{
    ArctanReachingGains, ArctanReachingLaw, Controller, ControllerState, Fasmdob, FasmdobGains,
    FasmdobState, GeneratedModel, Measurement, NftsmGains, NftsmSurface, NoState,
    ObserverBasedController, ObserverSurface, Reference, Scaled, Shared, SlidingModeLaw,
    StageCache, StateVector,
};

/// Defines a `#[repr(C)]` block of per-coordinate gains mirroring a gain struct of
/// `fxt_control`, with conversions and the field list the header is written from.
macro_rules! gain_block {
    ($(#[$doc:meta])* $name:ident => $rust:ident { $($field:ident: $fdoc:literal,)* }) => {
        $(#[$doc])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name<const N: usize> {
            $(#[doc = $fdoc] pub $field: [f64; N],)*
        }

        impl<const N: usize> $name<N> {
            /// `(field, doc)` in declaration order (the header's).
            pub const FIELDS: &'static [(&'static str, &'static str)] =
                &[$((stringify!($field), $fdoc)),*];

            /// The `fxt_control` gains.
            pub fn to_rust(&self) -> $rust<N> {
                $rust { $($field: self.$field),* }
            }

            /// From the `fxt_control` gains.
            pub fn from_rust(g: &$rust<N>) -> Self {
                Self { $($field: g.$field),* }
            }

            /// Whether every value is finite.
            pub fn is_finite(&self) -> bool {
                true $(&& self.$field.iter().all(|v| v.is_finite()))*
            }

            /// Adds the bits of every value, in declaration order, to `f`.
            fn fingerprint_into(&self, f: &mut Fingerprint) {
                $(for v in &self.$field { f.add(v.to_bits()); })*
            }
        }
    };
}

gain_block! {
    /// FASMDOB (8)–(11).
    CFasmdobGains => FasmdobGains {
        omega_obs: "omega_i > 0: gain of sig^delta(e_hat) in (8) (printed omega)",
        zeta: "zeta_i > 0: gain of sig^vartheta(e_hat) in (8)",
        delta: "delta_i > 0: exponent in (8)",
        vartheta: "0 < vartheta_i < 1: exponent in (8) (printed theta)",
        k_a: "K_a,i > 0: linear gain in (8)",
        alpha_s: "alpha_s,i > 0: gain of sig^eta(sigma) in (10)",
        beta_s: "beta_s,i > 0: gain of sig^gamma(sigma) in (10)",
        eta: "eta_i > 1: exponent in (10)",
        gamma: "0 < gamma_i < 1: exponent in (10)",
        k_s: "K_s,i > 0: linear gain in (10)",
        mu: "mu_i > 0: learning rate of chi_hat (11)",
        k1: "k1_i > 0: leakage of chi_hat (11)",
    }
}

gain_block! {
    /// NFTSM surface (13)–(16).
    CNftsmGains => NftsmGains {
        k1: "K1_i > 0: linear term of (13)",
        k2: "K2_i > 0: weight of sig^b1(e) in (13)",
        k3: "K3_i > 0: weight of Xi1(e) in (13)",
        b1: "b1_i > 1: exponent of the fast term of (13)",
        g1: "0.5 < g1_i < 1: terminal exponent of Xi1 for |e| >= omega_e (14)",
        g2: "1 < g2_i < 2: exponent of the inner branch of (14)",
        big_b1: "0 <= B1_i < 2(g2_i - 1)/pi: amplitude of Psi_i (14) (the bound is advisory)",
        omega_e: "omega_e,i > 0: switching threshold of (14) (printed omega_i)",
    }
}

gain_block! {
    /// Arctangent reaching law (18)–(19).
    CReachingGains => ArctanReachingGains {
        k4: "K4_i > 0: linear term of (18)",
        l1: "L1_i > 0: weight of the sig^v1 term of (18)",
        l2: "L2_i > 0: weight of the sig^v2 term of (18)",
        v1: "0 < v1_i < 1: exponent of the L1 term (18)",
        v2: "v2_i > 1: exponent of the L2 term (18)",
        l3: "L3_i > 2/pi: scale of P_i (19)",
        l4: "L4_i > 0: inner gain of the arctangent in P_i (19)",
        v3: "0 < v3_i <= 1: exponent inside the arctangent of P_i (19)",
    }
}

/// All gains of the FASMDOB-NFTSMC for a model with `N` coordinates (`fxt_<model>_gains`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CGains<const N: usize> {
    /// Must be the model's degrees of freedom (else [`Status::WrongModel`]).
    pub dof: u32,
    /// Zero (padding, keeps the doubles 8-byte aligned).
    pub reserved: u32,
    /// FASMDOB (8)–(11).
    pub observer: CFasmdobGains<N>,
    /// NFTSM surface (13)–(16).
    pub surface: CNftsmGains<N>,
    /// Arctan reaching law (18)–(19).
    pub reaching: CReachingGains<N>,
}

/// What the controller measures (`fxt_<model>_measurement`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CMeasurement<const N: usize> {
    /// Time (s).
    pub t: f64,
    /// Positions `q`.
    pub q: [f64; N],
    /// Velocities `q̇`.
    pub qd: [f64; N],
    /// Accelerations `q̈` the observer's surface (9) uses (`_derivative`, `_step` only).
    pub qdd: [f64; N],
}

/// The desired trajectory at one instant (`fxt_<model>_reference`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CReference<const N: usize> {
    /// `q_d`.
    pub q: [f64; N],
    /// `q̇_d`.
    pub qd: [f64; N],
    /// `q̈_d`.
    pub qdd: [f64; N],
}

/// The controller object (`fxt_<model>_controller`): `L` is the length of the state.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CController<const N: usize, const L: usize> {
    /// The model's tag, written by `_controller_init`.
    pub tag: u64,
    /// [`gains_fingerprint`] of `gains` when they were validated.
    pub gains_fingerprint: u64,
    /// The validated gains.
    pub gains: CGains<N>,
    /// Nominal factor `f`: `H₀ = fH`, `C₀ = fC`, `g₀ = fg`.
    pub nominal_factor: f64,
    /// `H₁ᵢ` of (14), derived from the validated gains.
    pub h1: [f64; N],
    /// `H₂ᵢ` of (14), derived from the validated gains.
    pub h2: [f64; N],
    /// Controller state `x` (`φ`, then `T̂`, then `χ̂`, each in coordinate order).
    pub x: [f64; L],
}

/// The state type of the controller.
pub type State<const N: usize> = ControllerState<NoState, FasmdobState<N>>;

type Law<const N: usize> = SlidingModeLaw<NftsmSurface<N>, ArctanReachingLaw<N>>;

/// A running fingerprint of 64-bit words: the sum of word `k` rotated left by `7k mod 64`
/// bits, from a fixed non-zero start. Changing any one word always changes it (rotation and
/// addition are bijective); it costs about one rotation and one addition per word, with no
/// dependence between words but the sum.
struct Fingerprint {
    sum: u64,
    index: u32,
}

impl Fingerprint {
    fn add(&mut self, word: u64) {
        self.sum = self
            .sum
            .wrapping_add(word.rotate_left(self.index.wrapping_mul(7) % 64));
        self.index = self.index.wrapping_add(1);
    }
}

/// The fingerprint of the bits of `gains` (`dof`, `reserved` and every gain, in the
/// struct's order) that `_controller_init` stores with the validated gains.
#[inline(always)]
pub fn gains_fingerprint<const N: usize>(gains: &CGains<N>) -> u64 {
    let mut f = Fingerprint {
        sum: 0x9e37_79b9_7f4a_7c15,
        index: 0,
    };
    f.add(u64::from(gains.dof) | u64::from(gains.reserved) << 32);
    gains.observer.fingerprint_into(&mut f);
    gains.surface.fingerprint_into(&mut f);
    gains.reaching.fingerprint_into(&mut f);
    f.sum
}

/// The constants of the law derived from the gains: `H₁`, `H₂` of (14).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Derived<const N: usize> {
    h1: [f64; N],
    h2: [f64; N],
}

impl<const N: usize> CGains<N> {
    /// From the `fxt_control` gain structs.
    pub fn from_rust(
        observer: &FasmdobGains<N>,
        surface: &NftsmGains<N>,
        reaching: &ArctanReachingGains<N>,
    ) -> Self {
        Self {
            dof: N as u32,
            reserved: 0,
            observer: CFasmdobGains::from_rust(observer),
            surface: CNftsmGains::from_rust(surface),
            reaching: CReachingGains::from_rust(reaching),
        }
    }

    /// The law and observer these gains define and the constants derived from them, or why
    /// not.
    fn build(&self) -> Result<(Law<N>, Fasmdob<N>, Derived<N>), Status> {
        if self.dof as usize != N {
            return Err(Status::WrongModel);
        }
        if !(self.observer.is_finite() && self.surface.is_finite() && self.reaching.is_finite()) {
            return Err(Status::NonFinite);
        }
        let bad = |_| Status::BadGain;
        let surface = NftsmSurface::new(self.surface.to_rust()).map_err(bad)?;
        let (h1, h2) = surface.h1_h2();
        let law = SlidingModeLaw::new(
            surface,
            ArctanReachingLaw::new(self.reaching.to_rust()).map_err(bad)?,
        );
        let observer = Fasmdob::new(self.observer.to_rust())
            .map_err(bad)?
            .with_surface(ObserverSurface::Derivative);
        Ok((law, observer, Derived { h1, h2 }))
    }

    /// [`Self::build`] for gains that passed it and the constants it derived, without
    /// checking or deriving again.
    #[inline(always)]
    fn build_validated(&self, d: &Derived<N>) -> (Law<N>, Fasmdob<N>) {
        let law = SlidingModeLaw::new(
            NftsmSurface::from_validated(self.surface.to_rust(), d.h1, d.h2),
            ArctanReachingLaw::from_validated(self.reaching.to_rust()),
        );
        let observer = Fasmdob::from_validated(self.observer.to_rust())
            .with_surface(ObserverSurface::Derivative);
        (law, observer)
    }
}

impl<const N: usize, const L: usize> CController<N, L> {
    /// The law and observer of the gains: from the stored derived constants when the gains
    /// still have the fingerprint stored at validation, else validated again.
    #[inline(always)]
    fn law_and_observer(&self) -> Result<(Law<N>, Fasmdob<N>), Status> {
        if gains_fingerprint(&self.gains) == self.gains_fingerprint {
            let derived = Derived {
                h1: self.h1,
                h2: self.h2,
            };
            Ok(self.gains.build_validated(&derived))
        } else {
            self.gains.build().map(|(law, observer, _)| (law, observer))
        }
    }

    /// Validates the gains and stores their fingerprint and derived constants.
    fn validate_gains(&mut self) -> Result<(), Status> {
        let (_, _, derived) = self.gains.build()?;
        self.gains_fingerprint = gains_fingerprint(&self.gains);
        (self.h1, self.h2) = (derived.h1, derived.h2);
        Ok(())
    }
}

impl<const N: usize> CMeasurement<N> {
    fn measurement(&self) -> Result<Measurement<N>, Status> {
        let finite = self.t.is_finite() && self.q.iter().chain(&self.qd).all(|v| v.is_finite());
        finite
            .then_some(Measurement {
                t: self.t,
                q: self.q,
                qd: self.qd,
            })
            .ok_or(Status::NonFinite)
    }

    fn acceleration(&self) -> Result<[f64; N], Status> {
        if self.qdd.iter().all(|v| v.is_finite()) {
            Ok(self.qdd)
        } else {
            Err(Status::NonFinite)
        }
    }
}

impl<const N: usize> CReference<N> {
    fn reference(&self) -> Result<Reference<N>, Status> {
        let all = self.q.iter().chain(&self.qd).chain(&self.qdd);
        all.clone()
            .all(|v| v.is_finite())
            .then_some(Reference {
                q: self.q,
                qd: self.qd,
                qdd: self.qdd,
            })
            .ok_or(Status::NonFinite)
    }
}

fn to_state<const N: usize, const L: usize>(x: &[f64; L]) -> State<N> {
    const { assert!(L == <State<N> as StateVector>::LEN) };
    let mut s = State::<N>::zero();
    for (i, v) in x.iter().enumerate() {
        *s.get_mut(i) = *v;
    }
    s
}

fn from_state<const N: usize, const L: usize>(s: &State<N>) -> [f64; L] {
    core::array::from_fn(|i| s.get(i))
}

fn control_error(e: fxt_control::ControlError) -> Status {
    match e {
        fxt_control::ControlError::SingularInertia(_) => Status::SingularInertia,
        fxt_control::ControlError::NonFinite { .. } => Status::NonFiniteResult,
        fxt_control::ControlError::Gain(_) => Status::BadGain,
    }
}

/// The Rust controller of `c` for model `G`.
type Ctrl<'c, G, const N: usize> = ObserverBasedController<
    Scaled<Shared<'c, <G as GeneratedModel<N>>::Specialized, N>>,
    Law<N>,
    Fasmdob<N>,
>;

/// The controller of `c` (nominal model `f·Specialized` evaluated through `cache`) and
/// its state, after checking the tag, the gains (see [`CController::law_and_observer`])
/// and the state.
#[inline(always)]
fn build<'c, G: GeneratedModel<N>, const N: usize, const L: usize>(
    c: &CController<N, L>,
    tag: u64,
    cache: &'c StageCache<N>,
) -> Result<(Ctrl<'c, G, N>, State<N>), Status> {
    if c.tag != tag {
        return Err(if c.tag == 0 {
            Status::NotInitialized
        } else {
            Status::WrongModel
        });
    }
    let (law, observer) = c.law_and_observer()?;
    let nominal = Scaled::new(Shared::new(G::specialized(), cache), c.nominal_factor)
        .map_err(|_| Status::BadArgument)?;
    let x = to_state::<N, L>(&c.x);
    if !x.is_finite() {
        return Err(Status::NonFinite);
    }
    Ok((ObserverBasedController::new(nominal, law, observer), x))
}

/// `Ok` if the gains define the law.
///
/// # Safety
/// `gains` is NULL or points to a readable `CGains<N>`.
pub unsafe fn gains_check<const N: usize>(gains: *const CGains<N>) -> Result<(), Status> {
    // SAFETY: forwarded from the caller.
    unsafe { read_struct(gains)? }.build().map(|_| ())
}

/// Initialises `c`: validated gains, factor `f`, `x(0)` from `m0` and `r0`
/// (`φ(0) = q̇(0)`, `T̂(0) = χ̂(0) = 0`).
///
/// # Safety
/// Pointers are NULL or point to the documented structs.
pub unsafe fn controller_init<G: GeneratedModel<N>, const N: usize, const L: usize>(
    c: *mut CController<N, L>,
    tag: u64,
    gains: *const CGains<N>,
    nominal_factor: f64,
    m0: *const CMeasurement<N>,
    r0: *const CReference<N>,
) -> Result<(), Status> {
    non_null(c)?;
    // SAFETY: forwarded from the caller.
    let (gains, m0, r0) = unsafe { (read_struct(gains)?, read_struct(m0)?, read_struct(r0)?) };
    if !nominal_factor.is_finite() {
        return Err(Status::NonFinite);
    }
    if nominal_factor <= 0.0 {
        return Err(Status::BadArgument);
    }
    let mut new = CController {
        tag,
        gains_fingerprint: 0,
        gains,
        nominal_factor,
        h1: [0.0; N],
        h2: [0.0; N],
        x: [0.0; L],
    };
    new.validate_gains()?;
    let (m, r) = (m0.measurement()?, r0.reference()?);
    let cache = StageCache::new();
    let (ctrl, _) = build::<G, N, L>(&new, tag, &cache)?;
    new.x = from_state::<N, L>(&ctrl.initial_state(&m, &r));
    // SAFETY: `c` is non-NULL and points to a writable controller (caller's contract).
    unsafe { core::ptr::write_unaligned(c, new) };
    Ok(())
}

/// The torque `τ` (21) at measurement `m` and reference `r` (`m.qdd` is not read).
///
/// # Safety
/// Pointers are NULL or point to the documented structs and arrays.
pub unsafe fn controller_torque<G: GeneratedModel<N>, const N: usize, const L: usize>(
    c: *const CController<N, L>,
    tag: u64,
    m: *const CMeasurement<N>,
    r: *const CReference<N>,
    tau_out: *mut f64,
) -> Result<(), Status> {
    non_null(tau_out)?;
    // SAFETY: forwarded from the caller.
    let (m, r) = unsafe { (read_struct(m)?, read_struct(r)?) };
    let (m, r) = (m.measurement()?, r.reference()?);
    let cache = StageCache::new();
    // SAFETY: forwarded from the caller.
    let tau = unsafe {
        with_struct(c, |c| {
            let (ctrl, x) = build::<G, N, L>(c, tag, &cache)?;
            ctrl.torque(&m, &r, &x).map_err(control_error)
        })?
    }?;
    // SAFETY: non-NULL, N writable doubles (caller's contract).
    unsafe { write(tau_out, &tau) };
    Ok(())
}

/// `ẋ` for the applied torque `tau` and the observer's acceleration `m.qdd`.
///
/// # Safety
/// Pointers are NULL or point to the documented structs and arrays.
pub unsafe fn controller_derivative<G: GeneratedModel<N>, const N: usize, const L: usize>(
    c: *const CController<N, L>,
    tag: u64,
    m: *const CMeasurement<N>,
    r: *const CReference<N>,
    tau: *const f64,
    dx_out: *mut f64,
) -> Result<(), Status> {
    non_null(dx_out)?;
    // SAFETY: forwarded from the caller.
    let (m, r, tau) = unsafe { (read_struct(m)?, read_struct(r)?, read_finite::<N>(tau)?) };
    let (qdd, m, r) = (m.acceleration()?, m.measurement()?, r.reference()?);
    let cache = StageCache::new();
    // SAFETY: forwarded from the caller.
    let dx = unsafe {
        with_struct(c, |c| {
            let (ctrl, x) = build::<G, N, L>(c, tag, &cache)?;
            ctrl.state_derivative(&m, &r, &x, &tau, &qdd)
                .map_err(control_error)
        })?
    }?;
    // SAFETY: non-NULL, L writable doubles (caller's contract).
    unsafe { write(dx_out, &from_state::<N, L>(&dx)) };
    Ok(())
}

/// One sample of a sampled-data loop: `τ` at `m`, then `x ← x + dt·ẋ(τ, m.qdd)` (explicit
/// Euler, as `verify simulate`'s sampled mode).
///
/// # Safety
/// Pointers are NULL or point to the documented structs and arrays.
pub unsafe fn controller_step<G: GeneratedModel<N>, const N: usize, const L: usize>(
    c: *mut CController<N, L>,
    tag: u64,
    m: *const CMeasurement<N>,
    r: *const CReference<N>,
    dt: f64,
    tau_out: *mut f64,
) -> Result<(), Status> {
    non_null(tau_out)?;
    // SAFETY: forwarded from the caller.
    let (mut ctl, m, r) = unsafe {
        (
            read_struct(c.cast_const())?,
            read_struct(m)?,
            read_struct(r)?,
        )
    };
    if !dt.is_finite() {
        return Err(Status::NonFinite);
    }
    if dt <= 0.0 {
        return Err(Status::BadArgument);
    }
    let (qdd, m, r) = (m.acceleration()?, m.measurement()?, r.reference()?);
    if ctl.tag == tag && gains_fingerprint(&ctl.gains) != ctl.gains_fingerprint {
        ctl.validate_gains()?; // changed since validated: validate once, for later calls
    }
    let cache = StageCache::new();
    let (ctrl, mut x) = build::<G, N, L>(&ctl, tag, &cache)?;
    let tau = ctrl.torque(&m, &r, &x).map_err(control_error)?;
    ctrl.euler_update(&m, &r, &mut x, &tau, &qdd, dt)
        .map_err(control_error)?;
    if !x.is_finite() {
        return Err(Status::NonFiniteResult);
    }
    ctl.x = from_state::<N, L>(&x);
    // SAFETY: non-NULL (read above) and writable; N writable doubles at tau_out.
    unsafe {
        core::ptr::write_unaligned(c, ctl);
        write(tau_out, &tau);
    }
    Ok(())
}
