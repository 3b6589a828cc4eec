//! The posture directions of the slowest closed-loop modes, which the region of attraction
//! probes beside the coordinates z weighs: a fall that builds up slowly shows along them
//! first, whatever z weighs.
//!
//! The modes are those of the state-feedback loop A_r + B K_r on the active state r: the
//! observer's error modes decay on their own (separation), and a posture offset from rest
//! is what the experiment applies. A mode's eigenvector v (in r) gives the posture
//! direction δq = N_q v (N_q: the position rows of the tangent basis N, so δq is tangent
//! to the constraint manifold at q₀); for a complex pair, the real direction of the phase
//! that makes it longest. It is scaled so that its largest entry is +1: the experiment's
//! offset is then that coordinate's offset, in its unit.

use std::collections::BTreeMap;

use nalgebra::{Complex, DMatrix, DVector};

use crate::analysis::eig::eigenvalues;
use crate::analysis::linalg::{solve_c, to_complex};
use crate::artifact::checked::dm;
use crate::artifact::simulation::RoaMode;
use crate::artifact::StoredDesign;

/// How many modes the default set probes (a complex pair counts once).
pub const SLOW_MODES: usize = 2;

/// Two directions this close (|cos| of their angle) are the same one: a repeated
/// eigenvalue's second vector, found again by inverse iteration.
const SAME_DIRECTION: f64 = 0.999;

/// One slow mode: its eigenvalue (Im ≥ 0) and its posture direction (n_v, largest entry +1).
#[derive(Debug, Clone, PartialEq)]
pub struct SlowMode {
    /// `slow_mode_1`, `slow_mode_2`, … (slowest first).
    pub name: String,
    pub eigenvalue: Complex<f64>,
    pub dq: DVector<f64>,
    /// The velocity index of the entry that is +1.
    pub largest: usize,
}

impl SlowMode {
    /// The mode as the region-of-attraction entry records it.
    pub fn record(&self, names: &[String]) -> RoaMode {
        let direction: BTreeMap<String, f64> = self
            .dq
            .iter()
            .enumerate()
            .filter(|(_, x)| x.abs() >= 1e-9)
            .map(|(i, x)| (names[i].clone(), *x))
            .collect();
        RoaMode {
            eigenvalue: [self.eigenvalue.re, self.eigenvalue.im],
            direction,
            largest: names[self.largest].clone(),
        }
    }
}

/// The `count` slowest modes of A_r + B K_r with a posture direction, slowest (largest
/// Re λ) first; fewer when the loop has fewer or an eigenvector is not found to 1e-6.
pub fn slow_modes(design: &StoredDesign, nv: usize, count: usize) -> Vec<SlowMode> {
    let (m, g) = (&design.model, &design.gains);
    let nr = m.A_r.len();
    let nu = m.B.first().map_or(0, Vec::len);
    let (Ok(a_r), Ok(b), Ok(k_r), Ok(n)) = (
        dm("model.A_r", &m.A_r, nr, nr),
        dm("model.B", &m.B, nr, nu),
        dm("gains.K_r", &g.K_r, nu, nr),
        dm("model.N", &m.N, 2 * nv, nr),
    ) else {
        return Vec::new();
    };
    if nr == 0 {
        return Vec::new();
    }
    let a = a_r + b * k_r;
    let n_pos = n.rows(0, nv).into_owned();
    let Ok(mut lambdas) = eigenvalues(&a) else {
        return Vec::new();
    };
    lambdas.retain(|l| l.im >= 0.0);
    lambdas.sort_by(|x, y| y.re.total_cmp(&x.re).then(x.im.total_cmp(&y.im)));
    let mut out: Vec<SlowMode> = Vec::new();
    for lambda in lambdas {
        if out.len() == count {
            break;
        }
        let Some(v) = eigenvector(&a, lambda) else {
            continue;
        };
        let Some((dq, largest)) = posture_direction(&(to_complex(&n_pos) * v)) else {
            continue;
        };
        let repeated = out.iter().any(|m| {
            let c = m.dq.dot(&dq) / (m.dq.norm() * dq.norm());
            c.abs() > SAME_DIRECTION
        });
        if repeated {
            continue;
        }
        out.push(SlowMode {
            name: format!("slow_mode_{}", out.len() + 1),
            eigenvalue: lambda,
            dq,
            largest,
        });
    }
    out
}

/// An eigenvector of `a` for the eigenvalue `lambda`, by inverse iteration from a fixed
/// start (deterministic), checked: ‖A v − λ v‖ ≤ 1e-6 ‖A‖₁ ‖v‖.
fn eigenvector(a: &DMatrix<f64>, lambda: Complex<f64>) -> Option<DVector<Complex<f64>>> {
    let n = a.nrows();
    let scale = crate::analysis::linalg::norm1(a).max(1e-300);
    // A shift off λ by round-off keeps the LU regular; the iteration still converges in
    // a step or two, the gap to the next eigenvalue being far larger.
    let shift = lambda + Complex::new(1e-10 * scale, 1e-10 * scale);
    let m = to_complex(a) - DMatrix::<Complex<f64>>::identity(n, n) * shift;
    let mut v = DMatrix::from_fn(n, 1, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.0));
    for _ in 0..3 {
        v = solve_c(&m, &v, "inverse iteration").ok()?;
        let norm = v.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v /= Complex::new(norm, 0.0);
    }
    let v = v.column(0).into_owned();
    let residual = (to_complex(a) * &v - &v * lambda).norm();
    (residual <= 1e-6 * scale).then_some(v)
}

/// The real posture direction of a complex one: Re(e^{iθ} d) at the θ that makes it
/// longest, scaled to a largest entry of +1; `None` when it is zero.
fn posture_direction(d: &DVector<Complex<f64>>) -> Option<(DVector<f64>, usize)> {
    let re = d.map(|c| c.re);
    let im = d.map(|c| c.im);
    // ‖re cos θ − im sin θ‖² is largest at θ = ½ atan2(−2 re·im, re·re − im·im).
    let theta = 0.5 * (-2.0 * re.dot(&im)).atan2(re.dot(&re) - im.dot(&im));
    let x = re * theta.cos() - im * theta.sin();
    let (largest, peak) = x
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
    if !(peak.abs() > 0.0 && peak.is_finite()) {
        return None;
    }
    Some((&x / *peak, largest))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_complex_direction_is_taken_at_its_longest_phase() {
        // d = e^{iφ} (2, −1): any phase gives back (1, −0.5).
        let phase = Complex::from_polar(1.0, 0.7);
        let d = DVector::from_vec(vec![phase * 2.0, phase * -1.0]);
        let (x, largest) = posture_direction(&d).unwrap();
        assert_eq!(largest, 0);
        assert!(
            (x[0] - 1.0).abs() < 1e-12 && (x[1] + 0.5).abs() < 1e-12,
            "{x}"
        );
        assert!(posture_direction(&DVector::from_vec(vec![Complex::new(0.0, 0.0)])).is_none());
    }

    #[test]
    fn inverse_iteration_finds_each_eigenvector() {
        // a damped oscillator (−1 ± 2i) beside a slow real mode (−0.5)
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -5.0, -2.0, 0.0, 0.3, 0.0, -0.5]);
        for lambda in [Complex::new(-1.0, 2.0), Complex::new(-0.5, 0.0)] {
            let v = eigenvector(&a, lambda).unwrap();
            let r = (to_complex(&a) * &v - &v * lambda).norm();
            assert!(r < 1e-9, "{lambda}: {r}");
        }
        // not an eigenvalue: refused
        assert!(eigenvector(&a, Complex::new(-3.0, 0.0)).is_none());
    }
}
