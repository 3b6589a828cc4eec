//! Theorem 1 (docs/method.md §5, in the smaller exact form of §5b) as one Clarabel SDP at fixed ε.
//!
//! Decision variables: P₁ ≻ 0 (n_r), Q₂ ≻ 0 (n), U (n_u × n_r), V (n × n_y), γ. Blocks of
//! the main LMI, in order: r (n_r), e (n), w (n_w), z (n_z), a (n_r), b (n_r):
//!
//! ```text
//! (r,r) A_r P₁ + P₁ A_rᵀ + B U + Uᵀ Bᵀ + ε (B K_ρ)(B K_ρ)ᵀ
//! (e,e) A_cᵀ Q₂ + Q₂ A_c − V C E − (C E)ᵀ Vᵀ + (1/ε) diag(0, I_ρ)
//! (r,w) D₁      (r,z) P₁ C₁ᵀ      (r,a) B U
//! (e,w) Q₂ S D₁ − V D₂      (e,z) C₂ᵀ      (e,b) [I_{n_r}; 0]
//! (w,w) −γ I    (w,z) D₃ᵀ     (z,z) −γ I    (a,a) −P₁/ε    (b,b) −ε P₁
//! ```
//!
//! With `min_decay_rate` α > 0, A_r and A_c are shifted by αI; with an effort term D₁₂,
//! (r,z) gains Uᵀ D₁₂ᵀ + ε (B K_ρ)(D₁₂ K_ρ)ᵀ, (z,z) gains ε (D₁₂ K_ρ)(D₁₂ K_ρ)ᵀ and
//! (z,a) = D₁₂ U (docs/method.md §5c).
//!
//! The ρ-parts of the last two blocks of eq. 34 are constants (H = diag(P₁, I)), removed
//! by exact Schur complements into the (r,r) and (e,e) blocks. The solver sees each LMI
//! after an exact congruence and with Q₂, V rescaled by 1/ε (see [`assemble`]), which
//! keeps its data O(1) at small ε. Strict inequalities are imposed with a margin δ in
//! that scaled frame: LMI ⪯ −δI, P₁ ⪰ δI, Q₂ ⪰ δI (with a gain bound, through its scalar).
//!
//! Optional gain bounds (sufficient conditions, each an LMI in new scalars α, β ≥ 0):
//! P₁ ⪰ αI and [k_r α I, U; Uᵀ, k_r α I] ⪰ 0 give ‖U‖ ≤ k_r α and ‖P₁⁻¹‖ ≤ 1/α, so
//! ‖K_r‖ = ‖U P₁⁻¹‖ ≤ k_r; likewise Q₂ ⪰ βI and [k_L β I, V; Vᵀ, k_L β I] ⪰ 0 give ‖L‖ ≤ k_L.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus};
use nalgebra::DMatrix;
use serde::Serialize;

use super::lmi::{conic_data, Form, Layout, Lmi, Var};
use crate::linearize::LinearModel;

/// Relative back-off of the gain bounds inside the LMI (see [`assemble`]).
pub const GAIN_BOUND_BACKOFF: f64 = 1e-3;

/// Options of one solve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolveOptions {
    /// Strictness margin δ of every LMI (default 1e-7).
    pub margin: f64,
    /// Bound on ‖K_r‖₂ (spectral norm), if any.
    pub max_gain_kr: Option<f64>,
    /// Bound on ‖L‖₂, if any.
    pub max_gain_l: Option<f64>,
    /// Clarabel's equilibration. Off by default: with it on, γ(ε) jumps by percents for
    /// relative changes of ε of 1e-8 on the shipped robots (docs/design-notes.md §4; docs/method.md §7).
    pub equilibrate: bool,
    /// Clarabel iteration limit.
    pub max_iter: u32,
    /// Clarabel's gap (absolute and relative) and feasibility tolerances, with a KKT-ratio
    /// tolerance 10× larger. Default 1e-9: on the scaled LMI, γ(ε) then moves by at most
    /// 7e-6 (three-link) and 4e-4 (quadruped) for a 1e-8 relative change of ε over
    /// [1e-5, 1e-3]; 1e-8 gives 3e-5 and 5e-4, 1e-10 costs 15 % more iterations.
    pub tol: f64,
    /// Clarabel's iterative-refinement steps per KKT solve (its default is 10). 1: the
    /// refinement's extra solves and products were a quarter of a quadruped solve
    /// (108 → 89 ms at the chosen ε), with the same iteration counts and the same
    /// reproducibility of γ (worst 1.8e-4 vs 1.9e-4 over 16 ε in [1e-5, 1e-3]).
    pub refinement_steps: u32,
    /// α ≥ 0 (rad/s): the α-shift A → A + αI of both Lyapunov terms, which places every
    /// closed-loop pole at Re λ < −α (docs/method.md §5c). 0: the unshifted LMI, exactly.
    pub decay_rate: f64,
    /// The sparse LDLᵀ factorization of Clarabel's KKT systems.
    pub direct_solver: DirectSolver,
    /// Solve for V′ (n × rank [C E, D₂]) with V = V′U_rᵀ instead of V (n × n_y), and for
    /// U″ (rank [B; D₁₂] × n_r) with U = W U″ instead of U: exact, since V and U meet the
    /// data only through V [C E, D₂] and [B; D₁₂] U, and the bases have orthonormal columns
    /// (docs/method.md §5d). The LMI changes only where the sensors or the actuators are
    /// redundant; off: the LMI in V and U themselves, for comparison.
    pub reduce_gains: bool,
    /// Balance the motors' inputs for the solver where B's columns spread more than
    /// [`MAX_INPUT_SPREAD`] (U = S W̃ U″, see [`input_scale`]): the same LMI in U, its
    /// variables scaled. Off: U as it is, for comparison.
    pub balance_inputs: bool,
    /// The SDP solver. The structured one falls back to Clarabel at the same ε when it
    /// gives no candidate (the outcome's `fell_back_from` says so). Left out of the
    /// serialized options at its default, so that stored outputs do not change.
    #[serde(skip_serializing_if = "Solver::is_auto")]
    pub solver: Solver,
}

/// Which interior-point method solves Theorem 1: the spec's option itself (`solver`).
pub use crate::spec::Solver;

/// Main LMI size from which [`Solver::Auto`] takes the structured solver. Measured at each
/// shipped robot's ε in one run (`cargo bench --bench structured_sdp`): solo12 (LMI 87)
/// 1.75 vs 6.77 s for Clarabel, γ −1.4e-5 relative; the quadruped (28) 52 vs 237 ms and the
/// three-link arms 3.8 vs 18.0 and 7.0 vs 9.2 ms, but bolt (40) ends NumericalError and
/// falls back (537 vs 485 ms). Its solution is another point of the same near-optimal set,
/// and its gains move the nonlinear figures: solo12 designed with it (its search 6 solves in
/// 11.7 s) recovers 9.53 N on the floor instead of 9.22, but 36.9 N bolted instead of 170
/// and holds masses to +47.5 % instead of +127.5 %. So the shipped robots (LMI ≤ 87) keep
/// Clarabel's solutions; from 100 rows, where a Clarabel solve costs 1.7× solo12's and
/// grows as LMI^3.65 (the fit over the shipped LMIs), the structured one is taken.
pub const STRUCTURED_FROM_LMI_SIZE: usize = 100;

impl Solver {
    fn is_auto(&self) -> bool {
        *self == Solver::Auto
    }

    /// Whether a main LMI of `lmi_size` is solved by the structured solver first.
    pub fn structured(self, lmi_size: usize) -> bool {
        match self {
            Solver::Structured => true,
            Solver::Clarabel => false,
            Solver::Auto => lmi_size >= STRUCTURED_FROM_LMI_SIZE,
        }
    }
}

/// Which factorization solves Clarabel's KKT systems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DirectSolver {
    /// QDLDL below [`FAER_FROM_LMI_SIZE`], faer's supernodal LDLᵀ from there on.
    Auto,
    /// Clarabel's default (QDLDL, simplicial).
    Qdldl,
    /// faer's supernodal LDLᵀ.
    Faer,
}

/// LMI size from which [`DirectSolver::Auto`] takes faer. Measured single-threaded, same
/// iteration counts: solo12 on four feet (LMI 59, 46 iterations) 31.1 s with QDLDL, 7.8 s
/// with faer; the quadruped (LMI 28) 179–214 vs 179–196 ms and the three-link arm (12)
/// even: the shipped robots keep QDLDL and their γ to the last digit.
pub(crate) const FAER_FROM_LMI_SIZE: usize = 40;

/// LMI size from which a solve stops when γ stalls (see [`stall_reached`]). On solo12
/// (LMI 59) near its best ε the gap reaches 1e-8 in about 50 iterations, after which γ
/// creeps down by 0.1 % over 150 more while the primal residual stays near 1e-8, never
/// meeting the 1e-9 tolerance; the quadruped and bolt (LMI 40) and solo12 (67) have it, the
/// three-link arms (12, 14) are left as they are.
pub(crate) const STALL_FROM_LMI_SIZE: usize = 40;

/// LMI size from which the stall rule's second test (γ creeping on a converged iterate)
/// applies too. Measured where it was seen, on solo12 (LMI 59 and 67): searches 30 % shorter,
/// best γ unchanged on the shipped one. On bolt (LMI 40) it moved the γ of its baseline
/// design (the spec without min_decay_rate) by +0.17 % (0.93116 → 0.93277), over the 0.1 %
/// a solver setting may cost: bolt and the quadruped (LMI 40) keep the first test only.
pub const CREEP_FROM_LMI_SIZE: usize = 50;

/// The stall rule, either of two tests over the last 10 iterations:
///
/// - γ (the primal cost) stalled: relative gap and residuals below 1e-7, γ moved by less
///   than 1e-4 relative;
/// - γ creeping on a converged iterate: relative gap and residuals below 1e-8 (ten times
///   the requested tolerance), γ moved by less than 1e-3 relative. On the shipped solo12,
///   ε above its best reach gap 3e-9 and residuals 1e-11 in 30 iterations, then γ creeps
///   down by 0.2 % over 27 more with μ flat near 3e-8 (57 iterations to `Solved`); this
///   test stops them after 40–46, γ 0.05–0.2 % higher, at ε that are not the best. It is
///   tried only when `creep` is set (from [`CREEP_FROM_LMI_SIZE`]).
pub fn stall_reached(
    costs: &[f64],
    gap_rel: f64,
    res_primal: f64,
    res_dual: f64,
    creep: bool,
) -> bool {
    const WINDOW: usize = 10;
    if costs.len() <= WINDOW {
        return false;
    }
    let (now, then) = (costs[costs.len() - 1], costs[costs.len() - 1 - WINDOW]);
    let moved = (now - then).abs() / now.abs();
    let below = |tol: f64| gap_rel < tol && res_primal < tol && res_dual < tol;
    (below(1e-7) && moved <= 1e-4) || (creep && below(1e-8) && moved <= 1e-3)
}

impl DirectSolver {
    /// Clarabel's name of the method for an LMI of `lmi_size`.
    pub fn method(self, lmi_size: usize) -> &'static str {
        match self {
            DirectSolver::Qdldl => "qdldl",
            DirectSolver::Faer => "faer",
            DirectSolver::Auto if lmi_size >= FAER_FROM_LMI_SIZE => "faer",
            DirectSolver::Auto => "qdldl",
        }
    }
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            margin: 1e-7,
            max_gain_kr: None,
            max_gain_l: None,
            equilibrate: false,
            max_iter: 200,
            tol: 1e-9,
            refinement_steps: 1,
            decay_rate: 0.0,
            direct_solver: DirectSolver::Auto,
            reduce_gains: true,
            balance_inputs: true,
            solver: Solver::Auto,
        }
    }
}

/// The solver's verdict, as data. Only `Solved` and `AlmostSolved` carry a candidate;
/// an `AlmostSolved` candidate counts only once the analysis stage verifies it.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, serde::Deserialize,
)]
pub enum SolveStatus {
    Solved,
    AlmostSolved,
    PrimalInfeasible,
    AlmostPrimalInfeasible,
    DualInfeasible,
    AlmostDualInfeasible,
    MaxIterations,
    MaxTime,
    NumericalError,
    InsufficientProgress,
    /// Dimensions did not fit or the data was not finite; nothing was solved.
    BadData,
}

impl SolveStatus {
    fn from_clarabel(s: SolverStatus) -> Self {
        match s {
            SolverStatus::Solved => SolveStatus::Solved,
            SolverStatus::AlmostSolved => SolveStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible => SolveStatus::PrimalInfeasible,
            SolverStatus::AlmostPrimalInfeasible => SolveStatus::AlmostPrimalInfeasible,
            SolverStatus::DualInfeasible => SolveStatus::DualInfeasible,
            SolverStatus::AlmostDualInfeasible => SolveStatus::AlmostDualInfeasible,
            SolverStatus::MaxIterations => SolveStatus::MaxIterations,
            SolverStatus::MaxTime => SolveStatus::MaxTime,
            SolverStatus::NumericalError => SolveStatus::NumericalError,
            _ => SolveStatus::InsufficientProgress,
        }
    }
    /// Whether the solve produced a candidate design.
    pub(crate) fn has_candidate(&self) -> bool {
        matches!(self, SolveStatus::Solved | SolveStatus::AlmostSolved)
    }
}

crate::names::serde_names!(SolveStatus);

/// Gains and certificate of a candidate design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gains {
    /// K_r = U P₁⁻¹ (n_u × n_r).
    pub k_r: DMatrix<f64>,
    /// K_ρ = −B⁺A_ρ (n_u × n_ρ).
    pub k_rho: DMatrix<f64>,
    /// L = Q₂⁻¹ V (n × n_y).
    pub l: DMatrix<f64>,
    /// The certificate P₁, Q₂ of the program solved (with w rescaled when
    /// [`disturbance_scale`] is not 1).
    pub p1: DMatrix<f64>,
    pub q2: DMatrix<f64>,
}

/// The outcome of one solve at fixed ε.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolveOutcome {
    pub epsilon: f64,
    pub status: SolveStatus,
    /// γ of the candidate (only with a candidate status).
    pub gamma: Option<f64>,
    pub gains: Option<Gains>,
    pub iterations: u32,
    /// Wall time of assembly + solve (ms).
    pub solve_ms: f64,
    /// Size of the main LMI.
    pub lmi_size: usize,
    /// With [`Solver::Structured`]: its status and iterations when it gave no candidate
    /// and Clarabel solved instead (`iterations` are then Clarabel's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fell_back_from: Option<(SolveStatus, u32)>,
}

/// Assembled Theorem 1 program: its LMIs and where the variables live.
pub struct Program {
    /// The solver's variables are Q̃₂ = Q₂ / qscale and Ṽ = V / qscale (conditioning).
    pub qscale: f64,
    /// K_ρ = −B⁺A_ρ (independent of ε; assembled into the LMI and part of the gains).
    pub k_rho: DMatrix<f64>,
    pub lmis: Vec<Lmi>,
    pub nvars: usize,
    pub p1: Var,
    pub q2: Var,
    /// The solver's U″ (cols of `u_basis` × n_r); U = `u_basis` U″.
    pub u: Var,
    /// W: an orthonormal basis of the row space of [B; D₁₂] (n_u × rank), or the identity;
    /// with balanced inputs ([`input_scale`]) S W̃, W̃ that basis for [B S; D₁₂ S].
    pub u_basis: DMatrix<f64>,
    /// The solver's V′ (n × cols of `v_basis`); V = V′ `v_basis`ᵀ.
    pub v: Var,
    /// U_r: an orthonormal basis of the column space of [C E, D₂] (n_y × rank), or the
    /// identity when the reduction is off or changes nothing.
    pub v_basis: DMatrix<f64>,
    pub gamma: Var,
}

/// An orthonormal basis of the column space of [C E, D₂] (docs/method.md §5d), or None
/// when it is all of ℝ^{n_y} (nothing to reduce).
pub fn observer_basis(model: &LinearModel) -> Option<DMatrix<f64>> {
    let ny = model.n_y();
    let data = DMatrix::from_fn(ny, model.n() + model.n_w(), |i, j| {
        if j < model.n() {
            model.ce[(i, j)]
        } else {
            model.d2[(i, j - model.n())]
        }
    });
    column_basis(&data)
}

/// An orthonormal basis of the row space of [B; D₁₂] (D₁₂ only with an effort term), the
/// directions of u that the LMI sees (docs/method.md §5d), or None when it is all of ℝ^{n_u}.
pub fn control_basis(model: &LinearModel) -> Option<DMatrix<f64>> {
    let g = if model.has_effort() {
        let (nr, nz) = (model.b.nrows(), model.d12.nrows());
        DMatrix::from_fn(nr + nz, model.n_u(), |i, j| {
            if i < nr {
                model.b[(i, j)]
            } else {
                model.d12[(i - nr, j)]
            }
        })
    } else {
        model.b.clone()
    };
    column_basis(&g.transpose())
}

/// Orthonormal columns spanning the column space of `m`, by decreasing singular value, or
/// None when that is the whole space (full row rank) or the SVD fails. A singular value
/// below 1e-12·σ_max counts as zero: what is dropped with it is far below the solver's
/// tolerance.
fn column_basis(m: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let svd = crate::linalg::jacobi_svd(m)?;
    let smax = svd.sigma.iter().cloned().fold(0.0, f64::max);
    if smax == 0.0 {
        return None;
    }
    let mut keep: Vec<usize> = (0..svd.sigma.len())
        .filter(|&k| svd.sigma[k] > 1e-12 * smax)
        .collect();
    // A fixed order, so that the solver's data is deterministic.
    keep.sort_by(|&a, &b| svd.sigma[b].total_cmp(&svd.sigma[a]).then(a.cmp(&b)));
    if keep.len() >= m.nrows() {
        return None;
    }
    Some(DMatrix::from_fn(m.nrows(), keep.len(), |i, j| {
        svd.u[(i, keep[j])]
    }))
}

/// Builds the LMIs of Theorem 1 at ε for the linear model.
pub fn assemble(model: &LinearModel, epsilon: f64, opts: &SolveOptions) -> Program {
    let (nr, n) = (model.n_r(), model.n());
    let (nu, nw, ny, nz) = (model.n_u(), model.n_w(), model.n_y(), model.n_z());
    let mut layout = Layout::default();
    let p1 = layout.sym(nr);
    let q2 = layout.sym(n);
    // U = W U″ and V = V′U_rᵀ (docs/method.md §5d): the data U and V multiply, projected
    // on the bases.
    let reduce = |basis: fn(&LinearModel) -> Option<DMatrix<f64>>| {
        opts.reduce_gains.then(|| basis(model)).flatten()
    };
    // With motors of very different reach (an arm's wrist beside its shoulder), U = S W̃ U″:
    // S the per-motor scale of `input_scale`, W̃ the basis of [B S; D₁₂ S]. The LMI in U is
    // the same; only the solver's variables are balanced.
    let input = opts.balance_inputs.then(|| input_scale(model)).flatten();
    let u_basis = match &input {
        None => reduce(control_basis).unwrap_or_else(|| DMatrix::identity(nu, nu)),
        Some(scale) => {
            let mut balanced = model.clone();
            balanced.b = &model.b * scale;
            balanced.d12 = &model.d12 * scale;
            let w = if opts.reduce_gains {
                control_basis(&balanced)
            } else {
                None
            };
            scale * w.unwrap_or_else(|| DMatrix::identity(nu, nu))
        }
    };
    let u = layout.full(u_basis.ncols(), nr);
    let b_u = &model.b * &u_basis;
    let d12_u = &model.d12 * &u_basis;
    let basis = reduce(observer_basis);
    let (ce, d2) = match &basis {
        Some(ur) => (ur.transpose() * &model.ce, ur.transpose() * &model.d2),
        None => (model.ce.clone(), model.d2.clone()),
    };
    let v_basis = basis.unwrap_or_else(|| DMatrix::identity(ny, ny));
    let v = layout.full(n, v_basis.ncols());
    let gamma = layout.scalar();
    let alpha = opts.max_gain_kr.map(|_| layout.scalar());
    let beta = opts.max_gain_l.map(|_| layout.scalar());

    let id = |k: usize| DMatrix::<f64>::identity(k, k);
    let k_rho = model.k_rho();
    let bk = &model.b * &k_rho;
    // α-shift (docs/method.md §5c): A_r + αI in Ψ₁ and A_c + αI in Ψ₂. Skipped at α = 0
    // so that the default LMI's data is the unshifted one bit for bit.
    let shift = |a: DMatrix<f64>| {
        if opts.decay_rate > 0.0 {
            let k = a.nrows();
            a + id(k) * opts.decay_rate
        } else {
            a
        }
    };
    let a_r = shift(model.a_r.clone());
    let a_c = shift(model.a_c());
    let mut s = DMatrix::zeros(n, nr);
    s.view_mut((0, 0), (nr, nr)).copy_from(&id(nr));

    let (r, e, w, z, a, b) = (0, 1, 2, 3, 4, 5);
    let mut m = Lmi::new(&[nr, n, nw, nz, nr, nr]);
    // (r,r)
    m.term(r, r, &a_r, p1, &id(nr), Form::Symmetrized);
    m.term(r, r, &b_u, u, &id(nr), Form::Symmetrized);
    m.constant(r, r, &(&bk * bk.transpose() * epsilon));
    // (e,e)
    m.term(e, e, &a_c.transpose(), q2, &id(n), Form::Symmetrized);
    m.term(e, e, &(-id(n)), v, &ce, Form::Symmetrized);
    let mut rho_corner = DMatrix::zeros(n, n);
    for i in nr..n {
        rho_corner[(i, i)] = 1.0 / epsilon;
    }
    m.constant(e, e, &rho_corner);
    // off-diagonal blocks
    m.constant(r, w, &model.d1);
    m.term(r, z, &id(nr), p1, &model.c1.transpose(), Form::Plain);
    m.term(r, a, &b_u, u, &id(nr), Form::Plain);
    m.term(e, w, &id(n), q2, &(&s * &model.d1), Form::Plain);
    m.term(e, w, &(-id(n)), v, &d2, Form::Plain);
    m.constant(e, z, &model.c2.transpose());
    m.constant(e, b, &s);
    m.scalar_identity(w, gamma, -1.0);
    m.constant(w, z, &model.d3.transpose());
    m.scalar_identity(z, gamma, -1.0);
    m.term(a, a, &(id(nr) * (-1.0 / epsilon)), p1, &id(nr), Form::Plain);
    m.term(b, b, &id(nr), p1, &(id(nr) * -epsilon), Form::Plain);
    // Effort term z ∋ D₁₂ u (docs/method.md §5c): the z-column's r-rows gain Uᵀ D₁₂ᵀ, the
    // coupling −D₁₂ K e joins −B K e in the Young step, so the a-column gains D₁₂ U in the
    // z-rows and the eliminated K_ρ part adds ε (B K_ρ)(D₁₂ K_ρ)ᵀ and ε (D₁₂ K_ρ)(D₁₂ K_ρ)ᵀ.
    // Nothing is added without an effort term, so the default LMI is unchanged.
    if model.has_effort() {
        let dk = &model.d12 * &k_rho;
        m.term(r, z, &id(nr), u, &d12_u.transpose(), Form::Transposed);
        m.term(z, a, &d12_u, u, &id(nr), Form::Plain);
        m.constant(r, z, &(&bk * dk.transpose() * epsilon));
        m.constant(z, z, &(&dk * dk.transpose() * epsilon));
    }
    // Conditioning (docs/design-notes.md §4): the main LMI is solved in the scaled
    // frame D F D, D = blockdiag(I, √ε I, I, I, I, I/√ε), with Q₂ = Q̃₂/ε and V = Ṽ/ε
    // below. At the small ε where γ is best, Q₂ and V grow like 1/ε, so the e-block is
    // O(1/ε) and the (b,b) block O(ε); unscaled, γ(ε) moved by up to 5 % for a 1e-8
    // relative change of ε; scaled, by at most 1e-5 (three-link) and 2e-4 (quadruped)
    // on a 16-point grid over [1e-5, 1e-3], in fewer iterations.
    let se = epsilon.sqrt();
    m.congruence(&[1.0, se, 1.0, 1.0, 1.0, 1.0 / se]);
    m.shift(opts.margin);

    // Each LMI, and whether it involves only Q₂, V and β (rescaled below).
    let mut lmis = vec![(m, false)];
    // P₁ ⪰ δI and Q₂ ⪰ δI; with a bound on the gain, X ⪰ sI, [k s I, Y; Yᵀ, k s I] ⪰ 0
    // and s ≥ δ instead, which imply X ⪰ δI and lose nothing (raising s to δ keeps a
    // point feasible), so the separate X ⪰ δI cone is left out. Bounds are imposed
    // GAIN_BOUND_BACKOFF tighter, so that the recovered gains meet them despite the
    // solver's feasibility tolerance.
    // ‖U‖ = ‖U″‖ while W has orthonormal columns; with S the bound is on ‖S W̃ U″‖ itself.
    let u_left = input.as_ref().map(|_| u_basis.clone());
    let sides = [
        (p1, nr, u, alpha, opts.max_gain_kr, false, u_left.as_ref()),
        (q2, n, v, beta, opts.max_gain_l, true, None),
    ];
    for (x, k, y, scalar, bound, q_side, left) in sides {
        match (bound, scalar) {
            (Some(kmax), Some(scalar)) => {
                let kmax = kmax * (1.0 - GAIN_BOUND_BACKOFF);
                for l in gain_bound(x, y, left, scalar, kmax, k) {
                    lmis.push((l, q_side));
                }
                let mut floor = Lmi::new(&[1]);
                floor.scalar_identity(0, scalar, -1.0);
                floor.shift(opts.margin);
                lmis.push((floor, q_side));
            }
            _ => {
                let mut pos = Lmi::new(&[k]);
                pos.term(0, 0, &(-id(k)), x, &id(k), Form::Plain);
                pos.shift(opts.margin);
                lmis.push((pos, q_side));
            }
        }
    }
    // Q₂ = qscale·Q̃₂, V = qscale·Ṽ (and β, the bound's scalar on Q₂). The LMIs on the
    // Q₂ side alone are brought back to O(1) by the congruence 1/√qscale; a congruence
    // changes no inequality, only the data.
    let qscale = 1.0 / epsilon;
    let lmis: Vec<Lmi> = lmis
        .into_iter()
        .map(|(mut l, q_side)| {
            if q_side {
                let blocks = l.block_count();
                l.congruence(&vec![1.0 / qscale.sqrt(); blocks]);
            }
            l.scale_var(q2, qscale);
            l.scale_var(v, qscale);
            if let Some(beta) = beta {
                l.scale_var(beta, qscale);
            }
            l
        })
        .collect();
    Program {
        qscale,
        k_rho,
        lmis,
        nvars: layout.len(),
        p1,
        q2,
        u,
        u_basis,
        v,
        v_basis,
        gamma,
    }
}

/// X ⪰ sI and [k s I, M Y; (M Y)ᵀ, k s I] ⪰ 0 (Y is rows × cols, M = `left` or the
/// identity), as two LMIs ⪯ 0.
fn gain_bound(x: Var, y: Var, left: Option<&DMatrix<f64>>, s: Var, k: f64, n: usize) -> Vec<Lmi> {
    let (rows, cols) = y.shape();
    let id = |k: usize| DMatrix::<f64>::identity(k, k);
    // s I − X ⪯ 0
    let mut first = Lmi::new(&[n]);
    first.scalar_identity(0, s, 1.0);
    first.term(0, 0, &(-id(n)), x, &id(n), Form::Plain);
    // −[k s I, M Y; (M Y)ᵀ, k s I] ⪯ 0; also s ≥ 0 is implied by the diagonal.
    let m = left.cloned().unwrap_or_else(|| id(rows));
    let mut second = Lmi::new(&[m.nrows(), cols]);
    second.scalar_identity(0, s, -k);
    second.scalar_identity(1, s, -k);
    second.term(0, 1, &(-m), y, &id(cols), Form::Plain);
    vec![first, second]
}

/// Above this ratio of the largest to the smallest column norm of B, the motors' inputs
/// are balanced for the solver (see [`input_scale`]).
pub const MAX_INPUT_SPREAD: f64 = 10.0;

/// S = diag(s_j), powers of ten that bring every column of B to within a factor √10 of
/// the smallest nonzero one, when the columns spread more than [`MAX_INPUT_SPREAD`];
/// `None` otherwise. An arm's last wrist joint moves a few grams: on ur10 the columns run
/// from 0.13 (the base) to 1978 (wrist 3), xarm7 to 7303, so100 from 332 to 59707, and
/// Clarabel then found every ε infeasible or numerically troubled. The shipped robots
/// spread at most 3.4 and are solved as they are.
pub fn input_scale(model: &LinearModel) -> Option<DMatrix<f64>> {
    let norms: Vec<f64> = (0..model.n_u()).map(|j| model.b.column(j).norm()).collect();
    let smallest = norms
        .iter()
        .cloned()
        .filter(|&c| c > 0.0 && c.is_finite())
        .fold(f64::INFINITY, f64::min);
    let largest = norms
        .iter()
        .cloned()
        .filter(|c| c.is_finite())
        .fold(0.0, f64::max);
    if !smallest.is_finite() || largest <= MAX_INPUT_SPREAD * smallest {
        return None;
    }
    let scale = norms.iter().map(|&c| {
        if c > 0.0 && c.is_finite() {
            10f64.powf(-(c / smallest).log10().round())
        } else {
            1.0
        }
    });
    Some(DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        norms.len(),
        scale,
    )))
}

/// Solves Theorem 1 at ε. Never panics; the status says what happened.
pub fn solve(model: &LinearModel, epsilon: f64, opts: &SolveOptions) -> SolveOutcome {
    let sw = disturbance_scale(model);
    if sw == 1.0 {
        return solve_scaled(model, epsilon, opts);
    }
    // w = w̃/s: the solver meets D₁, D₂, D₃ times s and its γ̃ bounds ‖z‖/‖w̃‖, so
    // γ = γ̃/s. Not the same program (its ε-terms are constants, not homogeneous in w's
    // unit), but the same gains K_r, L certify; the three-link arm with w ×1000 gets its
    // K_r to 3e-5 and γ 2 % lower (tests/integration/synthesis_scale.rs).
    let mut scaled = model.clone();
    scaled.d1 *= sw;
    scaled.d2 *= sw;
    scaled.d3 *= sw;
    let mut outcome = solve_scaled(&scaled, epsilon, opts);
    outcome.gamma = outcome.gamma.map(|g| g / sw);
    outcome
}

/// Above this ‖D₁‖₂ the disturbances are rescaled for the solver (see [`disturbance_scale`]).
pub const MAX_DISTURBANCE_GAIN: f64 = 100.0;

/// The power of ten s ≤ 1 that brings ‖D₁‖₂ to at most [`MAX_DISTURBANCE_GAIN`]; 1 when it
/// is already there. A joint torque on a light link (the double pendulum's: ‖D₁‖ = 1250,
/// its upper link 0.27 kg) gave Clarabel NumericalError or an irreproducible γ at every ε;
/// the same problem with w in units of 0.1 N·m solves. The shipped robots have ‖D₁‖ ≤ 8.9
/// and are solved as they are.
pub fn disturbance_scale(model: &LinearModel) -> f64 {
    let n = crate::linalg::spectral_norm(&model.d1);
    if n.is_finite() && n > MAX_DISTURBANCE_GAIN {
        10f64.powf(-(n / MAX_DISTURBANCE_GAIN).log10().ceil())
    } else {
        1.0
    }
}

fn solve_scaled(model: &LinearModel, epsilon: f64, opts: &SolveOptions) -> SolveOutcome {
    let start = Instant::now();
    let bad = |status| SolveOutcome {
        epsilon,
        status,
        gamma: None,
        gains: None,
        iterations: 0,
        solve_ms: start.elapsed().as_secs_f64() * 1e3,
        lmi_size: 0,
        fell_back_from: None,
    };
    if model.check_dimensions().is_err() || !(epsilon.is_finite() && epsilon > 0.0) {
        return bad(SolveStatus::BadData);
    }
    let program = assemble(model, epsilon, opts);
    let lmi_size = program.lmis[0].size();
    let data = conic_data(&program.lmis, program.nvars);
    if data.b.iter().any(|v| !v.is_finite()) || data.a.nzval.iter().any(|v| !v.is_finite()) {
        return bad(SolveStatus::BadData);
    }
    let mut fell_back_from = None;
    if opts.solver.structured(lmi_size) {
        match super::sdp::solve_program(&program, opts) {
            Some(sdp) if sdp.status.has_candidate() => {
                let mut out = candidate(&program, epsilon, sdp.status, &sdp.x, sdp.iterations);
                out.lmi_size = lmi_size;
                if out.status.has_candidate() {
                    out.solve_ms = start.elapsed().as_secs_f64() * 1e3;
                    return out;
                }
                fell_back_from = Some((out.status, sdp.iterations));
            }
            Some(sdp) => fell_back_from = Some((sdp.status, sdp.iterations)),
            None => fell_back_from = Some((SolveStatus::BadData, 0)),
        }
    }
    let p = CscMatrix::zeros((program.nvars, program.nvars));
    let mut c = vec![0.0; program.nvars];
    if let Var::Scalar { offset } = program.gamma {
        c[offset] = 1.0;
    }
    let settings = match DefaultSettingsBuilder::default()
        .verbose(std::env::var("HINFGEN_VERBOSE").is_ok())
        .equilibrate_enable(opts.equilibrate)
        .max_iter(opts.max_iter)
        .tol_gap_rel(opts.tol)
        .tol_gap_abs(opts.tol)
        .tol_feas(opts.tol)
        .tol_ktratio(opts.tol * 10.0)
        .iterative_refinement_max_iter(opts.refinement_steps)
        .max_threads(1)
        .direct_solve_method(opts.direct_solver.method(lmi_size).to_string())
        .build()
    {
        Ok(s) => s,
        Err(_) => return bad(SolveStatus::BadData),
    };
    let mut solver = match DefaultSolver::new(&p, &c, &data.a, &data.b, &data.cones, settings) {
        Ok(s) => s,
        Err(_) => return bad(SolveStatus::BadData),
    };
    let stalled = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    if lmi_size >= STALL_FROM_LMI_SIZE {
        let flag = stalled.clone();
        let mut history: Vec<f64> = Vec::new();
        let creep = lmi_size >= CREEP_FROM_LMI_SIZE;
        solver.set_termination_callback(move |info: &clarabel::solver::DefaultInfo<f64>| {
            history.push(info.cost_primal);
            let stall = stall_reached(
                &history,
                info.gap_rel,
                info.res_primal,
                info.res_dual,
                creep,
            );
            if stall {
                flag.store(true, std::sync::atomic::Ordering::Relaxed);
            }
            stall
        });
    }
    solver.solve();
    let sol = &solver.solution;
    let status = match sol.status {
        // Stopped by the stall rule: accurate to the reduced tolerances like AlmostSolved,
        // and counted only once verified, like it.
        SolverStatus::CallbackTerminated if stalled.load(std::sync::atomic::Ordering::Relaxed) => {
            SolveStatus::AlmostSolved
        }
        s => SolveStatus::from_clarabel(s),
    };
    let mut outcome = candidate(&program, epsilon, status, &sol.x, sol.iterations);
    outcome.lmi_size = lmi_size;
    outcome.fell_back_from = fell_back_from;
    outcome.solve_ms = start.elapsed().as_secs_f64() * 1e3;
    outcome
}

/// The outcome of a solver's x: the gains when the status has a candidate and P₁, Q₂ are
/// positive definite, else NumericalError (lmi_size and solve_ms are the caller's).
fn candidate(
    program: &Program,
    epsilon: f64,
    status: SolveStatus,
    x: &[f64],
    iterations: u32,
) -> SolveOutcome {
    let mut outcome = SolveOutcome {
        epsilon,
        status,
        gamma: None,
        gains: None,
        iterations,
        solve_ms: 0.0,
        lmi_size: 0,
        fell_back_from: None,
    };
    if status.has_candidate() {
        let p1 = program.p1.value(x);
        let q2 = program.q2.value(x) * program.qscale;
        let u = &program.u_basis * program.u.value(x);
        let v = program.v.value(x) * program.v_basis.transpose() * program.qscale;
        let gamma = program.gamma.value(x)[(0, 0)];
        let k_r = p1
            .clone()
            .cholesky()
            .map(|ch| (ch.solve(&u.transpose())).transpose());
        let l = q2.clone().cholesky().map(|ch| ch.solve(&v));
        match (k_r, l) {
            (Some(k_r), Some(l)) if gamma.is_finite() => {
                outcome.gamma = Some(gamma);
                outcome.gains = Some(Gains {
                    k_r,
                    k_rho: program.k_rho.clone(),
                    l,
                    p1,
                    q2,
                });
            }
            // A "solution" whose P₁ or Q₂ is not positive definite is no candidate.
            _ => outcome.status = SolveStatus::NumericalError,
        }
    }
    outcome
}

/// Writes the conic data of Theorem 1 at ε as JSON (for re-solving with another
/// front end when investigating a solver status).
pub fn dump_conic_json(model: &LinearModel, epsilon: f64, opts: &SolveOptions) -> String {
    let program = assemble(model, epsilon, opts);
    let data = conic_data(&program.lmis, program.nvars);
    let cones: Vec<usize> = program.lmis.iter().map(|l| l.size()).collect();
    let gamma = match program.gamma {
        Var::Scalar { offset } => offset,
        _ => 0,
    };
    serde_json::json!({
        "m": data.a.m, "n": data.a.n, "colptr": data.a.colptr, "rowval": data.a.rowval,
        "nzval": data.a.nzval, "b": data.b, "psd_sizes": cones, "gamma_index": gamma,
    })
    .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The status words of design.json, REPORT.md and `synthesize --json`: serde's names.
    #[test]
    fn status_words_are_the_serde_names() {
        crate::names::assert_serde_names!(
            SolveStatus,
            [
                "Solved",
                "AlmostSolved",
                "PrimalInfeasible",
                "AlmostPrimalInfeasible",
                "DualInfeasible",
                "AlmostDualInfeasible",
                "MaxIterations",
                "MaxTime",
                "NumericalError",
                "InsufficientProgress",
                "BadData",
            ]
        );
    }
}
