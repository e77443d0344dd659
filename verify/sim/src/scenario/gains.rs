//! The gains of a scenario, resolved for a model of `N` coordinates.

use super::*;
use fxt_control::paper::PaperGains;
use fxt_control::{FtcGains, FtdobGains, FxtntsmcGains};

// ---------------------------------------------------------------------------------------
// Resolved settings for a model of size N
// ---------------------------------------------------------------------------------------

/// Table 2 value of coordinate `i` for a model with `N` coordinates (coordinates past the
/// third repeat the third).
fn widen<const N: usize>(a: [f64; 3]) -> [f64; N] {
    core::array::from_fn(|i| a[i.min(2)])
}

macro_rules! widen_struct {
    ($src:expr, $ty:ident { $($f:ident),* }) => {{
        let s = $src;
        $ty { $( $f: widen(s.$f), )* }
    }};
}

/// Table 2 for a model with `N` coordinates (coordinates past the third repeat the third).
pub fn default_gains<const N: usize>() -> PaperGains<N> {
    crate::gains_file::resize::<3, N>(&PaperGains::paper_table2())
}

fn default_fxtntsmc<const N: usize>() -> FxtntsmcGains<N> {
    widen_struct!(
        FxtntsmcGains::paper_like(),
        FxtntsmcGains {
            alpha1,
            beta1,
            r1,
            r,
            mu,
            alpha2,
            beta2,
            r2,
            r3,
            k_sw
        }
    )
}

/// All gains of a scenario, resolved for `N` coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResolvedGains<const N: usize> {
    /// Observer, surface and reaching law.
    pub paper: PaperGains<N>,
    /// FTDOB.
    pub ftdob: FtdobGains<N>,
    /// FTC (46).
    pub ftc: FtcGains<N>,
    /// FXTNTSMC.
    pub fxtntsmc: FxtntsmcGains<N>,
    /// Fixed `χ̂` (Fig. 7).
    pub fixed_chi: [f64; N],
}

impl<const N: usize> ResolvedGains<N> {
    /// Defaults with the scenario's overrides; the paper's gains from its `gains.file`.
    pub fn resolve(sc: &Scenario, file: &str) -> Result<Self, ScenarioError> {
        let paper = match &sc.gains.file {
            Some(path) => crate::gains_file::load::<N>(path, &sc.model).map_err(|source| {
                ScenarioError::GainFile {
                    file: file.to_string(),
                    source: Box::new(source),
                }
            })?,
            None => default_gains::<N>(),
        };
        Self::resolve_with(sc, file, paper)
    }

    /// [`Self::resolve`] with the paper's gains `paper` (a gain file loaded already) in
    /// place of the scenario's `gains.file`.
    pub fn resolve_with(
        sc: &Scenario,
        file: &str,
        mut paper: PaperGains<N>,
    ) -> Result<Self, ScenarioError> {
        let g = &sc.gains;
        for (section, table) in [
            ("observer", &g.observer),
            ("surface", &g.surface),
            ("reaching", &g.reaching),
        ] {
            apply_gain_overrides(&mut paper, section, table, file)?;
        }
        let mut ftc = FtcGains::<N>::default_choice();
        g.ftc.apply(file, &mut ftc)?;
        let mut fxt = default_fxtntsmc::<N>();
        g.fxtntsmc.apply(file, &mut fxt)?;
        let bound = match &g.ftdob.bound {
            Some(b) => b.to_array::<N>(file, "gains.ftdob.bound")?,
            None => [DEFAULT_FTDOB_BOUND; N],
        };
        let mut ftdob = FtdobGains::from_derivative_bound(bound, 0.0);
        let explicit = FtdobOverrides {
            k1: g.ftdob.k1.clone(),
            k2: g.ftdob.k2.clone(),
            mu: g.ftdob.mu.clone(),
        };
        explicit.apply(file, &mut ftdob)?;
        let fixed_chi = match &sc.controller.fixed_chi {
            Some(c) => c.to_array::<N>(file, "controller.fixed_chi")?,
            None => [DEFAULT_FIXED_CHI; N],
        };
        Ok(Self {
            paper,
            ftdob,
            ftc,
            fxtntsmc: fxt,
            fixed_chi,
        })
    }
}

/// Writes `[gains.<section>]` overrides (gain-file keys) into `g`.
fn apply_gain_overrides<const N: usize>(
    g: &mut PaperGains<N>,
    section: &str,
    table: &GainOverrides,
    file: &str,
) -> Result<(), ScenarioError> {
    for (key, value) in table {
        let field = format!("gains.{section}.{key}");
        let Some(idx) = crate::gains_file::field_index(section, key) else {
            return Err(ScenarioError::invalid(
                file,
                field,
                value,
                format!(
                    "unknown gain; [gains.{section}] takes the gain-file keys: {}",
                    crate::gains_file::section_keys(section)
                ),
            ));
        };
        crate::gains_file::set_field(g, idx, value.to_array::<N>(file, &field)?);
    }
    Ok(())
}
