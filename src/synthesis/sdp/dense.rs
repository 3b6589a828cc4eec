//! Dense Cholesky of the m × m Schur complement (column-major, lower triangle) on faer,
//! single-threaded like the rest of the synthesis (the ε search may already run in parallel).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    cholesky_in_place, cholesky_in_place_scratch, LltRegularization,
};
use faer::linalg::cholesky::llt::solve::solve_in_place;
use faer::{MatMut, MatRef, Par};

/// Pivots below this fraction of M's largest diagonal entry are raised to it. M is singular
/// where the LMI does not pin a variable down (V with more columns than the LMI sees of
/// it: a direction v with Σ v_k F_k = 0); the right-hand side has no component along such
/// a v, so any pivot gives a step, and this one keeps it small.
const PIVOT_FLOOR: f64 = 1e-13;

/// Factors M = L Lᵀ in place (L over the lower triangle). False when M is not finite or
/// has a negative pivot beyond the floor's reach.
pub(crate) fn factor(m: &mut [f64], n: usize) -> bool {
    let big = (0..n).map(|i| m[i * n + i]).fold(0.0, f64::max);
    big > 0.0
        && cholesky(
            m,
            n,
            LltRegularization {
                dynamic_regularization_delta: PIVOT_FLOOR * big,
                dynamic_regularization_epsilon: PIVOT_FLOOR * big,
            },
        )
}

/// Factors M = L Lᵀ in place without the pivot floor (false on any non-positive pivot).
pub(crate) fn factor_exact(m: &mut [f64], n: usize) -> bool {
    cholesky(m, n, Default::default())
}

/// faer's LLᵀ in place with `regularization`; false when M is not finite or not positive
/// definite after it.
fn cholesky(m: &mut [f64], n: usize, regularization: LltRegularization<f64>) -> bool {
    if m.iter().any(|v| !v.is_finite()) {
        return false;
    }
    let a = MatMut::from_column_major_slice_mut(m, n, n);
    let mut mem = MemBuffer::new(cholesky_in_place_scratch::<f64>(
        n,
        Par::Seq,
        Default::default(),
    ));
    let stack = MemStack::new(&mut mem);
    cholesky_in_place(a, regularization, Par::Seq, stack, Default::default()).is_ok()
}

/// Solves L Lᵀ y = rhs in place with the factor of [`factor`].
pub(crate) fn solve(l: &[f64], n: usize, rhs: &mut [f64]) {
    let l = MatRef::from_column_major_slice(l, n, n);
    let r = MatMut::from_column_major_slice_mut(rhs, n, 1);
    let mut mem = MemBuffer::new(faer::dyn_stack::StackReq::EMPTY);
    solve_in_place(l, r, Par::Seq, MemStack::new(&mut mem));
}
