//! A small builder of Clarabel problems from LMIs, shared by the Clarabel
//! integration tests and the benchmark.
//!
//! Clarabel solves `min ½xᵀPx + cᵀx` s.t. `Ax + s = b`, `s ∈ K`. An LMI
//! `F0 + Σ x_k F_k ⪰ 0` becomes `s = svec(F0 + Σ x_k F_k)` in the PSD
//! triangle cone, i.e. rows `-svec(F_k)` of `A` and `svec(F0)` of `b`, where
//! `svec` stacks the upper triangle column by column with off-diagonal
//! entries scaled by √2 (Clarabel's convention).
#![allow(dead_code)]
// Index loops mirror the math of these small dense references.
#![allow(clippy::needless_range_loop)]

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT,
    PSDTriangleConeT, SupportedConeT, ZeroConeT,
};

/// A dense symmetric matrix, row-major `n x n`.
pub type Sym = Vec<Vec<f64>>;

pub fn zeros(n: usize) -> Sym {
    vec![vec![0.0; n]; n]
}

pub fn eye(n: usize) -> Sym {
    let mut m = zeros(n);
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

/// Position of entry `(i, j)`, `i <= j`, in `svec`.
pub fn svec_index(i: usize, j: usize) -> usize {
    debug_assert!(i <= j);
    j * (j + 1) / 2 + i
}

/// Clarabel's scaled `svec` of a symmetric matrix.
pub fn svec(m: &Sym) -> Vec<f64> {
    let n = m.len();
    let mut v = vec![0.0; n * (n + 1) / 2];
    for j in 0..n {
        for i in 0..=j {
            let s = if i == j {
                1.0
            } else {
                std::f64::consts::SQRT_2
            };
            v[svec_index(i, j)] = s * m[i][j];
        }
    }
    v
}

/// The problem being assembled: dense rows of `A`, with their cones.
pub struct Problem {
    pub nvar: usize,
    pub c: Vec<f64>,
    rows: Vec<Vec<f64>>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl Problem {
    pub fn new(nvar: usize) -> Self {
        Problem {
            nvar,
            c: vec![0.0; nvar],
            rows: vec![],
            b: vec![],
            cones: vec![],
        }
    }

    /// `a·x = rhs`.
    pub fn equality(&mut self, a: Vec<f64>, rhs: f64) {
        assert_eq!(a.len(), self.nvar);
        self.rows.push(a);
        self.b.push(rhs);
        self.cones.push(ZeroConeT(1));
    }

    /// `a·x <= rhs`.
    pub fn inequality(&mut self, a: Vec<f64>, rhs: f64) {
        assert_eq!(a.len(), self.nvar);
        self.rows.push(a);
        self.b.push(rhs);
        self.cones.push(NonnegativeConeT(1));
    }

    /// `F0 + Σ_k x_k F_k ⪰ 0`; `terms` lists `(k, F_k)` (absent `k` are 0).
    pub fn lmi(&mut self, f0: &Sym, terms: &[(usize, Sym)]) {
        let n = f0.len();
        let d = n * (n + 1) / 2;
        let mut block = vec![vec![0.0; self.nvar]; d];
        for (k, fk) in terms {
            for (r, v) in svec(fk).into_iter().enumerate() {
                block[r][*k] -= v;
            }
        }
        self.rows.extend(block);
        self.b.extend(svec(f0));
        self.cones.push(PSDTriangleConeT(n));
    }

    fn a_matrix(&self) -> CscMatrix<f64> {
        let m = self.rows.len();
        let (mut colptr, mut rowval, mut nzval) = (vec![0], vec![], vec![]);
        for j in 0..self.nvar {
            for (i, row) in self.rows.iter().enumerate() {
                if row[j] != 0.0 {
                    rowval.push(i);
                    nzval.push(row[j]);
                }
            }
            colptr.push(rowval.len());
        }
        CscMatrix::new(m, self.nvar, colptr, rowval, nzval)
    }

    pub fn settings() -> DefaultSettings<f64> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .build()
            .expect("valid settings")
    }

    /// Builds and runs the solver.
    pub fn solve_with(&self, settings: DefaultSettings<f64>) -> DefaultSolver<f64> {
        let p = CscMatrix::zeros((self.nvar, self.nvar));
        let a = self.a_matrix();
        let mut solver = DefaultSolver::new(&p, &self.c, &a, &self.b, &self.cones, settings)
            .expect("valid problem data");
        solver.solve();
        solver
    }

    pub fn solve(&self) -> DefaultSolver<f64> {
        self.solve_with(Self::settings())
    }
}

/// Variables of a symmetric `n x n` matrix unknown `P`: one per `(i, j)`,
/// `i <= j`, numbered by `svec_index`, with `P = Σ p_ij U_ij` ([`unit_sym`]).
pub fn sym_basis(n: usize) -> Vec<(usize, usize)> {
    let mut v = vec![(0, 0); n * (n + 1) / 2];
    for j in 0..n {
        for i in 0..=j {
            v[svec_index(i, j)] = (i, j);
        }
    }
    v
}

/// The matrix `U_ij` with ones at `(i, j)` and `(j, i)` (a single one when
/// `i == j`).
pub fn unit_sym(n: usize, i: usize, j: usize) -> Sym {
    let mut e = zeros(n);
    e[i][j] = 1.0;
    e[j][i] = 1.0;
    e
}

pub fn matmul(a: &Sym, b: &Sym) -> Sym {
    let n = a.len();
    let mut c = zeros(n);
    for i in 0..n {
        for k in 0..n {
            for j in 0..n {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

pub fn transpose(a: &Sym) -> Sym {
    let n = a.len();
    let mut t = zeros(n);
    for i in 0..n {
        for j in 0..n {
            t[j][i] = a[i][j];
        }
    }
    t
}

/// `AᵀE + EA`.
pub fn lyap(a: &Sym, e: &Sym) -> Sym {
    let l = matmul(&transpose(a), e);
    let r = matmul(e, a);
    l.iter()
        .zip(&r)
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p + q).collect())
        .collect()
}

/// The Lyapunov LMI `min tr P` s.t. `P ⪰ I`, `-(AᵀP + PA) ⪰ sign·I`, with
/// the symmetric unknown `P` as the variables (`sign = 1`: the usual
/// stability certificate; `sign = -1` with `AᵀP + PA ⪰ I` instead gives an
/// infeasible problem for a Hurwitz `A`).
pub fn lyapunov_problem(a: &Sym, stable_certificate: bool) -> Problem {
    let n = a.len();
    let basis = sym_basis(n);
    let mut prob = Problem::new(basis.len());
    for (k, &(i, j)) in basis.iter().enumerate() {
        prob.c[k] = if i == j { 1.0 } else { 0.0 };
    }
    // P - I ⪰ 0.
    let minus_eye: Sym = eye(n)
        .into_iter()
        .map(|r| r.into_iter().map(|x| -x).collect())
        .collect();
    let p_terms: Vec<(usize, Sym)> = basis
        .iter()
        .enumerate()
        .map(|(k, &(i, j))| (k, unit_sym(n, i, j)))
        .collect();
    prob.lmi(&minus_eye, &p_terms);
    // ∓(AᵀP + PA) - I ⪰ 0.
    let sign = if stable_certificate { -1.0 } else { 1.0 };
    let l_terms: Vec<(usize, Sym)> = p_terms
        .iter()
        .map(|(k, e)| (*k, scaled(&lyap(a, e), sign)))
        .collect();
    prob.lmi(&minus_eye, &l_terms);
    prob
}

pub fn scaled(a: &Sym, s: f64) -> Sym {
    a.iter()
        .map(|r| r.iter().map(|x| x * s).collect())
        .collect()
}

/// Rebuilds the symmetric `P` from the variables of [`lyapunov_problem`].
pub fn unpack_sym(n: usize, x: &[f64]) -> Sym {
    let mut p = zeros(n);
    for (k, &(i, j)) in sym_basis(n).iter().enumerate() {
        p[i][j] = x[k];
        p[j][i] = x[k];
    }
    p
}

/// The eigenvalue-minimization LMI used by the benchmark: `min t` s.t.
/// `t·I - (A0 + Σ x_k A_k) ⪰ 0`, `|x_k| <= 10`, with dense symmetric
/// pseudo-random `A_k` of size `n` and `nx` free variables `x`.
pub fn max_eig_problem(n: usize, nx: usize, seed: u64) -> Problem {
    let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let mut next = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    };
    let mut rand_sym = || {
        let mut m = zeros(n);
        for i in 0..n {
            for j in i..n {
                let v = next();
                m[i][j] = v;
                m[j][i] = v;
            }
        }
        m
    };
    let a0 = rand_sym();
    let mut prob = Problem::new(nx + 1);
    prob.c[nx] = 1.0;
    let mut terms = vec![(nx, eye(n))];
    for k in 0..nx {
        terms.push((k, scaled(&rand_sym(), -1.0)));
    }
    prob.lmi(&scaled(&a0, -1.0), &terms);
    for k in 0..nx {
        let mut e = vec![0.0; nx + 1];
        e[k] = 1.0;
        prob.inequality(e.clone(), 10.0);
        e[k] = -1.0;
        prob.inequality(e, 10.0);
    }
    prob
}
