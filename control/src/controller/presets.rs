//! Ready-made controllers of the paper and its baselines.
//!
//! All are [`ObserverBasedController`]s — one model, one tracking law, one observer — so the
//! baselines differ from the proposed controller in exactly the component being compared:
//!
//! | constructor                 | paper                                   | law              | observer |
//! |-----------------------------|-----------------------------------------|------------------|----------|
//! | [`fasmdob_nftsmc`]          | proposed FASMDOB-NFTSMC (8)–(21)         | NFTSM + arctan   | FASMDOB  |
//! | [`nftsmc_without_observer`] | Case 3 "NFTSMC" (Figs. 12–13)            | NFTSM + arctan   | none     |
//! | [`nftsmc_fixed_gain`]       | Fig. 7 "without adaptive gain"           | NFTSM + arctan   | FASMDOB, fixed χ̂ |
//! | [`ftdob_nftsmc`]            | Figs. 6/18 FTDOB / FXTDOB comparison     | NFTSM + arctan   | FTDOB    |
//! | [`ftc()`]                   | Case 4 FTC \[21\] (46)                      | FTC              | caller's |
//! | [`fxtntsmc()`]              | Case 4 FXTNTSMC \[37\]                     | Zuo + double power | caller's |

use crate::controller::observer_based::ObserverBasedController;
use crate::gains::GainError;
use crate::laws::ftc::{FtcGains, FtcLaw};
use crate::laws::nftsm_surface::{NftsmGains, NftsmSurface};
use crate::laws::reaching_laws::{ArctanReachingGains, ArctanReachingLaw};
use crate::laws::zuo_fxtntsmc::{self, FxtntsmcGains, FxtntsmcLaw};
use crate::laws::SlidingModeLaw;
use crate::model::dynamics::Dynamics;
use crate::observers::fasmdob::{Fasmdob, FasmdobGains};
use crate::observers::ftdob::{Ftdob, FtdobGains};
use crate::observers::NoObserver;
use crate::paper::PaperGains;

/// NFTSM surface (13)–(16) with the arctan reaching law (18)–(19): the law of (21).
pub type NftsmcLaw<const N: usize> = SlidingModeLaw<NftsmSurface<N>, ArctanReachingLaw<N>>;

/// NFTSMC (21) with observer `O` on nominal model `M`.
pub type Nftsmc<M, O, const N: usize> = ObserverBasedController<M, NftsmcLaw<N>, O>;

/// The proposed FASMDOB-based NFTSMC.
pub type FasmdobNftsmc<M, const N: usize> = Nftsmc<M, Fasmdob<N>, N>;

/// The FTC (46) with observer `O`.
pub type Ftc<M, O, const N: usize> = ObserverBasedController<M, FtcLaw<N>, O>;

/// The FXTNTSMC with observer `O`.
pub type Fxtntsmc<M, O, const N: usize> = ObserverBasedController<M, FxtntsmcLaw<N>, O>;

/// The NFTSMC law from surface and reaching-law gains.
pub fn nftsmc_law<const N: usize>(
    surface: &NftsmGains<N>,
    reaching: &ArctanReachingGains<N>,
) -> Result<NftsmcLaw<N>, GainError> {
    Ok(SlidingModeLaw::new(
        NftsmSurface::new(*surface)?,
        ArctanReachingLaw::new(*reaching)?,
    ))
}

/// The proposed FASMDOB-NFTSMC with the paper's observer settings (adaptive `χ̂`,
/// derivative surface, plant acceleration). Table 2: `fasmdob_nftsmc(model, &PaperGains::paper_table2())`.
pub fn fasmdob_nftsmc<M: Dynamics<N>, const N: usize>(
    model: M,
    gains: &PaperGains<N>,
) -> Result<FasmdobNftsmc<M, N>, GainError> {
    Ok(ObserverBasedController::new(
        model,
        nftsmc_law(&gains.surface, &gains.reaching)?,
        Fasmdob::new(gains.observer)?,
    )
    .with_name("FASMDOB-NFTSMC"))
}

/// Case 3 baseline: the same NFTSMC with `T̂ ≡ 0`.
pub fn nftsmc_without_observer<M: Dynamics<N>, const N: usize>(
    model: M,
    surface: &NftsmGains<N>,
    reaching: &ArctanReachingGains<N>,
) -> Result<Nftsmc<M, NoObserver, N>, GainError> {
    Ok(
        ObserverBasedController::new(model, nftsmc_law(surface, reaching)?, NoObserver)
            .with_name("NFTSMC"),
    )
}

/// Fig. 7 baseline: FASMDOB with `χ̂ ≡ chi` (no adaptation).
pub fn nftsmc_fixed_gain<M: Dynamics<N>, const N: usize>(
    model: M,
    gains: &PaperGains<N>,
    chi: [f64; N],
) -> Result<FasmdobNftsmc<M, N>, GainError> {
    Ok(ObserverBasedController::new(
        model,
        nftsmc_law(&gains.surface, &gains.reaching)?,
        Fasmdob::fixed_gain(gains.observer, chi)?,
    )
    .with_name("FASMDOB-NFTSMC (fixed gain)"))
}

/// Figs. 6/18 baseline: the NFTSMC with the super-twisting observer instead of FASMDOB.
pub fn ftdob_nftsmc<M: Dynamics<N>, const N: usize>(
    model: M,
    observer: &FtdobGains<N>,
    surface: &NftsmGains<N>,
    reaching: &ArctanReachingGains<N>,
) -> Result<Nftsmc<M, Ftdob<N>, N>, GainError> {
    Ok(ObserverBasedController::new(
        model,
        nftsmc_law(surface, reaching)?,
        Ftdob::new(*observer)?,
    )
    .with_name("FTDOB-NFTSMC"))
}

/// Case 4 baseline: the FTC (46) with the given observer (the paper's (46) contains `T̂`).
pub fn ftc<M: Dynamics<N>, O, const N: usize>(
    model: M,
    gains: &FtcGains<N>,
    observer: O,
) -> Result<Ftc<M, O, N>, GainError> {
    Ok(ObserverBasedController::new(model, FtcLaw::new(*gains)?, observer).with_name("FTC"))
}

/// Case 4 baseline: the FXTNTSMC with the given observer.
pub fn fxtntsmc<M: Dynamics<N>, O, const N: usize>(
    model: M,
    gains: &FxtntsmcGains<N>,
    observer: O,
) -> Result<Fxtntsmc<M, O, N>, GainError> {
    Ok(
        ObserverBasedController::new(model, zuo_fxtntsmc::law(gains)?, observer)
            .with_name("FXTNTSMC"),
    )
}

/// Convenience: Table 2's observer gains as a FASMDOB.
pub fn table2_fasmdob() -> Fasmdob<3> {
    Fasmdob::new(FasmdobGains::paper_table2()).expect("Table 2 observer gains are well defined")
}
