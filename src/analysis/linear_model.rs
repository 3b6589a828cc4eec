//! The linear model on the tangent space of the constraint manifold (docs/method.md §3):
//!
//! ```text
//! ṙ = A_r r + A_ρ ρ + B u + D₁ w,   ρ̇ = 0
//! y = C E x̃ + D₂ w,                 x̃ = (r, ρ),  E = [N R]
//! z = C₁ r + C₂ e + D₃ w + D₁₂ u
//! ```

use nalgebra::DMatrix;
use serde::Serialize;

use crate::linalg::{pinv, spectral_norm};

/// The matrices Theorem 1 works on. Dimensions: n_r active states, n_ρ static states,
/// n = n_r + n_ρ, n_u inputs, n_w disturbances, n_y sensors, n_z performance outputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearModel {
    /// A_r (n_r × n_r).
    pub a_r: DMatrix<f64>,
    /// A_ρ (n_r × n_ρ).
    pub a_rho: DMatrix<f64>,
    /// B (n_r × n_u).
    pub b: DMatrix<f64>,
    /// D₁ (n_r × n_w).
    pub d1: DMatrix<f64>,
    /// C E: the sensors on the decomposed state (r, ρ) (n_y × n).
    pub ce: DMatrix<f64>,
    /// D₂ (n_y × n_w).
    pub d2: DMatrix<f64>,
    /// C₁ (n_z × n_r).
    pub c1: DMatrix<f64>,
    /// C₂ (n_z × n).
    pub c2: DMatrix<f64>,
    /// D₃ (n_z × n_w).
    pub d3: DMatrix<f64>,
    /// D₁₂ (n_z × n_u): the effort term of z (docs/method.md §5c); zero without
    /// `[output] effort`, and then left out of the serialized form.
    #[serde(skip_serializing_if = "all_zero")]
    pub d12: DMatrix<f64>,
    /// The part of K_ρ in null(B) (n_u × n_ρ): torques that cancel nothing the active
    /// states feel but redistribute the ground contacts' forces (docs/method.md §5e).
    /// `None`: K_ρ = −B⁺A_ρ, the paper's; left out of the serialized form then.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k_rho_null: Option<DMatrix<f64>>,
}

fn all_zero(m: &DMatrix<f64>) -> bool {
    m.iter().all(|&x| x == 0.0)
}

/// Relative size of ‖(I − BB⁺)A_ρ‖ below which K_ρ = −B⁺A_ρ is taken to cancel the
/// static states (relative to max(1, ‖A_ρ‖)).
pub(crate) const RHO_CANCELLATION_TOLERANCE: f64 = 1e-6;

impl LinearModel {
    /// The bound ‖(I − BB⁺)A_ρ‖ and ‖A_ρ + B K_ρ‖ are held to:
    /// [`RHO_CANCELLATION_TOLERANCE`]·max(1, ‖A_ρ‖).
    pub(crate) fn rho_cancellation_bound(&self) -> f64 {
        RHO_CANCELLATION_TOLERANCE * spectral_norm(&self.a_rho).max(1.0)
    }

    pub fn n_r(&self) -> usize {
        self.a_r.nrows()
    }
    pub fn n_rho(&self) -> usize {
        self.a_rho.ncols()
    }
    pub fn n(&self) -> usize {
        self.n_r() + self.n_rho()
    }
    pub fn n_u(&self) -> usize {
        self.b.ncols()
    }
    pub fn n_w(&self) -> usize {
        self.d1.ncols()
    }
    pub fn n_y(&self) -> usize {
        self.ce.nrows()
    }
    pub fn n_z(&self) -> usize {
        self.c1.nrows()
    }

    /// Whether z has an effort term (D₁₂ ≠ 0).
    pub fn has_effort(&self) -> bool {
        !all_zero(&self.d12)
    }

    /// A_c = [A_r A_ρ; 0 0] (n × n).
    pub fn a_c(&self) -> DMatrix<f64> {
        let (nr, n) = (self.n_r(), self.n());
        let mut a = DMatrix::zeros(n, n);
        a.view_mut((0, 0), (nr, nr)).copy_from(&self.a_r);
        a.view_mut((0, nr), (nr, self.n_rho()))
            .copy_from(&self.a_rho);
        a
    }

    /// B̄ = [B; 0] (n × n_u): the input matrix of the decomposed state (r, ρ).
    pub fn b_bar(&self) -> DMatrix<f64> {
        let mut b = DMatrix::zeros(self.n(), self.n_u());
        b.view_mut((0, 0), (self.n_r(), self.n_u()))
            .copy_from(&self.b);
        b
    }

    /// K_ρ = −B⁺ A_ρ (+ [`LinearModel::k_rho_null`]): the static-state feedback that
    /// cancels ρ where range(A_ρ) ⊆ range(B).
    pub fn k_rho(&self) -> DMatrix<f64> {
        let k = -pinv(&self.b) * &self.a_rho;
        match &self.k_rho_null {
            Some(z) => k + z,
            None => k,
        }
    }

    /// ‖(I − B B⁺) A_ρ‖₂: how much of A_ρ's effect K_ρ cannot cancel (0 when exact).
    pub fn k_rho_residual(&self) -> f64 {
        let bb = &self.b * pinv(&self.b);
        let resid = &self.a_rho - bb * &self.a_rho;
        spectral_norm(&resid)
    }

    /// Checks every dimension agrees; returns a message naming the first mismatch.
    pub(crate) fn check_dimensions(&self) -> Result<(), String> {
        let (nr, n, nu, nw, ny, nz) = (
            self.n_r(),
            self.n(),
            self.n_u(),
            self.n_w(),
            self.n_y(),
            self.n_z(),
        );
        let checks = [
            ("A_r", self.a_r.shape(), (nr, nr)),
            ("A_rho", self.a_rho.shape(), (nr, self.n_rho())),
            ("B", self.b.shape(), (nr, nu)),
            ("D1", self.d1.shape(), (nr, nw)),
            ("CE", self.ce.shape(), (ny, n)),
            ("D2", self.d2.shape(), (ny, nw)),
            ("C1", self.c1.shape(), (nz, nr)),
            ("C2", self.c2.shape(), (nz, n)),
            ("D3", self.d3.shape(), (nz, nw)),
            ("D12", self.d12.shape(), (nz, nu)),
        ];
        for (name, got, want) in checks {
            if got != want {
                return Err(format!("{name} is {got:?}, expected {want:?}"));
            }
        }
        Ok(())
    }
}
