//! State lengths known at compile time or at run time.
//!
//! The built-in test equations have one degree of freedom, so their states have 1, 2 or 3
//! components; the steppers keep such states and their stage vectors in fixed-size arrays
//! (registers, after inlining) and the same code serves a linear system through [`Dynamic`]
//! vectors allocated once per run.

use std::fmt::Debug;

use crate::real::Real;

/// The length of a state vector.
pub trait Dim: Copy + Send + Sync + Debug + 'static {
    /// A vector of this length.
    type Buf<T: Real>: AsRef<[T]> + AsMut<[T]> + Clone + Send + Sync + Debug;
    /// Scratch storage for [`Dim::with_scratch`]: nothing for fixed sizes, vectors for dynamic ones.
    type Work<T: Real>: Default + Send + Sync;
    /// The length of the state `[x; v; a]` (one more block of half this length) of the schemes that
    /// carry the last acceleration.
    type Ext: Dim;

    fn len(self) -> usize;
    fn is_empty(self) -> bool {
        self.len() == 0
    }
    fn ext(self) -> Self::Ext;
    fn zeros<T: Real>(self) -> Self::Buf<T>;
    /// Zeros for a block of `len <= self.len()` entries (an implicit stage's positions or
    /// velocities): a whole fixed-size array, whose first `len` entries are the block, or a
    /// vector of exactly `len`.
    fn block<T: Real>(self, len: usize) -> Self::Buf<T>;

    /// Call `f` with `K` zeroed scratch vectors of this length: local arrays for fixed sizes (no
    /// memory traffic once inlined), vectors kept in `work` for dynamic sizes (allocated the first
    /// time only, so a step loop that calls this allocates nothing after its first step).
    fn with_scratch<T: Real, R, const K: usize>(
        self,
        work: &mut Self::Work<T>,
        f: impl FnOnce(&mut [Self::Buf<T>; K]) -> R,
    ) -> R;

    /// [`Dim::with_scratch`] for a caller that overwrites every entry before it reads one: the
    /// vectors hold whatever the last call left in them (zeros the first time), which saves a
    /// pass over each of them per call on a large system.
    #[inline(always)]
    fn with_overwritten_scratch<T: Real, R, const K: usize>(
        self,
        work: &mut Self::Work<T>,
        f: impl FnOnce(&mut [Self::Buf<T>; K]) -> R,
    ) -> R {
        self.with_scratch(work, f)
    }
}

/// A length fixed at compile time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Fixed<const N: usize>;

macro_rules! fixed {
    ($($n:literal => $ext:ty),*) => {$(
        impl Dim for Fixed<$n> {
            type Buf<T: Real> = [T; $n];
            type Work<T: Real> = ();
            type Ext = $ext;
            #[inline(always)]
            fn len(self) -> usize {
                $n
            }
            #[inline(always)]
            fn ext(self) -> $ext {
                <$ext>::from_len($n * 3 / 2)
            }
            #[inline(always)]
            fn zeros<T: Real>(self) -> [T; $n] {
                [T::zero(); $n]
            }
            fn block<T: Real>(self, len: usize) -> [T; $n] {
                assert!(len <= $n, "a block of {len} in a state of {}", $n);
                [T::zero(); $n]
            }
            #[inline(always)]
            fn with_scratch<T: Real, R, const K: usize>(
                self,
                _work: &mut (),
                f: impl FnOnce(&mut [[T; $n]; K]) -> R,
            ) -> R {
                let mut s = [[T::zero(); $n]; K];
                f(&mut s)
            }
        }
    )*};
}

/// Build a dimension from a length (used by [`Dim::ext`]).
trait FromLen {
    fn from_len(n: usize) -> Self;
}
impl<const N: usize> FromLen for Fixed<N> {
    fn from_len(_: usize) -> Self {
        Fixed
    }
}
impl FromLen for Dynamic {
    fn from_len(n: usize) -> Self {
        Dynamic(n)
    }
}

// A second-order state of one degree of freedom [x; v] extends to [x; v; a]. The other fixed
// sizes are first-order states, which no carrying scheme integrates; their extension is unused.
fixed!(1 => Dynamic, 2 => Fixed<3>, 3 => Dynamic);

/// A length known at run time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Dynamic(pub usize);

impl Dim for Dynamic {
    type Buf<T: Real> = Vec<T>;
    type Work<T: Real> = Vec<Vec<T>>;
    type Ext = Dynamic;
    fn len(self) -> usize {
        self.0
    }
    fn ext(self) -> Dynamic {
        Dynamic(self.0 * 3 / 2)
    }
    fn zeros<T: Real>(self) -> Vec<T> {
        vec![T::zero(); self.0]
    }
    fn block<T: Real>(self, len: usize) -> Vec<T> {
        vec![T::zero(); len]
    }
    #[inline]
    fn with_scratch<T: Real, R, const K: usize>(
        self,
        work: &mut Vec<Vec<T>>,
        f: impl FnOnce(&mut [Vec<T>; K]) -> R,
    ) -> R {
        if work.len() < K || work.first().is_some_and(|w| w.len() != self.0) {
            *work = vec![vec![T::zero(); self.0]; K];
        }
        for w in work[..K].iter_mut() {
            w.fill(T::zero());
        }
        let s: &mut [Vec<T>; K] = (&mut work[..K])
            .try_into()
            .expect("work holds at least K vectors");
        f(s)
    }
    #[inline]
    fn with_overwritten_scratch<T: Real, R, const K: usize>(
        self,
        work: &mut Vec<Vec<T>>,
        f: impl FnOnce(&mut [Vec<T>; K]) -> R,
    ) -> R {
        if work.len() < K || work.first().is_some_and(|w| w.len() != self.0) {
            *work = vec![vec![T::zero(); self.0]; K];
        }
        let s: &mut [Vec<T>; K] = (&mut work[..K])
            .try_into()
            .expect("work holds at least K vectors");
        f(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_and_dynamic_scratch_have_the_asked_length() {
        let n = Fixed::<2>.with_scratch::<f64, _, 3>(&mut (), |s| {
            s[1][0] = 1.0;
            s.iter().map(|v| v.len()).sum::<usize>()
        });
        assert_eq!(n, 6);
        let mut work = Vec::new();
        for _ in 0..2 {
            let n = Dynamic(5).with_scratch::<f64, _, 4>(&mut work, |s| {
                assert!(s.iter().all(|v| v.iter().all(|c| *c == 0.0)));
                s[3][4] = 2.0;
                s.iter().map(|v| v.len()).sum::<usize>()
            });
            assert_eq!(n, 20);
        }
        assert_eq!(Fixed::<2>.ext().len(), 3);
        assert_eq!(Dynamic(8).ext().len(), 12);
    }
}
