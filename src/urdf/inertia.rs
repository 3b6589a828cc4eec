//! Physical validity of a rotational inertia (about the centre of mass): symmetric
//! positive semi-definite, and principal moments that satisfy the triangle inequality
//! (each at most the sum of the other two), both with a small relative tolerance.

use nalgebra::{Matrix3, SymmetricEigen};

/// Relative tolerance of both checks, as a fraction of the largest principal moment:
/// CAD exporters round inertias to a few digits, which must not fail the check.
pub(crate) const RELATIVE_TOLERANCE: f64 = 1e-6;

/// Why an inertia is not physical.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum InertiaProblem {
    /// A principal moment is negative (moments in ascending order).
    Indefinite { moments: [f64; 3] },
    /// `a + b < c` for the principal moments (ascending).
    Triangle { moments: [f64; 3] },
}

/// Checks the inertia with entries (ixx, ixy, ixz, iyy, iyz, izz) (kg·m², finite).
pub(crate) fn check(
    ixx: f64,
    ixy: f64,
    ixz: f64,
    iyy: f64,
    iyz: f64,
    izz: f64,
) -> Option<InertiaProblem> {
    let m = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let moments = principal_moments(m)?;
    let scale = moments.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
    let tol = RELATIVE_TOLERANCE * scale;
    if moments[0] < -tol {
        return Some(InertiaProblem::Indefinite { moments });
    }
    if moments[0] + moments[1] < moments[2] - tol {
        return Some(InertiaProblem::Triangle { moments });
    }
    None
}

/// The nearest positive semi-definite matrix (Frobenius norm) to the symmetric `m`: its
/// negative eigenvalues set to zero. `m` itself when the decomposition fails.
pub(crate) fn clip_to_semidefinite(m: Matrix3<f64>) -> Matrix3<f64> {
    let Some(eig) = SymmetricEigen::try_new(m, f64::EPSILON, 10_000) else {
        return m;
    };
    let d = Matrix3::from_diagonal(&eig.eigenvalues.map(|x| x.max(0.0)));
    let out = eig.eigenvectors * d * eig.eigenvectors.transpose();
    (out + out.transpose()) * 0.5
}

/// Principal moments of a symmetric inertia, ascending (zeros if the iteration fails).
pub(crate) fn moments(m: &Matrix3<f64>) -> [f64; 3] {
    principal_moments(*m).unwrap_or([0.0; 3])
}

/// Eigenvalues in ascending order; `None` if the iteration does not converge (it does for
/// every finite symmetric matrix in practice).
fn principal_moments(m: Matrix3<f64>) -> Option<[f64; 3]> {
    let eig = SymmetricEigen::try_new(m, f64::EPSILON, 10_000)?;
    let mut v = [eig.eigenvalues[0], eig.eigenvalues[1], eig.eigenvalues[2]];
    v.sort_by(f64::total_cmp);
    Some(v)
}

/// Formats moments compactly for messages.
pub(crate) fn format_moments(m: &[f64; 3]) -> String {
    format!("{}, {}, {}", short(m[0]), short(m[1]), short(m[2]))
}

/// A number with 6 significant digits, trailing zeros removed.
pub(crate) fn short(x: f64) -> String {
    if x == 0.0 {
        return "0".into();
    }
    let s = format!("{:.*e}", 5, x);
    // back to plain notation when reasonable
    let v: f64 = s.parse().unwrap_or(x);
    if (1e-4..1e6).contains(&v.abs()) {
        let t = format!("{v:.10}");
        let t = t.trim_end_matches('0').trim_end_matches('.');
        t.to_string()
    } else {
        // 1e-6, not 1.00000e-6: the digits that carry information only.
        match s.split_once('e') {
            Some((m, e)) if m.contains('.') => {
                format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            _ => s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_physical_inertias() {
        assert_eq!(check(1.0, 0.0, 0.0, 1.0, 0.0, 1.0), None);
        assert_eq!(check(0.0, 0.0, 0.0, 0.0, 0.0, 0.0), None);
        // thin rod: 0 + I = I, on the boundary
        assert_eq!(check(0.0, 0.0, 0.0, 1.0, 0.0, 1.0), None);
        // rounded CAD values just past the boundary
        assert_eq!(check(1.0, 0.0, 0.0, 1.0, 0.0, 2.000_000_1), None);
    }

    #[test]
    fn rejects_indefinite_and_triangle() {
        assert!(matches!(
            check(1.0, 2.0, 0.0, 1.0, 0.0, 1.0),
            Some(InertiaProblem::Indefinite { .. })
        ));
        assert!(matches!(
            check(0.1, 0.0, 0.0, 0.1, 0.0, 0.5),
            Some(InertiaProblem::Triangle { .. })
        ));
    }

    #[test]
    fn clipping_keeps_a_semidefinite_inertia_and_removes_negative_moments() {
        let ok = Matrix3::new(2.0, 0.1, 0.0, 0.1, 1.0, 0.0, 0.0, 0.0, 1.5);
        assert!((clip_to_semidefinite(ok) - ok).norm() < 1e-14);
        let bad = Matrix3::new(1.0, 2.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        let c = clip_to_semidefinite(bad);
        let m = principal_moments(c).unwrap();
        // eigenvalues of `bad` are −1, 1, 3: the −1 becomes 0, the others stay
        assert!(m[0].abs() < 1e-14 && (m[1] - 1.0).abs() < 1e-14 && (m[2] - 3.0).abs() < 1e-14);
    }

    #[test]
    fn short_numbers() {
        assert_eq!(short(0.5), "0.5");
        assert_eq!(short(-1.0), "-1");
        assert_eq!(short(1.0 / 3.0), "0.333333");
        assert_eq!(short(1e-9), "1e-9");
        assert_eq!(short(-2.5e-7), "-2.5e-7");
        assert_eq!(short(3.999_99e-7), "3.99999e-7");
        assert_eq!(short(1.234_567e9), "1.23457e9");
    }
}
