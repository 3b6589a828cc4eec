//! Matrix exponential by scaling and squaring with diagonal Padé approximants (Higham 2005).
//!
//! Written here rather than using nalgebra's `exp()` so that the routine returns a `Result`
//! (nalgebra's unwraps internally) and is independent of it; the tests compare the two.
//!
//! Algorithm: with ‖A‖₁ ≤ θ_m for m ∈ {3, 5, 7, 9} use the [m/m] Padé approximant directly;
//! otherwise scale A by 2^{−s} so that ‖A/2^s‖₁ ≤ θ₁₃ = 5.371920351148152, apply the [13/13]
//! approximant and square s times. The θ_m are Higham's bounds for a backward error ≤ 2⁻⁵³
//! (unit roundoff) in exact arithmetic. No balancing is done.

use nalgebra::DMatrix;

use super::error::{check_finite, check_square, AnalysisError, Result};
use super::linalg::{norm1, solve_r};

const THETA: [(usize, f64); 4] = [
    (3, 1.495585217958292e-2),
    (5, 2.53939833006323e-1),
    (7, 9.504178996162932e-1),
    (9, 2.097847961257068e0),
];
const THETA13: f64 = 5.371920351148152;

fn pade_coeffs(m: usize) -> &'static [f64] {
    match m {
        3 => &[120.0, 60.0, 12.0, 1.0],
        5 => &[30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0],
        7 => &[
            17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0,
        ],
        9 => &[
            17643225600.0,
            8821612800.0,
            2075673600.0,
            302702400.0,
            30270240.0,
            2162160.0,
            110880.0,
            3960.0,
            90.0,
            1.0,
        ],
        _ => &[
            64764752532480000.0,
            32382376266240000.0,
            7771770303897600.0,
            1187353796428800.0,
            129060195264000.0,
            10559470521600.0,
            670442572800.0,
            33522128640.0,
            1323241920.0,
            40840800.0,
            960960.0,
            16380.0,
            182.0,
            1.0,
        ],
    }
}

/// e^A for a real square matrix.
///
/// Accuracy: backward error ≲ 2⁻⁵³ in exact arithmetic (Higham 2005); in floating point the
/// relative forward error is typically a small multiple of ε·κ_exp(A). Tested against closed
/// forms (diagonal, nilpotent, rotation), against e^A e^{−A} = I, and against nalgebra's `exp`.
///
/// # Errors
/// [`AnalysisError::NotSquare`], [`AnalysisError::NonFinite`] on input, and
/// [`AnalysisError::NonFinite`] if the result overflows; [`AnalysisError::Singular`] if the Padé
/// denominator is singular (not expected for finite input).
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    check_square("matrix", a)?;
    check_finite("matrix", a)?;
    let n = a.nrows();
    if n == 0 {
        return Ok(DMatrix::zeros(0, 0));
    }
    let eye = DMatrix::<f64>::identity(n, n);
    let nrm = norm1(a);
    let a2 = a * a;
    for &(m, theta) in &THETA {
        if nrm <= theta {
            let b = pade_coeffs(m);
            // powers A^0, A^2, A^4, ...
            let mut pw = eye.clone();
            let mut u_inner = DMatrix::<f64>::zeros(n, n);
            let mut v = DMatrix::<f64>::zeros(n, n);
            for k in 0..=(m / 2) {
                v += &pw * b[2 * k];
                u_inner += &pw * b[2 * k + 1];
                pw = &pw * &a2;
            }
            let u = a * u_inner;
            return finish(&u, &v, 0);
        }
    }
    let s = if nrm > THETA13 {
        (nrm / THETA13).log2().ceil().max(0.0) as i32
    } else {
        0
    };
    let scale = 2f64.powi(-s);
    let a1 = a * scale;
    let b = pade_coeffs(13);
    let a2 = &a1 * &a1;
    let a4 = &a2 * &a2;
    let a6 = &a4 * &a2;
    let u_in = &a6 * (&a6 * b[13] + &a4 * b[11] + &a2 * b[9])
        + &a6 * b[7]
        + &a4 * b[5]
        + &a2 * b[3]
        + &eye * b[1];
    let u = &a1 * u_in;
    let v = &a6 * (&a6 * b[12] + &a4 * b[10] + &a2 * b[8])
        + &a6 * b[6]
        + &a4 * b[4]
        + &a2 * b[2]
        + &eye * b[0];
    finish(&u, &v, s)
}

fn finish(u: &DMatrix<f64>, v: &DMatrix<f64>, squarings: i32) -> Result<DMatrix<f64>> {
    let mut x = solve_r(&(v - u), &(v + u), "Padé denominator of expm")?;
    for _ in 0..squarings {
        x = &x * &x;
    }
    if x.iter().any(|z| !z.is_finite()) {
        return Err(AnalysisError::NonFinite {
            what: "matrix exponential (overflow)".into(),
        });
    }
    Ok(x)
}
