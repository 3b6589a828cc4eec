//! Stage `analysis`: independent verification of closed loops (eigenvalues, H∞ norm, responses,
//! discretization).
//!
//! Everything here works on `nalgebra::DMatrix<f64>`, returns [`Result`] instead of panicking,
//! and is written independently of the synthesis stage so that it can check its numbers.
//!
//! * [`system`]: [`StateSpace`] and [`DiscreteStateSpace`] with checked dimensions.
//! * [`eig`]: eigenvalues of a real nonsymmetric matrix, Hurwitz / Schur stability.
//! * [`freq`]: frequency response and singular values.
//! * [`hinf`]: continuous H∞ norm (BBBS Hamiltonian iteration); [`hinf_discrete`]: discrete H∞
//!   norm through the norm-preserving bilinear transform.
//! * [`expm()`]: matrix exponential; [`discretize`]: zero-order hold.
//! * [`lyapunov`]: continuous and discrete Lyapunov equations.
//! * [`response`]: exact response and L2 norm for an exponential input.
//! * [`pbh`]: PBH stabilizability/detectability with offending directions.
//! * [`sampled`]: the loop sampled at the crate's rate; [`rounded`]: the same loop with the
//!   step's matrices rounded to f32.

pub(crate) mod discretize;
pub mod eig;
pub mod error;
pub mod expm;
pub(crate) mod freq;
pub mod hinf;
pub(crate) mod hinf_discrete;
pub(crate) mod linalg;
pub(crate) mod linear_model;
pub(crate) mod lyapunov;
pub mod pbh;
pub mod response;
pub mod rounded;
pub mod sampled;
pub mod system;
pub mod verify;

pub use discretize::{c2d_zoh, zoh};
pub use eig::{
    eigenvalues, is_hurwitz, is_schur_stable, spectral_abscissa, spectral_radius,
    DEFAULT_STABILITY_MARGIN,
};
pub use error::{AnalysisError, Result};
pub use expm::expm;
pub use hinf::{hinf_norm, HinfNorm, HinfOptions};
pub use hinf_discrete::{bilinear_to_continuous, hinf_norm_discrete, DiscreteHinfNorm};
pub use linear_model::LinearModel;
pub use lyapunov::{lyap_continuous, lyap_discrete};
pub use pbh::{detectability, stabilizability, PbhDefect, PbhOptions, PbhRegion, PbhReport};
pub use response::{exp_input_l2, exp_input_trajectory, settling_time_2pct, ExpInputL2};
pub use system::{DiscreteStateSpace, StateSpace};
