//! The manifest `<name>.toml`: which URDF, how the base is held, and the generation
//! options. Every key is checked here, before the URDF is read.

use super::{Attitude, Base, StrategyChoice};
use crate::error::{Error, Result};
use crate::linalg::{self, Vec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(rename_all = "kebab-case")]
enum BaseKey {
    Fixed,
    FreeFloating,
}

/// The manifest file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestFile {
    urdf: String,
    base: BaseKey,
    attitude: Option<Attitude>,
    gravity: Option<Vec3>,
    #[serde(default)]
    strategy: StrategyChoice,
    angle_tolerance: Option<f64>,
    #[serde(default)]
    effort: std::collections::BTreeMap<String, f64>,
}

/// A checked manifest.
pub(super) struct Manifest {
    /// The manifest's own text (it enters the model's checksum).
    pub text: String,
    /// The URDF, resolved relative to the manifest.
    pub urdf_path: PathBuf,
    pub base: Base,
    pub strategy: StrategyChoice,
    /// Key `angle_tolerance` (rad), or [`linalg::DEFAULT_ANGLE_TOLERANCE`].
    pub angle_tolerance: f64,
    /// Table `[effort]`: actuator limits (N·m or N) by coordinate name, for coordinates the
    /// URDF gives none (a base attitude, a joint without `<limit effort>`) or to replace the
    /// URDF's.
    pub effort: Vec<(String, f64)>,
}

impl Manifest {
    /// Read and check the manifest at `path`.
    pub fn read(path: &Path) -> Result<Manifest> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let error = |message: String| Error::Manifest {
            path: path.to_path_buf(),
            message,
        };
        let file: ManifestFile = toml::from_str(&text).map_err(|e| {
            error(
                e.message().to_string()
                    + &e.span()
                        .map(|s| format!(" (at byte {})", s.start))
                        .unwrap_or_default(),
            )
        })?;
        let base = base(&file).map_err(error)?;
        let angle_tolerance = angle_tolerance(file.angle_tolerance).map_err(error)?;
        let effort = efforts(&file.effort).map_err(error)?;
        let urdf_path = path
            .parent()
            .unwrap_or_else(|| Path::new("."))
            .join(&file.urdf);
        Ok(Manifest {
            text,
            urdf_path,
            base,
            strategy: file.strategy,
            angle_tolerance,
            effort,
        })
    }
}

/// Largest effort limit accepted (N·m or N): SPART's URDFs write `1e9` for "no limit".
pub const MAX_EFFORT: f64 = 1e12;

/// Table `[effort]`: every value finite and in `(0, MAX_EFFORT]`.
fn efforts(table: &std::collections::BTreeMap<String, f64>) -> Result<Vec<(String, f64)>, String> {
    table
        .iter()
        .map(|(k, &v)| {
            if v.is_finite() && v > 0.0 && v <= MAX_EFFORT {
                Ok((k.clone(), v))
            } else {
                Err(format!(
                    "key `effort.{k:?}` = {v}: an effort limit must be finite, > 0 and <= {MAX_EFFORT:e} (N·m or N)"
                ))
            }
        })
        .collect()
}

/// Keys `base`, `attitude` and `gravity`, which only make sense together.
fn base(file: &ManifestFile) -> Result<Base, String> {
    match (&file.base, file.attitude, file.gravity) {
        (BaseKey::Fixed, None, g) => match g {
            Some(g) if g.iter().any(|x| !x.is_finite()) => {
                Err(format!("key `gravity`: value {g:?} is not finite"))
            }
            Some(g) if g.iter().any(|x| x.abs() > super::validate::MAX_GRAVITY) => Err(format!(
                "key `gravity`: value {g:?} is outside the range |component| ≤ {:e} m/s²",
                super::validate::MAX_GRAVITY
            )),
            g => Ok(Base::Fixed { gravity: g }),
        },
        (BaseKey::Fixed, Some(a), _) => Err(format!(
            "key `attitude` = {a:?} is only meaningful with base = \"free-floating\""
        )),
        (BaseKey::FreeFloating, _, Some(g)) => Err(format!(
            "key `gravity` = {g:?} is not allowed with base = \"free-floating\" (a free-flying robot in orbit has no net gravity)"
        )),
        (BaseKey::FreeFloating, None, None) => Err(
            "base = \"free-floating\" needs key `attitude` = \"actuated\" or \"free\"".into(),
        ),
        (BaseKey::FreeFloating, Some(attitude), None) => Ok(Base::FreeFloating { attitude }),
    }
}

/// Key `angle_tolerance`: how far an `rpy` angle may be from a multiple of π/2 and still be
/// taken as one.
fn angle_tolerance(value: Option<f64>) -> Result<f64, String> {
    match value {
        None => Ok(linalg::DEFAULT_ANGLE_TOLERANCE),
        Some(t) if t.is_finite() && (0.0..=linalg::MAX_ANGLE_TOLERANCE).contains(&t) => Ok(t),
        Some(t) => Err(format!(
            "key `angle_tolerance` = {t}: must be between 0 and {} rad (it is how far an rpy angle may be from a multiple of π/2 and still be taken as one)",
            linalg::MAX_ANGLE_TOLERANCE
        )),
    }
}
