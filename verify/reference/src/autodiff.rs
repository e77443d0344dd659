//! Exact derivatives of a mass matrix with forward-mode dual numbers, the
//! Christoffel-symbol Coriolis matrix, and small linear-algebra helpers.

use nalgebra::{DMatrix, DVector};
use num_dual::Dual64;

/// `q + ε·dir` as dual numbers.
pub(crate) fn seed(q: &[f64], dir: &[f64]) -> Vec<Dual64> {
    q.iter()
        .zip(dir)
        .map(|(&x, &d)| Dual64::new(x, d))
        .collect()
}

/// `q + ε·e_k`.
fn seed_unit(q: &[f64], k: usize) -> Vec<Dual64> {
    q.iter()
        .enumerate()
        .map(|(i, &x)| Dual64::new(x, if i == k { 1.0 } else { 0.0 }))
        .collect()
}

/// Directional derivative `Σ_k ∂H/∂q_k · dir_k` (exact to rounding).
pub(crate) fn directional_derivative<F>(q: &[f64], dir: &[f64], h: F) -> DMatrix<f64>
where
    F: Fn(&[Dual64]) -> DMatrix<Dual64>,
{
    assert_eq!(q.len(), dir.len(), "direction vector length");
    h(&seed(q, dir)).map(|d| d.eps)
}

/// All partial derivatives `∂H/∂q_k`, `k = 0..q.len()`. `active[k] == false` declares that
/// `H` does not depend on `q_k` (by construction); that partial is then exactly zero and
/// not evaluated.
pub(crate) fn partials<F>(q: &[f64], active: &[bool], h: F) -> Vec<DMatrix<f64>>
where
    F: Fn(&[Dual64]) -> DMatrix<Dual64>,
{
    mass_and_partials(q, active, h).1
}

/// `H(q)` and all `∂H/∂q_k` (see [`partials`]).
fn mass_and_partials<F>(q: &[f64], active: &[bool], h: F) -> (DMatrix<f64>, Vec<DMatrix<f64>>)
where
    F: Fn(&[Dual64]) -> DMatrix<Dual64>,
{
    let n = q.len();
    assert_eq!(active.len(), n, "mask length");
    let mut value = None;
    let mut dh = Vec::with_capacity(n);
    for (k, &is_active) in active.iter().enumerate() {
        if is_active {
            let d = h(&seed_unit(q, k));
            if value.is_none() {
                value = Some(d.map(|x| x.re));
            }
            dh.push(d.map(|x| x.eps));
        } else {
            dh.push(DMatrix::zeros(0, 0)); // filled below once the size is known
        }
    }
    let value = value.unwrap_or_else(|| h(&seed(q, &vec![0.0; n])).map(|x| x.re));
    for d in dh.iter_mut() {
        if d.nrows() != value.nrows() {
            *d = DMatrix::zeros(value.nrows(), value.ncols());
        }
    }
    (value, dh)
}

/// Christoffel-symbol Coriolis matrix
/// `C_ij = Σ_k ½ (∂H_ij/∂q_k + ∂H_ik/∂q_j − ∂H_jk/∂q_i) q̇_k`.
pub(crate) fn christoffel<F>(q: &[f64], qd: &[f64], active: &[bool], h: F) -> DMatrix<f64>
where
    F: Fn(&[Dual64]) -> DMatrix<Dual64>,
{
    mass_and_christoffel(q, qd, active, h).1
}

/// `(H(q), C(q, q̇))` from one dual evaluation of `H` per active coordinate.
pub(crate) fn mass_and_christoffel<F>(
    q: &[f64],
    qd: &[f64],
    active: &[bool],
    h: F,
) -> (DMatrix<f64>, DMatrix<f64>)
where
    F: Fn(&[Dual64]) -> DMatrix<Dual64>,
{
    let n = q.len();
    assert_eq!(qd.len(), n, "velocity vector length");
    let (value, dh) = mass_and_partials(q, active, h);
    let c = DMatrix::from_fn(n, n, |i, j| {
        0.5 * (0..n)
            .map(|k| (dh[k][(i, j)] + dh[j][(i, k)] - dh[i][(j, k)]) * qd[k])
            .sum::<f64>()
    });
    (value, c)
}

/// Solves `H x = rhs` for a symmetric positive definite `H`.
///
/// # Panics
/// If `H` is not positive definite.
pub(crate) fn spd_solve(h: DMatrix<f64>, rhs: &DVector<f64>, what: &str) -> DVector<f64> {
    match h.clone().cholesky() {
        Some(c) => c.solve(rhs),
        None => panic!("{what}: mass matrix is not positive definite: {h}"),
    }
}
