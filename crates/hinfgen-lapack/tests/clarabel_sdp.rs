//! Clarabel solving SDPs with known answers through this crate's BLAS/LAPACK
//! symbols (the only ones linked: clarabel is built with `sdp`, `blas-src`,
//! `lapack-src` and no backend). Every PSD cone here is at least 4x4, since
//! Clarabel handles 1x1 to 3x3 blocks without calling LAPACK.

// Index loops mirror the math of these small dense references.
#![allow(clippy::needless_range_loop)]

use hinfgen_lapack as _;

use clarabel::solver::SolverStatus;

mod common;
use common::sdp::*;

const TOL: f64 = 1e-7;

/// Whether `m + tol·I` is positive definite, by a plain Cholesky.
fn is_psd(m: &Sym, tol: f64) -> bool {
    let n = m.len();
    let mut l = zeros(n);
    for j in 0..n {
        let mut d = m[j][j] + tol - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if d <= 0.0 {
            return false;
        }
        d = d.sqrt();
        l[j][j] = d;
        for i in j + 1..n {
            l[i][j] = (m[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / d;
        }
    }
    true
}

fn minus_eye_plus(m: &Sym, s: f64) -> Sym {
    let mut r = scaled(m, s);
    for (i, row) in r.iter_mut().enumerate() {
        row[i] -= 1.0;
    }
    r
}

/// A dense, non-normal Hurwitz matrix: stable upper-triangular part plus a
/// similarity-like coupling (eigenvalues are the diagonal: -1..-n/2).
fn hurwitz(n: usize) -> Sym {
    let mut a = zeros(n);
    for i in 0..n {
        a[i][i] = -1.0 - 0.5 * i as f64;
        for j in i + 1..n {
            a[i][j] = ((i * 7 + j * 3) % 5) as f64 * 0.4 - 0.8;
        }
    }
    a
}

#[test]
fn lyapunov_lmi_is_feasible_and_certificate_checks() {
    let n = 6;
    let a = hurwitz(n);
    let solver = lyapunov_problem(&a, true).solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    let p = unpack_sym(n, &solver.solution.x);
    // P ⪰ I and -(AᵀP + PA) ⪰ I, to 1e-7.
    assert!(is_psd(&minus_eye_plus(&p, 1.0), TOL), "P - I not PSD");
    assert!(
        is_psd(&minus_eye_plus(&lyap(&a, &p), -1.0), TOL),
        "-(AᵀP+PA) - I not PSD"
    );
    // The objective is tr P, at least n because P ⪰ I.
    let trace: f64 = (0..n).map(|i| p[i][i]).sum();
    assert!((solver.info.cost_primal - trace).abs() < TOL && trace >= n as f64 - TOL);
}

#[test]
fn lyapunov_lmi_with_diagonal_a_has_known_optimum() {
    // A = -diag(a): -(AᵀP + PA)_ij = (a_i + a_j) P_ij, and the optimum is
    // P = diag(max(1, 1/(2 a_i))), tr P = Σ max(1, 1/(2 a_i)).
    let d = [0.1, 0.25, 0.5, 1.0, 2.0];
    let n = d.len();
    let mut a = zeros(n);
    for i in 0..n {
        a[i][i] = -d[i];
    }
    let solver = lyapunov_problem(&a, true).solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    let want: f64 = d.iter().map(|&x| f64::max(1.0, 1.0 / (2.0 * x))).sum();
    assert!(
        (solver.info.cost_primal - want).abs() < TOL,
        "{} vs {want}",
        solver.info.cost_primal
    );
    let p = unpack_sym(n, &solver.solution.x);
    for i in 0..n {
        for j in 0..n {
            let w = if i == j {
                f64::max(1.0, 1.0 / (2.0 * d[i]))
            } else {
                0.0
            };
            assert!((p[i][j] - w).abs() < 1e-6, "P[{i}][{j}] = {}", p[i][j]);
        }
    }
}

#[test]
fn lyapunov_lmi_with_wrong_sign_is_infeasible() {
    // P ⪰ I with AᵀP + PA ⪰ I has no solution for a Hurwitz A.
    let a = hurwitz(5);
    let solver = lyapunov_problem(&a, false).solve();
    let status = solver.solution.status;
    assert!(
        matches!(
            status,
            SolverStatus::PrimalInfeasible | SolverStatus::DualInfeasible
        ),
        "status {status:?}"
    );
}

/// Variables of `X` (n x n symmetric) in Clarabel's scaled svec order: the
/// cone constraint is then just `s = x`.
fn psd_variable_problem(n: usize) -> (Problem, Vec<(usize, usize)>) {
    let basis = sym_basis(n);
    let mut prob = Problem::new(basis.len());
    // x = svec(X) ∈ PSD, via F0 = 0, F_k = U_ij scaled so svec(F_k) = e_k.
    let terms: Vec<(usize, Sym)> = basis
        .iter()
        .enumerate()
        .map(|(k, &(i, j))| {
            (
                k,
                scaled(
                    &unit_sym(n, i, j),
                    if i == j {
                        1.0
                    } else {
                        std::f64::consts::FRAC_1_SQRT_2
                    },
                ),
            )
        })
        .collect();
    prob.lmi(&zeros(n), &terms);
    (prob, basis)
}

#[test]
fn lovasz_theta_of_the_five_cycle_is_sqrt5() {
    // θ(C5) = max ⟨J, X⟩ s.t. tr X = 1, X_ij = 0 on edges, X ⪰ 0.
    let n = 5;
    let (mut prob, basis) = psd_variable_problem(n);
    let sqrt2 = std::f64::consts::SQRT_2;
    let mut trace = vec![0.0; prob.nvar];
    for (k, &(i, j)) in basis.iter().enumerate() {
        // ⟨J, X⟩ = Σ X_ii + 2 Σ_{i<j} X_ij, and x_ij = √2 X_ij.
        prob.c[k] = if i == j { -1.0 } else { -sqrt2 };
        if i == j {
            trace[k] = 1.0;
        }
    }
    prob.equality(trace, 1.0);
    for i in 0..n {
        let (p, q) = (i.min((i + 1) % n), i.max((i + 1) % n));
        let mut e = vec![0.0; prob.nvar];
        e[svec_index(p, q)] = 1.0;
        prob.equality(e, 0.0);
    }
    let solver = prob.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    let theta = -solver.info.cost_primal;
    assert!((theta - 5f64.sqrt()).abs() < TOL, "θ = {theta}");
}

#[test]
fn max_cut_relaxation_of_the_five_cycle() {
    // max Σ_edges (1 - X_ij)/2 s.t. diag X = 1, X ⪰ 0; for C5 the optimum
    // puts X_ij = cos(4π/5) on every edge: 5(1 - cos(4π/5))/2.
    let n = 5;
    let (mut prob, basis) = psd_variable_problem(n);
    let sqrt2 = std::f64::consts::SQRT_2;
    for i in 0..n {
        let (p, q) = (i.min((i + 1) % n), i.max((i + 1) % n));
        // minimize Σ X_pq / 2 = Σ x_pq / (2√2); the constant 5/2 is added back.
        prob.c[svec_index(p, q)] = 1.0 / (2.0 * sqrt2);
    }
    for (k, &(i, j)) in basis.iter().enumerate() {
        if i == j {
            let mut e = vec![0.0; prob.nvar];
            e[k] = 1.0;
            prob.equality(e, 1.0);
        }
    }
    let solver = prob.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    let cut = 2.5 - solver.info.cost_primal;
    let want = 2.5 * (1.0 - (4.0 * std::f64::consts::PI / 5.0).cos());
    assert!((cut - want).abs() < TOL, "cut {cut} vs {want}");
}

#[test]
fn min_trace_inner_product_is_the_smallest_eigenvalue() {
    // C = H diag(λ) H with the Householder reflection H = I - 2vvᵀ/vᵀv, so
    // λ_min(C) = min λ exactly; min ⟨C, X⟩ s.t. tr X = 1, X ⪰ 0 = λ_min.
    let lambda = [3.0, -1.25, 0.5, 2.0, -0.75, 4.0, 1.0, 0.0];
    let n = lambda.len();
    let v: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64 * 0.9).sin()).collect();
    let vv: f64 = v.iter().map(|x| x * x).sum();
    let h: Sym = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| f64::from(u8::from(i == j)) - 2.0 * v[i] * v[j] / vv)
                .collect()
        })
        .collect();
    let mut dl = zeros(n);
    for i in 0..n {
        dl[i][i] = lambda[i];
    }
    let c = matmul(&matmul(&h, &dl), &h);
    let (mut prob, basis) = psd_variable_problem(n);
    let sqrt2 = std::f64::consts::SQRT_2;
    let mut trace = vec![0.0; prob.nvar];
    for (k, &(i, j)) in basis.iter().enumerate() {
        prob.c[k] = if i == j { c[i][i] } else { sqrt2 * c[i][j] };
        if i == j {
            trace[k] = 1.0;
        }
    }
    prob.equality(trace, 1.0);
    let solver = prob.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    assert!(
        (solver.info.cost_primal - (-1.25)).abs() < TOL,
        "{}",
        solver.info.cost_primal
    );
}

#[test]
fn psd_cone_with_negative_trace_is_primal_infeasible() {
    let n = 4;
    let (mut prob, basis) = psd_variable_problem(n);
    let trace: Vec<f64> = basis
        .iter()
        .map(|&(i, j)| f64::from(u8::from(i == j)))
        .collect();
    prob.equality(trace, -1.0);
    let solver = prob.solve();
    assert_eq!(solver.solution.status, SolverStatus::PrimalInfeasible);
}

#[test]
fn dense_eigenvalue_lmi_solves() {
    // The benchmark's problem family at a small size: min t s.t.
    // tI ⪰ A0 + Σ x_k A_k. At the optimum, t equals λ_max(A(x)).
    let prob = max_eig_problem(12, 4, 7);
    let solver = prob.solve();
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    let t = solver.solution.x[4];
    assert!((solver.info.cost_primal - t).abs() < TOL);
}
