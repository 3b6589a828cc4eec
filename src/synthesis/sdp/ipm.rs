//! Primal-dual path following for min cᵀx s.t. F_j(x) ⪯ 0 (S_j = −F_j(x) ≻ 0, dual X_j ≻ 0):
//! HKM direction, Mehrotra predictor-corrector, infeasible start, separate primal and dual
//! steps to a fraction of the boundary. The residuals and the gap are Clarabel's (2-norms,
//! same normalizations), so one tolerance means the same in both solvers.

use nalgebra::DMatrix;

use super::{dense, Schur};
use crate::synthesis::theorem1::stall_reached;
use crate::synthesis::SolveStatus;

/// Options of [`solve`].
#[derive(Debug, Clone, Copy)]
pub struct IpmOptions {
    /// Gap (absolute or relative) and feasibility tolerance.
    pub tol: f64,
    pub max_iter: u32,
    /// Stop with AlmostSolved when γ stalls ([`stall_reached`]); `creep` its second test.
    pub stall: bool,
    pub creep: bool,
}

/// Clarabel's reduced tolerances: what an AlmostSolved iterate meets.
const REDUCED_GAP: f64 = 5e-5;
const REDUCED_FEAS: f64 = 1e-4;
/// Fraction of the step to the boundary of the cone.
const STEP_FRACTION: f64 = 0.95;

/// The result of [`solve`]; `x` is the last iterate (meaningful with a candidate status).
#[derive(Debug, Clone)]
pub struct IpmSolution {
    pub status: SolveStatus,
    pub x: Vec<f64>,
    pub iterations: u32,
    pub cost_primal: f64,
    pub gap_rel: f64,
    pub res_primal: f64,
    pub res_dual: f64,
}

/// Convergence measures of an iterate.
#[derive(Debug, Clone, Copy)]
struct Measures {
    cost: f64,
    gap_abs: f64,
    gap_rel: f64,
    res_p: f64,
    res_d: f64,
}

impl Measures {
    fn within(&self, gap: f64, feas: f64) -> bool {
        (self.gap_abs < gap || self.gap_rel < gap) && self.res_p < feas && self.res_d < feas
    }
}

fn fro(a: &DMatrix<f64>) -> f64 {
    a.norm()
}

fn dot(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    a.dot(b)
}

fn sym(a: DMatrix<f64>) -> DMatrix<f64> {
    (&a + a.transpose()) * 0.5
}

/// The largest α with A + αD ⪰ 0 (A ≻ 0), or ∞; None if A does not factor.
fn max_step(a: &DMatrix<f64>, d: &DMatrix<f64>) -> Option<f64> {
    let l = a.clone().cholesky()?.l();
    let y = l.solve_lower_triangular(d)?;
    let w = l.solve_lower_triangular(&y.transpose())?;
    let lmin = sym(w).symmetric_eigenvalues().min();
    if !lmin.is_finite() {
        return None;
    }
    Some(if lmin >= 0.0 {
        f64::INFINITY
    } else {
        -1.0 / lmin
    })
}

/// Solves the program. Never panics on bad data: non-finite data gives BadData; a point
/// where no tolerance is met gives a non-candidate status (the caller falls back).
pub fn solve(schur: &Schur, c: &[f64], opts: &IpmOptions) -> IpmSolution {
    let m = schur.nvars;
    // Held at 0: their rows and columns of M become the identity's, their steps 0.
    let fixed = schur.dependent_variables();
    let blocks = &schur.blocks;
    let fail = |status| IpmSolution {
        status,
        x: vec![0.0; m],
        iterations: 0,
        cost_primal: f64::NAN,
        gap_rel: f64::NAN,
        res_primal: f64::NAN,
        res_dual: f64::NAN,
    };
    let finite = c.len() == m
        && c.iter().all(|v| v.is_finite())
        && blocks.iter().all(|b| {
            b.constant.iter().all(|v| v.is_finite())
                && b.coef.iter().all(|e| e.3.is_finite())
                && b.w.iter().all(|v| v.is_finite())
        });
    if !finite || m == 0 {
        return fail(SolveStatus::BadData);
    }
    // Norms of the data, as Clarabel normalizes its residuals.
    let norm_b = blocks
        .iter()
        .map(|b| b.constant.norm_squared())
        .sum::<f64>()
        .sqrt();
    let norm_c = c.iter().map(|v| v * v).sum::<f64>().sqrt();
    let ntot: usize = blocks.iter().map(|b| b.n).sum();

    // Infeasible start: x = 0, X = ξI, S = ηI, scaled to the data (after SDPT3's choice).
    let mut fnorm = vec![0.0f64; m];
    let mut x = vec![0.0; m];
    let mut xs: Vec<DMatrix<f64>> = Vec::with_capacity(blocks.len());
    let mut ss: Vec<DMatrix<f64>> = Vec::with_capacity(blocks.len());
    for b in blocks {
        fnorm.iter_mut().for_each(|v| *v = 0.0);
        for &(k, r, cc, v) in &b.coef {
            fnorm[k] += if r == cc { v * v } else { 2.0 * v * v };
        }
        let nf = b.n as f64;
        let mut xi = nf.sqrt().max(10.0);
        let mut eta = nf.sqrt().max(10.0).max(fro(&b.constant));
        for k in 0..m {
            if fnorm[k] > 0.0 {
                let f = fnorm[k].sqrt();
                xi = xi.max(nf * (1.0 + c[k].abs()) / (1.0 + f));
                eta = eta.max(f);
            }
        }
        xs.push(DMatrix::identity(b.n, b.n) * xi);
        ss.push(DMatrix::identity(b.n, b.n) * eta);
    }

    let verbose = std::env::var("HINFGEN_VERBOSE").is_ok();
    if verbose && !fixed.is_empty() {
        eprintln!("ipm: {} dependent variables held at 0", fixed.len());
    }
    let mut mmat = vec![0.0; m * m];
    let mut costs = Vec::new();
    let mut last: Option<Measures> = None;
    let mut prev_x = x.clone();
    let mut status = SolveStatus::MaxIterations;
    let mut iterations = 0;
    for it in 0..=opts.max_iter {
        // Residuals: R_p = S + F(x), r_d = c + Σ A*(X).
        let rp: Vec<DMatrix<f64>> = blocks
            .iter()
            .zip(&ss)
            .map(|(b, s)| s + b.evaluate(&x))
            .collect();
        let mut rd = c.to_vec();
        for (b, xj) in blocks.iter().zip(&xs) {
            b.add_adjoint(xj, &mut rd);
        }
        let cost_p: f64 = c.iter().zip(&x).map(|(a, b)| a * b).sum();
        let cost_d: f64 = blocks
            .iter()
            .zip(&xs)
            .map(|(b, xj)| dot(&b.constant, xj))
            .sum();
        let mu = xs.iter().zip(&ss).map(|(a, b)| dot(a, b)).sum::<f64>() / ntot as f64;
        let norm_x = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let norm_s = ss.iter().map(|s| s.norm_squared()).sum::<f64>().sqrt();
        let norm_z = xs.iter().map(|s| s.norm_squared()).sum::<f64>().sqrt();
        let norm_rp = rp.iter().map(|r| r.norm_squared()).sum::<f64>().sqrt();
        let norm_rd = rd.iter().map(|v| v * v).sum::<f64>().sqrt();
        let gap_abs = (cost_p - cost_d).abs();
        let meas = Measures {
            cost: cost_p,
            gap_abs,
            gap_rel: gap_abs / cost_p.abs().min(cost_d.abs()).max(1.0),
            res_p: norm_rp / (norm_b + norm_x + norm_s).max(1.0),
            res_d: norm_rd / (norm_c + norm_x + norm_z).max(1.0),
        };
        if ![meas.cost, meas.gap_abs, meas.res_p, meas.res_d, mu]
            .iter()
            .all(|v| v.is_finite())
        {
            status = SolveStatus::NumericalError;
            break;
        }
        if verbose {
            eprintln!(
                "ipm {it:>3} cost {:+.8e} gap {:.1e} rel {:.1e} res_p {:.1e} res_d {:.1e} μ {:.1e}",
                meas.cost, meas.gap_abs, meas.gap_rel, meas.res_p, meas.res_d, mu
            );
        }
        // Going backwards (a direction spoilt by rounding near the end: the residuals jump
        // by orders of magnitude): stop at the previous iterate, like Clarabel's
        // InsufficientProgress, which may still meet the reduced tolerances.
        if let Some(prev) = last {
            let worse = |now: f64, before: f64| now > 100.0 * before.max(opts.tol);
            if worse(meas.res_p, prev.res_p) || worse(meas.res_d, prev.res_d) {
                x = prev_x;
                status = SolveStatus::InsufficientProgress;
                break;
            }
        }
        last = Some(meas);
        prev_x.clone_from(&x);
        iterations = it;
        if meas.within(opts.tol, opts.tol) {
            status = SolveStatus::Solved;
            break;
        }
        costs.push(cost_p);
        if opts.stall && stall_reached(&costs, meas.gap_rel, meas.res_p, meas.res_d, opts.creep) {
            status = SolveStatus::AlmostSolved;
            break;
        }
        if it == opts.max_iter {
            break;
        }
        // Z = S⁻¹ and the Schur complement at (X, Z).
        let Some(zs) = ss
            .iter()
            .map(|s| s.clone().cholesky().map(|c| c.inverse()))
            .collect::<Option<Vec<_>>>()
        else {
            status = SolveStatus::NumericalError;
            break;
        };
        schur.form_into(&xs, &zs, &mut mmat);
        for &k in &fixed {
            for l in 0..m {
                mmat[k * m + l] = 0.0;
                mmat[l * m + k] = 0.0;
            }
            mmat[k * m + k] = 1.0;
        }
        let saved = mmat.clone();
        let mut ok = dense::factor_exact(&mut mmat, m);
        if !ok {
            // Rounding made a pivot of a nearly singular M negative: floor it.
            mmat.copy_from_slice(&saved);
            ok = dense::factor(&mut mmat, m);
        }
        if !ok {
            if verbose {
                eprintln!("ipm: M does not factor");
            }
            status = SolveStatus::NumericalError;
            break;
        }
        // One Newton direction for the target T (ΔX = sym(T − X ΔS Z)).
        let direction = |t: &[DMatrix<f64>]| {
            let mut rhs: Vec<f64> = rd.iter().map(|v| -v).collect();
            let mut acc = vec![0.0; m];
            for (j, b) in blocks.iter().enumerate() {
                let y = &t[j] + &xs[j] * &rp[j] * &zs[j];
                b.add_adjoint(&y, &mut acc);
            }
            for (r, a) in rhs.iter_mut().zip(&acc) {
                *r -= a;
            }
            for &k in &fixed {
                rhs[k] = 0.0;
            }
            dense::solve(&mmat, m, &mut rhs);
            let dx = rhs;
            let ds: Vec<DMatrix<f64>> = blocks
                .iter()
                .zip(&rp)
                .map(|(b, r)| {
                    let mut d = -r;
                    b.add_linear(&dx.iter().map(|v| -v).collect::<Vec<_>>(), &mut d);
                    d
                })
                .collect();
            let dxm: Vec<DMatrix<f64>> = (0..blocks.len())
                .map(|j| sym(&t[j] - &xs[j] * &ds[j] * &zs[j]))
                .collect();
            (dx, ds, dxm)
        };
        let steps = |ds: &[DMatrix<f64>], dxm: &[DMatrix<f64>]| -> Option<(f64, f64)> {
            let mut ap = f64::INFINITY;
            let mut ad = f64::INFINITY;
            for j in 0..blocks.len() {
                ap = ap.min(max_step(&ss[j], &ds[j])?);
                ad = ad.min(max_step(&xs[j], &dxm[j])?);
            }
            Some((ap, ad))
        };
        // Predictor: the affine direction (target −X).
        let t_aff: Vec<DMatrix<f64>> = xs.iter().map(|xj| -xj).collect();
        let (_, ds_a, dx_a) = direction(&t_aff);
        let Some((ap, ad)) = steps(&ds_a, &dx_a) else {
            status = SolveStatus::NumericalError;
            break;
        };
        let (ap, ad) = (ap.min(1.0), ad.min(1.0));
        let mu_aff = (0..blocks.len())
            .map(|j| dot(&(&xs[j] + &dx_a[j] * ad), &(&ss[j] + &ds_a[j] * ap)))
            .sum::<f64>()
            / ntot as f64;
        let sigma = (mu_aff / mu).clamp(0.0, 1.0).powi(3);
        // Corrector: centring σμ Z and Mehrotra's second-order term −ΔX_a ΔS_a Z.
        let t_cor: Vec<DMatrix<f64>> = (0..blocks.len())
            .map(|j| &zs[j] * (sigma * mu) - &xs[j] - &dx_a[j] * &ds_a[j] * &zs[j])
            .collect();
        let (dx, ds, dxm) = direction(&t_cor);
        let Some((ap, ad)) = steps(&ds, &dxm) else {
            status = SolveStatus::NumericalError;
            break;
        };
        let (ap, ad) = ((STEP_FRACTION * ap).min(1.0), (STEP_FRACTION * ad).min(1.0));
        if !(ap.is_finite() && ad.is_finite()) || (ap < 1e-10 && ad < 1e-10) {
            status = SolveStatus::InsufficientProgress;
            break;
        }
        if verbose {
            let nx = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            let nxx = xs.iter().map(|v| v.norm()).fold(0.0, f64::max);
            eprintln!("    σ {sigma:.2e} α_p {ap:.3} α_d {ad:.3} ‖x‖ {nx:.2e} ‖X‖ {nxx:.2e}");
        }
        for (xk, d) in x.iter_mut().zip(&dx) {
            *xk += ap * d;
        }
        for j in 0..blocks.len() {
            ss[j] += &ds[j] * ap;
            xs[j] += &dxm[j] * ad;
        }
        iterations = it + 1;
    }
    // Out of iterations or in numerical trouble: the last iterate may still meet the
    // reduced tolerances, like Clarabel's AlmostSolved.
    let meas = last.unwrap_or(Measures {
        cost: f64::NAN,
        gap_abs: f64::NAN,
        gap_rel: f64::NAN,
        res_p: f64::NAN,
        res_d: f64::NAN,
    });
    if !status.has_candidate() && last.is_some() && meas.within(REDUCED_GAP, REDUCED_FEAS) {
        status = SolveStatus::AlmostSolved;
    }
    IpmSolution {
        status,
        x,
        iterations,
        cost_primal: meas.cost,
        gap_rel: meas.gap_rel,
        res_primal: meas.res_p,
        res_dual: meas.res_d,
    }
}
