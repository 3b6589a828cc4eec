//! Constant unknown loads as static states (docs/method.md §3b).
//!
//! A load d (a generalized force with ḋ = 0, declared in `[loads]` / `[[load]]`) enters
//! ṙ like a static state: A_ρ gains the columns Nᵀ∂φ/∂d (the loads' response, taken as
//! D₁ is), C E gains zero columns (no sensor measures a force), and ρ = (ρ_R, d). The
//! synthesis sees a bigger ρ and nothing else. To name directions physically the
//! decomposition E = [N R] is extended to the loads:
//!
//! ```text
//! E_ext = [ N  R  0 ;  0  0  I_d ]      ((2n_v + n_d) × (n_r + n_ρ + n_d))
//! ```
//!
//! whose last n_d rows are named `load.<name>`. Without loads every function here returns
//! its input unchanged.

use nalgebra::{DMatrix, DVector};

use super::findings::{Direction, SensorFix};
use crate::analysis::LinearModel;

/// The static basis extended by the loads: [R 0; 0 u·I_d] ((2n_v + n_d) × (n_ρ + n_d)),
/// with u the load per unit of a load state (`[loads] unit`).
pub(crate) fn extend_static(r: &DMatrix<f64>, n_d: usize, unit: f64) -> DMatrix<f64> {
    if n_d == 0 {
        return r.clone();
    }
    let (rows, cols) = r.shape();
    let mut out = DMatrix::zeros(rows + n_d, cols + n_d);
    out.view_mut((0, 0), (rows, cols)).copy_from(r);
    out.view_mut((rows, cols), (n_d, n_d))
        .copy_from(&(DMatrix::identity(n_d, n_d) * unit));
    out
}

/// E_ext = [[N; 0] R_ext] for a (possibly extended) static basis with at least N's rows.
pub(crate) fn extended_e(n: &DMatrix<f64>, r_ext: &DMatrix<f64>) -> DMatrix<f64> {
    let (rows, n_r) = (r_ext.nrows(), n.ncols());
    let mut e = DMatrix::zeros(rows, n_r + r_ext.ncols());
    e.view_mut((0, 0), (n.nrows(), n_r)).copy_from(n);
    e.view_mut((0, n_r), (rows, r_ext.ncols())).copy_from(r_ext);
    e
}

/// [a b] (b may have no columns).
pub fn append_columns(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    if b.ncols() == 0 {
        return a.clone();
    }
    let mut out = DMatrix::zeros(a.nrows(), a.ncols() + b.ncols());
    out.view_mut((0, 0), a.shape()).copy_from(a);
    out.view_mut((0, a.ncols()), b.shape()).copy_from(b);
    out
}

/// The physical part (first `n_phys` entries) of an extended direction, with a part that
/// is only rounding next to its load part (below 1e-6 of the whole) set to zero.
pub(crate) fn physical_part(x: &DVector<f64>, n_phys: usize) -> DVector<f64> {
    let p = x.rows(0, n_phys.min(x.len())).into_owned();
    if p.amax() <= 1e-6 * x.amax() {
        DVector::zeros(p.len())
    } else {
        p
    }
}

/// The state names followed by `load.<name>` for each load.
pub(crate) fn extended_names(states: &[String], loads: &[String]) -> Vec<String> {
    states
        .iter()
        .cloned()
        .chain(loads.iter().map(|l| format!("load.{l}")))
        .collect()
}

/// Why a load combination is not estimated.
#[derive(Debug, Clone, PartialEq)]
pub enum Unestimated {
    /// It moves nothing: the constraints absorb it (e.g. the feet squeezing the ground).
    Absorbed,
    /// The equilibrium it shifts the robot to is invisible to the sensors.
    Invisible {
        /// The shift (physical state), named.
        shift: Direction,
        /// The single-coordinate sensors that would see it (each checked).
        fix: SensorFix,
    },
}

impl Unestimated {
    /// The warning that the combination `load` is not estimated, and why.
    pub(crate) fn warning(&self, load: &Direction) -> String {
        match self {
            Unestimated::Absorbed => format!(
                "the load combination {load} is not estimated: the constraints absorb it (it moves nothing, \
                 e.g. the feet squeezing the ground between them), so no sensor can see it and the \
                 controller need not cancel it"
            ),
            Unestimated::Invisible { shift, fix } => format!(
                "the load combination {load} is not estimated: the equilibrium it shifts the robot to \
                 ({shift}) is invisible to the sensors, so a constant load of this kind leaves a steady \
                 offset; {fix}"
            ),
        }
    }
}

/// Classifies a removed invisible equilibrium direction `x` of the extended physical
/// state ((2n_v + n_d) entries): `None` when it has no load part, else the load
/// combination named and why it is not estimated. `m` and `e` are the unreduced model and
/// E_ext, `c_physical` the sensors (n_y × 2n_v).
pub(crate) fn classify(
    m: &LinearModel,
    e: &DMatrix<f64>,
    names: &[String],
    x: &DVector<f64>,
    c_physical: &DMatrix<f64>,
) -> Option<(Direction, Unestimated)> {
    let n_phys = c_physical.ncols();
    if x.len() <= n_phys {
        return None;
    }
    let load = x.rows(n_phys, x.len() - n_phys).into_owned();
    // Parts below 1e-6 of the direction are the null space's rounding, not a load.
    if load.amax() <= 1e-6 * x.amax() {
        return None;
    }
    let load_dir = Direction::new(&load, &names[n_phys..]);
    let phys = x.rows(0, n_phys).into_owned();
    if phys.amax() <= 1e-6 * load.amax() {
        return Some((load_dir, Unestimated::Absorbed));
    }
    // A sensor on coordinate i fixes it if the loads the reduction removes then span less:
    // the rank of the load rows of the invisible family (the last n_d rows of ρ).
    let n_d = x.len() - n_phys;
    let removed = |ce: &DMatrix<f64>| {
        let mut mm = m.clone();
        mm.ce = ce.clone();
        super::reduce::reduce(&mm).map_or(0, |(_, r)| {
            let rows = r.family.rows(mm.n() - n_d, n_d).into_owned();
            crate::linalg::jacobi_svd(&rows).map_or(0, |svd| {
                let smax = svd.sigma.max();
                svd.sigma
                    .iter()
                    .filter(|&&s| s > 1e-6 * smax.max(1e-300))
                    .count()
            })
        })
    };
    let before = removed(&m.ce);
    let mut order: Vec<usize> = (0..n_phys).filter(|&i| phys[i].abs() > 1e-9).collect();
    order.sort_by(|&i, &j| phys[j].abs().total_cmp(&phys[i].abs()).then(i.cmp(&j)));
    let fixes: Vec<String> = order
        .into_iter()
        .filter(|&i| {
            let mut ce = m.ce.clone().insert_row(m.ce.nrows(), 0.0);
            let last = ce.nrows() - 1;
            ce.row_mut(last).copy_from(&e.row(i));
            removed(&ce) < before
        })
        .take(4)
        .map(|i| names[i].clone())
        .collect();
    let fix = if fixes.is_empty() {
        SensorFix::NoSingle {
            largest: names[phys.iamax()].clone(),
        }
    } else {
        SensorFix::AnyOf(fixes)
    };
    Some((
        load_dir,
        Unestimated::Invisible {
            shift: Direction::new(&phys, &names[..n_phys]),
            fix,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extension_is_the_identity_without_loads() {
        let r = DMatrix::from_fn(4, 2, |i, j| (i + 2 * j) as f64);
        assert_eq!(extend_static(&r, 0, 1.0), r);
        let n = DMatrix::from_fn(4, 1, |i, _| i as f64);
        let e = extended_e(&n, &r);
        assert_eq!(e.columns(0, 1), n.columns(0, 1));
        assert_eq!(e.columns(1, 2), r.columns(0, 2));
        let names = vec!["q.a".to_string()];
        assert_eq!(extended_names(&names, &[]), names);
    }

    #[test]
    fn loads_extend_with_an_identity_block() {
        let r = DMatrix::from_element(4, 1, 0.5);
        let x = extend_static(&r, 2, 1.0);
        assert_eq!(x.shape(), (6, 3));
        assert_eq!(x[(4, 1)], 1.0);
        assert_eq!(x[(5, 2)], 1.0);
        assert_eq!(x[(4, 2)], 0.0);
        assert_eq!(x.view((0, 1), (4, 2)).amax(), 0.0);
        let names = extended_names(&["q.a".into()], &["hip".into()]);
        assert_eq!(names[1], "load.hip");
    }
}
