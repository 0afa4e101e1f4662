//! In-place LU factorization with partial pivoting for the small dense systems of the Radau
//! iteration (the real matrix γ̂/h I - J and the complex (α + iβ)/h I - J).
//!
//! nalgebra's `LU` is general; this one is written for the step loop: the storage is allocated
//! once per solve and refilled for every factorization, so a factorization neither allocates
//! (also for `Dyn` systems) nor builds a permutation sequence. Doolittle elimination with row
//! pivoting by the largest |re| + |im| (the pivot rule of Hairer's DEC/DECC); Golub & Van Loan,
//! *Matrix Computations*, 4th ed., Algorithm 3.4.1.

use nalgebra::{Complex, DefaultAllocator, Dim, OMatrix, OVector, allocator::Allocator};
use std::ops::{Div, Mul, Neg, Sub};

/// The scalars the factorization works on: f64 and Complex<f64>.
pub(crate) trait LuScalar:
    Copy
    + nalgebra::Scalar
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The pivot size |re| + |im|.
    fn magnitude(self) -> f64;
    /// Zero.
    fn zero() -> Self;
    /// One.
    fn one() -> Self;
}

impl LuScalar for f64 {
    fn magnitude(self) -> f64 {
        self.abs()
    }
    fn zero() -> Self {
        0.0
    }
    fn one() -> Self {
        1.0
    }
}

impl LuScalar for Complex<f64> {
    fn magnitude(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    fn zero() -> Self {
        Complex::new(0.0, 0.0)
    }
    fn one() -> Self {
        Complex::new(1.0, 0.0)
    }
}

/// P A = L U of an n×n matrix, stored in place (unit lower triangle below the diagonal).
pub(crate) struct Lu<T: LuScalar, D: Dim>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    lu: OMatrix<T, D, D>,
    /// Row exchanged with row k at elimination step k.
    pivots: OVector<usize, D>,
    /// 1/u_kk, so that the solves multiply instead of divide.
    inv_diag: OVector<T, D>,
}

impl<T: LuScalar, D: Dim> Lu<T, D>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    /// Storage for an n×n factorization (filled by [`Lu::factor`]).
    pub(crate) fn new(dim: D) -> Self {
        Lu {
            lu: OMatrix::from_element_generic(dim, dim, T::zero()),
            pivots: OVector::from_element_generic(dim, nalgebra::Const::<1>, 0),
            inv_diag: OVector::from_element_generic(dim, nalgebra::Const::<1>, T::zero()),
        }
    }

    /// Factors the matrix with entries `entry(i, j)`. False if a pivot is exactly zero or not
    /// finite (the matrix is singular to working precision, or the Jacobian held NaN).
    pub(crate) fn factor(&mut self, mut entry: impl FnMut(usize, usize) -> T) -> bool {
        let n = self.lu.nrows(); // a constant for `Const<N>`, so the loops unroll
        let a = self.lu.as_mut_slice(); // column-major: a[i + n j]
        for j in 0..n {
            for i in 0..n {
                a[i + n * j] = entry(i, j);
            }
        }
        for k in 0..n {
            let mut p = k;
            let mut best = a[k + n * k].magnitude();
            for i in k + 1..n {
                let m = a[i + n * k].magnitude();
                if m > best {
                    best = m;
                    p = i;
                }
            }
            self.pivots[k] = p;
            if best == 0.0 || !best.is_finite() {
                return false;
            }
            if p != k {
                for j in 0..n {
                    a.swap(k + n * j, p + n * j);
                }
            }
            let inv_pivot = T::one() / a[k + n * k];
            self.inv_diag[k] = inv_pivot;
            for i in k + 1..n {
                a[i + n * k] = a[i + n * k] * inv_pivot;
            }
            for j in k + 1..n {
                let akj = a[k + n * j];
                if akj.magnitude() == 0.0 {
                    continue;
                }
                for i in k + 1..n {
                    a[i + n * j] = a[i + n * j] - a[i + n * k] * akj;
                }
            }
        }
        true
    }

    /// Overwrites b with A⁻¹ b.
    pub(crate) fn solve_mut(&self, b: &mut OVector<T, D>) {
        let n = self.lu.nrows(); // a constant for `Const<N>`, so the loops unroll
        let a = self.lu.as_slice();
        let x = b.as_mut_slice();
        for k in 0..n {
            let p = self.pivots[k];
            if p != k {
                x.swap(k, p);
            }
        }
        // L y = P b (unit diagonal), column-oriented
        for k in 0..n {
            let xk = x[k];
            for i in k + 1..n {
                x[i] = x[i] - a[i + n * k] * xk;
            }
        }
        // U x = y
        for k in (0..n).rev() {
            x[k] = x[k] * self.inv_diag[k];
            let xk = x[k];
            for i in 0..k {
                x[i] = x[i] - a[i + n * k] * xk;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Const, DMatrix, DVector, Dyn, Matrix3, Vector3};

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        // a zero leading entry forces a row exchange
        let a = Matrix3::new(0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 4.0, -1.0, 3.0);
        let x = Vector3::new(1.0, -2.0, 0.5);
        let mut lu = Lu::<f64, Const<3>>::new(Const::<3>);
        assert!(lu.factor(|i, j| a[(i, j)]));
        let mut b = a * x;
        lu.solve_mut(&mut b);
        assert!((b - x).amax() < 1e-15, "{b}");
    }

    #[test]
    fn complex_dynamic_system_matches_nalgebra() {
        let n = 7;
        let a = DMatrix::from_fn(n, n, |i, j| {
            Complex::new(
                ((i * 7 + j * 3) % 11) as f64 - 5.0 + if i == j { 20.0 } else { 0.0 },
                ((i + 2 * j) % 5) as f64 - 2.0,
            )
        });
        let b = DVector::from_fn(n, |i, _| Complex::new(i as f64, 1.0 - i as f64));
        let want = a.clone().lu().solve(&b).unwrap();
        let mut lu = Lu::<Complex<f64>, Dyn>::new(Dyn(n));
        assert!(lu.factor(|i, j| a[(i, j)]));
        let mut x = b.clone();
        lu.solve_mut(&mut x);
        let err = (x - want).iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(err < 1e-14, "{err}");
    }

    #[test]
    fn singular_and_nan_matrices_are_refused() {
        let mut lu = Lu::<f64, Const<3>>::new(Const::<3>);
        let singular = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 0.0, 1.0);
        assert!(!lu.factor(|i, j| singular[(i, j)]));
        assert!(!lu.factor(|i, j| if i == j { f64::NAN } else { 0.0 }));
    }
}
