//! The two kinds of numbers in a URDF: parameters (masses, centres of mass, inertia
//! components, joint offsets), which become fields of the generated `Params`, and
//! orientations (`rpy`), which are structural and folded in — snapped to multiples of π/2
//! within the model's angle tolerance.

use super::{Param, ParamId};
use crate::linalg::{self, Mat3, Vec3};
use std::collections::HashMap;

/// The model's parameters, in the order they are read; field names made unique.
#[derive(Default)]
pub(super) struct ParamTable {
    pub params: Vec<Param>,
    used: HashMap<String, usize>,
}

impl ParamTable {
    /// Add a parameter; a field name already taken gets the suffix `_2`, `_3`, ….
    pub fn add(&mut self, field: String, doc: String, value: f64) -> ParamId {
        let n = self.used.entry(field.clone()).or_insert(0);
        *n += 1;
        let field = if *n == 1 {
            field
        } else {
            format!("{field}_{n}")
        };
        self.params.push(Param { field, doc, value });
        ParamId(self.params.len() - 1)
    }
}

/// Rotation matrices from `rpy` angles, snapping angles within `tolerance` of a multiple
/// of π/2, and a record of the angles the tolerance changed beyond the default snapping.
pub(super) struct Rotations {
    tolerance: f64,
    /// `(element and angle, angle as written, angle used)`.
    pub snapped: Vec<(String, f64, f64)>,
}

impl Rotations {
    pub fn new(tolerance: f64) -> Self {
        Rotations {
            tolerance,
            snapped: Vec::new(),
        }
    }

    /// The rotation of `rpy` (of `element`, for the record).
    pub fn rpy(&mut self, element: String, rpy: &Vec3) -> Mat3 {
        for (k, &a) in rpy.iter().enumerate() {
            let used = linalg::snap_angle_within(a, self.tolerance);
            if used != linalg::snap_angle(a) {
                self.snapped.push((
                    format!("{element} {}", ["roll", "pitch", "yaw"][k]),
                    a,
                    used,
                ));
            }
        }
        linalg::rpy_to_matrix_within(rpy, self.tolerance)
    }
}
