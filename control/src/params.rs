//! Run-time checks of a generated model's parameters: what the generated `Model::new`
//! (and [`crate::GeneratedModel::parametric`]) run before they build a model.
//!
//! Every parameter must be finite and within the physical range fxt-codegen states for
//! its kind (docs/derivation.md, "Numeric ranges and the numeric check"): masses in
//! `[0, 10⁷]` kg, lengths within `±10⁴` m, inertia components within `±10¹⁵` kg·m². The
//! parameter-only subexpressions computed from them (for example a division by the total
//! mass) must be finite too. The physical consistency of each inertia tensor is checked
//! at generation time only; a parameter set whose inertia matrix is not positive
//! definite is reported by the forward dynamics ([`crate::SingularInertia`]).

/// Why a parameter set was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamsError {
    /// The number of values is not the model's parameter count.
    Count {
        /// The model's parameter count.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// A parameter is NaN or infinite.
    NotFinite {
        /// The `Params` field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A parameter is outside the range of its kind.
    OutOfRange {
        /// The `Params` field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Smallest value allowed.
        min: f64,
        /// Largest value allowed.
        max: f64,
    },
    /// A parameter-only subexpression is not finite (for example, every mass is zero
    /// and the total mass divides).
    Derived {
        /// Index of the subexpression in the model's cache.
        index: usize,
        /// Its value.
        value: f64,
    },
}

impl core::fmt::Display for ParamsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            ParamsError::Count { expected, found } => write!(
                f,
                "parameters: {found} values given, the model has {expected}"
            ),
            ParamsError::NotFinite { field, value } => {
                write!(f, "parameter `{field}` = {value} is not finite")
            }
            ParamsError::OutOfRange {
                field,
                value,
                min,
                max,
            } => write!(
                f,
                "parameter `{field}` = {value:e} is outside its range [{min:e}, {max:e}]"
            ),
            ParamsError::Derived { index, value } => write!(
                f,
                "parameters make the dynamics undefined: parameter-only subexpression {index} is {value} (is every mass zero?)"
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ParamsError {}

/// Every value finite and within its `(min, max)` range; `names` are the fields, in the
/// same order.
pub fn check_values(
    values: &[f64],
    names: &[&'static str],
    ranges: &[(f64, f64)],
) -> Result<(), ParamsError> {
    for ((&value, &field), &(min, max)) in values.iter().zip(names).zip(ranges) {
        if !value.is_finite() {
            return Err(ParamsError::NotFinite { field, value });
        }
        if !(min..=max).contains(&value) {
            return Err(ParamsError::OutOfRange {
                field,
                value,
                min,
                max,
            });
        }
    }
    Ok(())
}

/// Every parameter-only subexpression is finite.
pub fn check_derived(derived: &[f64]) -> Result<(), ParamsError> {
    match derived.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(ParamsError::Derived {
            index,
            value: derived[index],
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_must_be_finite_and_in_range() {
        let names = ["a_mass", "a_com_x"];
        let ranges = [(0.0, 1e7), (-1e4, 1e4)];
        assert_eq!(check_values(&[1.0, 0.5], &names, &ranges), Ok(()));
        assert_eq!(
            check_values(&[f64::NAN, 0.5], &names, &ranges)
                .unwrap_err()
                .to_string(),
            "parameter `a_mass` = NaN is not finite"
        );
        assert!(matches!(
            check_values(&[1.0, 1e200], &names, &ranges),
            Err(ParamsError::OutOfRange {
                field: "a_com_x",
                ..
            })
        ));
        assert!(check_values(&[-1.0, 0.0], &names, &ranges).is_err());
        assert_eq!(
            check_derived(&[1.0, f64::INFINITY]),
            Err(ParamsError::Derived {
                index: 1,
                value: f64::INFINITY
            })
        );
    }
}
