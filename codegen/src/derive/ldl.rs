//! The symbolic LDLᵀ factorisation shared by the momentum map and the forward dynamics.

use crate::expr::{Graph, Id};

/// A symbolic LDLᵀ factorisation `A = L D Lᵀ` (unit lower-triangular `L`), unrolled;
/// zeros of `A` stay zeros of `L` where the structure allows.
pub(super) struct Ldl {
    l: Vec<Vec<Id>>,
    /// The pivots `D_jj`, in order.
    pub pivots: Vec<Id>,
    inv_pivots: Vec<Id>,
}

impl Ldl {
    /// Factor the symmetric matrix `a`.
    pub fn factor(g: &mut Graph, a: &[Vec<Id>]) -> Self {
        let n = a.len();
        let one = g.one();
        let mut l = vec![vec![g.zero(); n]; n];
        let mut piv = vec![g.zero(); n];
        let mut inv = vec![g.zero(); n];
        for j in 0..n {
            let mut djj = a[j][j];
            for k in 0..j {
                let t = g.mul(l[j][k], l[j][k]);
                let t = g.mul(t, piv[k]);
                djj = g.sub(djj, t);
            }
            piv[j] = djj;
            inv[j] = g.div(one, djj);
            for i in (j + 1)..n {
                let mut x = a[i][j];
                for k in 0..j {
                    let t = g.mul(l[i][k], l[j][k]);
                    let t = g.mul(t, piv[k]);
                    x = g.sub(x, t);
                }
                l[i][j] = g.mul(x, inv[j]);
            }
        }
        Ldl {
            l,
            pivots: piv,
            inv_pivots: inv,
        }
    }

    /// `A⁻¹ b`: `L y = b`, then `D Lᵀ x = y`.
    pub fn solve(&self, g: &mut Graph, b: &[Id]) -> Vec<Id> {
        let n = b.len();
        let mut y = vec![g.zero(); n];
        for i in 0..n {
            let mut r = b[i];
            for k in 0..i {
                let t = g.mul(self.l[i][k], y[k]);
                r = g.sub(r, t);
            }
            y[i] = r;
        }
        let mut x = vec![g.zero(); n];
        for i in (0..n).rev() {
            let mut r = g.mul(y[i], self.inv_pivots[i]);
            for k in (i + 1)..n {
                let t = g.mul(self.l[k][i], x[k]);
                r = g.sub(r, t);
            }
            x[i] = r;
        }
        x
    }
}
