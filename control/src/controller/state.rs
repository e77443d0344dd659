//! Controller states as fixed-size vectors a simulator can integrate.
//!
//! A controller's internal states (observer states `φ`, `T̂`, `χ̂`, filter states, stored
//! initial values …) are plain `Copy` structs of `[f64; N]` blocks. [`StateVector`] gives a
//! simulator the few vector operations an explicit integrator (RK4, Euler) needs, plus
//! element access and labels for logging — without allocation.
//!
//! There is deliberately no `as_slice`: a composite state ([`ControllerState`]) holds two
//! independent structs, which are not one contiguous `[f64]` without `unsafe` (and this crate
//! forbids `unsafe`). [`StateVector::get`] and [`StateVector::copy_to`] cover the same needs.

/// Name and coordinate of one element of a [`StateVector`], for plot legends and CSV headers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateLabel {
    /// Quantity name, e.g. `"t_hat"` for `T̂`.
    pub name: &'static str,
    /// Coordinate index `i` (0-based) of the quantity.
    pub index: usize,
}

/// A fixed-length real vector of controller states.
///
/// Elements are numbered `0..LEN`; the numbering is stable (blocks in declaration order, each
/// block in coordinate order) so that `get`, `get_mut`, `label` and `copy_to` agree.
pub trait StateVector: Copy + core::fmt::Debug {
    /// Number of scalar states.
    const LEN: usize;

    /// All-zero state (also the derivative of a state that does not move).
    fn zero() -> Self;

    /// `self += a · x` (the only operation an explicit Runge–Kutta step needs).
    fn axpy(&mut self, a: f64, x: &Self);

    /// Element `i`. Panics if `i >= LEN`.
    fn get(&self, i: usize) -> f64;

    /// Mutable element `i`. Panics if `i >= LEN`.
    fn get_mut(&mut self, i: usize) -> &mut f64;

    /// Label of element `i`. Panics if `i >= LEN`.
    fn label(i: usize) -> StateLabel;

    /// Number of scalar states (same as [`Self::LEN`]).
    #[inline]
    fn len() -> usize {
        Self::LEN
    }

    /// `true` if every element is finite.
    fn is_finite(&self) -> bool {
        (0..Self::LEN).all(|i| self.get(i).is_finite())
    }

    /// Index and value of the first non-finite element, if any.
    fn first_non_finite(&self) -> Option<(usize, f64)> {
        (0..Self::LEN)
            .map(|i| (i, self.get(i)))
            .find(|(_, v)| !v.is_finite())
    }

    /// Copies the elements into `out[..LEN]`; returns `LEN`. Panics if `out` is shorter.
    fn copy_to(&self, out: &mut [f64]) -> usize {
        for (i, o) in out[..Self::LEN].iter_mut().enumerate() {
            *o = self.get(i);
        }
        Self::LEN
    }
}

/// The empty state of a component without internal states.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoState;

impl StateVector for NoState {
    const LEN: usize = 0;
    #[inline]
    fn zero() -> Self {
        NoState
    }
    #[inline]
    fn axpy(&mut self, _a: f64, _x: &Self) {}
    fn get(&self, i: usize) -> f64 {
        panic!("NoState has no element {i}")
    }
    fn get_mut(&mut self, i: usize) -> &mut f64 {
        panic!("NoState has no element {i}")
    }
    fn label(i: usize) -> StateLabel {
        panic!("NoState has no element {i}")
    }
    #[inline]
    fn is_finite(&self) -> bool {
        true
    }
}

/// State of a composed controller: the tracking law's states, then the observer's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerState<L, O> {
    /// States of the surface/reaching-law part (e.g. `s₁(0)` of the FTC (46)).
    pub law: L,
    /// States of the disturbance observer (e.g. `φ`, `T̂`, `χ̂` of FASMDOB (8)–(11)).
    pub observer: O,
}

impl<L: StateVector, O: StateVector> StateVector for ControllerState<L, O> {
    const LEN: usize = L::LEN + O::LEN;
    #[inline]
    fn zero() -> Self {
        Self {
            law: L::zero(),
            observer: O::zero(),
        }
    }
    #[inline]
    fn axpy(&mut self, a: f64, x: &Self) {
        self.law.axpy(a, &x.law);
        self.observer.axpy(a, &x.observer);
    }
    fn get(&self, i: usize) -> f64 {
        if i < L::LEN {
            self.law.get(i)
        } else {
            self.observer.get(i - L::LEN)
        }
    }
    fn get_mut(&mut self, i: usize) -> &mut f64 {
        if i < L::LEN {
            self.law.get_mut(i)
        } else {
            self.observer.get_mut(i - L::LEN)
        }
    }
    fn label(i: usize) -> StateLabel {
        if i < L::LEN {
            L::label(i)
        } else {
            O::label(i - L::LEN)
        }
    }
    #[inline]
    fn is_finite(&self) -> bool {
        self.law.is_finite() && self.observer.is_finite()
    }
}

/// Declares a `pub struct $name<const N: usize>` whose fields are all `[f64; N]` and
/// implements [`StateVector`] for it (fields in declaration order, label = field name).
macro_rules! state_struct {
    (
        $(#[$meta:meta])*
        $name:ident {
            $( $(#[$fmeta:meta])* $field:ident ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct $name<const N: usize> {
            $( $(#[$fmeta])* pub $field: [f64; N], )+
        }

        impl<const N: usize> $crate::controller::state::StateVector for $name<N> {
            const LEN: usize = N * [$(stringify!($field)),+].len();

            #[inline]
            fn zero() -> Self {
                Self { $( $field: [0.0; N], )+ }
            }

            #[inline]
            fn axpy(&mut self, a: f64, x: &Self) {
                $(
                    for (d, s) in self.$field.iter_mut().zip(x.$field.iter()) {
                        *d += a * s;
                    }
                )+
            }

            fn get(&self, i: usize) -> f64 {
                assert!(i < Self::LEN, "state index {i} out of range");
                [$( &self.$field ),+][i / N][i % N]
            }

            fn get_mut(&mut self, i: usize) -> &mut f64 {
                assert!(i < Self::LEN, "state index {i} out of range");
                let block = [$( &mut self.$field ),+]
                    .into_iter()
                    .nth(i / N)
                    .expect("index checked above");
                &mut block[i % N]
            }

            fn label(i: usize) -> $crate::controller::state::StateLabel {
                assert!(i < Self::LEN, "state index {i} out of range");
                $crate::controller::state::StateLabel {
                    name: [$(stringify!($field)),+][i / N],
                    index: i % N,
                }
            }

            #[inline]
            fn is_finite(&self) -> bool {
                true $( && self.$field.iter().all(|v| v.is_finite()) )+
            }
        }
    };
}
pub(crate) use state_struct;

#[cfg(test)]
mod tests {
    use super::*;

    state_struct! {
        /// Test state.
        Two {
            /// first
            a,
            /// second
            b,
        }
    }

    #[test]
    fn macro_state_indexing_axpy_and_labels() {
        let mut x = Two::<3> {
            a: [1.0, 2.0, 3.0],
            b: [4.0, 5.0, 6.0],
        };
        assert_eq!(<Two<3> as StateVector>::LEN, 6);
        assert_eq!(x.get(4), 5.0);
        *x.get_mut(0) = -1.0;
        assert_eq!(x.a[0], -1.0);
        let l = Two::<3>::label(5);
        assert_eq!((l.name, l.index), ("b", 2));
        let y = x;
        x.axpy(2.0, &y);
        assert_eq!(x.b, [12.0, 15.0, 18.0]);
        assert!(x.is_finite());
        x.b[1] = f64::NAN;
        assert!(!x.is_finite());
        assert_eq!(x.first_non_finite().map(|p| p.0), Some(4));
        let mut buf = [0.0; 6];
        assert_eq!(y.copy_to(&mut buf), 6);
        assert_eq!(buf, [-1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    }

    #[test]
    fn composite_state_concatenates() {
        type S = ControllerState<NoState, Two<2>>;
        assert_eq!(S::LEN, 4);
        let mut x = S::zero();
        *x.get_mut(3) = 7.0;
        assert_eq!(x.observer.b[1], 7.0);
        assert_eq!(S::label(2).name, "b");
        type P = ControllerState<Two<1>, Two<2>>;
        let mut p = P::zero();
        *p.get_mut(2) = 1.0;
        assert_eq!(p.observer.a[0], 1.0);
        assert_eq!(P::label(1).name, "b");
        assert_eq!(P::label(1).index, 0);
    }
}
