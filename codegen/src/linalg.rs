//! Tiny fixed-size f64 linear algebra for model preprocessing (rotations, inertia checks).

pub type Vec3 = [f64; 3];
pub type Mat3 = [[f64; 3]; 3];

pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, cij) in row.iter_mut().enumerate() {
            *cij = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

pub fn mat_vec(a: &Mat3, v: &Vec3) -> Vec3 {
    [
        a[0][0] * v[0] + a[0][1] * v[1] + a[0][2] * v[2],
        a[1][0] * v[0] + a[1][1] * v[1] + a[1][2] * v[2],
        a[2][0] * v[0] + a[2][1] * v[1] + a[2][2] * v[2],
    ]
}

pub fn transpose(a: &Mat3) -> Mat3 {
    let mut t = [[0.0; 3]; 3];
    for (i, row) in a.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            t[j][i] = x;
        }
    }
    t
}

pub fn dot(a: &Vec3, b: &Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross(a: &Vec3, b: &Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn norm(a: &Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// Default tolerance of [`snap_angle`] (rad); manifests may widen it (`angle_tolerance`).
pub const DEFAULT_ANGLE_TOLERANCE: f64 = 1e-9;

/// Largest `angle_tolerance` a manifest may ask for (rad).
pub const MAX_ANGLE_TOLERANCE: f64 = 1e-3;

/// Snap an angle to the nearest multiple of π/2 when it is within `1e-9` rad of it.
///
/// Decision: URDF files routinely write π/2 as `1.57079632679` (error 5e-12). Taken
/// literally, `cos` of it is 4.9e-12 instead of 0 and every product it touches survives
/// into the generated code. Snapping makes those rotation entries exactly 0 or ±1 so that
/// zeros are dropped; the change in H is far below the 1e-9 agreement the tests demand
/// against the unsnapped numeric reference. Angles such as `1.5708` (error 3.7e-6) are
/// real data and are kept as written — unless the manifest sets `angle_tolerance`
/// ([`snap_angle_within`]), which is the model owner's statement that they mean π/2.
pub fn snap_angle(a: f64) -> f64 {
    snap_angle_within(a, DEFAULT_ANGLE_TOLERANCE)
}

/// [`snap_angle`] with tolerance `tol` (rad).
pub fn snap_angle_within(a: f64, tol: f64) -> f64 {
    let quarter = std::f64::consts::FRAC_PI_2;
    let k = (a / quarter).round();
    if (a - k * quarter).abs() <= tol {
        k * quarter
    } else {
        a
    }
}

/// `(sin, cos)` of an angle after [`snap_angle_within`], with exact values at multiples
/// of π/2.
fn sin_cos_snapped(a: f64, tol: f64) -> (f64, f64) {
    let a = snap_angle_within(a, tol);
    let quarter = std::f64::consts::FRAC_PI_2;
    let k = (a / quarter).round();
    if a == k * quarter {
        match (k as i64).rem_euclid(4) {
            0 => (0.0, 1.0),
            1 => (1.0, 0.0),
            2 => (0.0, -1.0),
            _ => (-1.0, 0.0),
        }
    } else {
        a.sin_cos()
    }
}

/// URDF rotation from roll-pitch-yaw: `R = Rz(yaw) · Ry(pitch) · Rx(roll)`.
pub fn rpy_to_matrix(rpy: &Vec3) -> Mat3 {
    rpy_to_matrix_within(rpy, DEFAULT_ANGLE_TOLERANCE)
}

/// [`rpy_to_matrix`] with the angles snapped within `tol` (rad).
pub fn rpy_to_matrix_within(rpy: &Vec3, tol: f64) -> Mat3 {
    let (sr, cr) = sin_cos_snapped(rpy[0], tol);
    let (sp, cp) = sin_cos_snapped(rpy[1], tol);
    let (sy, cy) = sin_cos_snapped(rpy[2], tol);
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Eigenvalues of a symmetric 3×3 matrix, ascending (cyclic Jacobi rotations).
pub fn symmetric_eigenvalues(m: &Mat3) -> [f64; 3] {
    let mut a = *m;
    for _sweep in 0..50 {
        let off = a[0][1].powi(2) + a[0][2].powi(2) + a[1][2].powi(2);
        let scale = a[0][0].powi(2) + a[1][1].powi(2) + a[2][2].powi(2) + off;
        if off <= 1e-30 * scale.max(f64::MIN_POSITIVE) {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // A ← Jᵀ A J with J the rotation in the (p, q) plane.
            let mut j = IDENTITY;
            j[p][p] = c;
            j[q][q] = c;
            j[p][q] = s;
            j[q][p] = -s;
            a = mat_mul(&transpose(&j), &mat_mul(&a, &j));
        }
    }
    let mut e = [a[0][0], a[1][1], a[2][2]];
    e.sort_by(|x, y| x.total_cmp(y));
    e
}

#[cfg(test)]
#[allow(clippy::approx_constant)] // the URDF-style approximations are the point
mod tests {
    use super::*;

    #[test]
    fn rpy_matches_urdf_convention() {
        // yaw of +90°: x axis maps to +y.
        let r = rpy_to_matrix(&[0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        assert_eq!(mat_vec(&r, &[1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
        // roll of +90°: y maps to +z.
        let r = rpy_to_matrix(&[1.57079632679, 0.0, 0.0]);
        assert_eq!(mat_vec(&r, &[0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        // generic angles: orthonormal.
        let r = rpy_to_matrix(&[0.3, -0.7, 1.1]);
        let rt_r = mat_mul(&transpose(&r), &r);
        for (i, row) in rt_r.iter().enumerate() {
            for (j, &x) in row.iter().enumerate() {
                assert!((x - IDENTITY[i][j]).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn snapping_only_touches_near_quarter_turns() {
        assert_eq!(snap_angle(1.57079632679), std::f64::consts::FRAC_PI_2);
        assert_eq!(snap_angle(1.5708), 1.5708);
        assert_eq!(snap_angle(-3.14159265359), -std::f64::consts::PI);
    }

    #[test]
    fn eigenvalues_of_rotated_diagonal() {
        let r = rpy_to_matrix(&[0.4, 0.2, -1.0]);
        let d = [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.5]];
        let m = mat_mul(&r, &mat_mul(&d, &transpose(&r)));
        let e = symmetric_eigenvalues(&m);
        for (x, y) in e.iter().zip([1.0, 2.0, 3.5]) {
            assert!((x - y).abs() < 1e-12, "{e:?}");
        }
    }
}
