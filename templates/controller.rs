// Every float constant below is an exact value computed by hinfgen (allow(clippy::approx_constant):
// none of them is an approximation of π).
/// Number of measurements: the length of `y`, in the order of [`SENSOR_NAMES`].
pub const P: usize = {{ p }};
/// Number of actuators: the length of the returned torque, in the order of [`ACTUATOR_NAMES`].
pub const U: usize = {{ u }};
/// Observer state dimension n = n_r + n_ρ: x̂ = (r̂, ρ̂), in the order of [`STATE_NAMES`].
pub const N: usize = {{ n }};
/// Active (controlled) directions n_r on the constraint manifold.
pub const N_ACTIVE: usize = {{ n_r }};
/// Static directions n_ρ (estimated, cancelled by K_ρ, not regulated).
pub const N_STATIC: usize = {{ n_rho }};
/// Configuration dimension n_q of the robot (the length of [`Q0`]).
pub const NQ: usize = {{ nq }};
/// Velocity dimension n_v of the robot (the length of [`V0`]).
pub const NV: usize = {{ nv }};

/// Sensor names, in the order of `y` (the spec's `[[sensor]]` tables).
pub const SENSOR_NAMES: [&str; P] = [{{ sensor_names }}];
/// Actuated coordinates, in the order of the torque (the spec's `actuated`).
pub const ACTUATOR_NAMES: [&str; U] = [{{ input_names }}];
/// Observer states: `r<i>` along the null-space basis N, `rho<i>` along the static basis R.
pub const STATE_NAMES: [&str; N] = [{{ state_names }}];

/// Operating point x₀ = (q₀, v₀): configuration q₀ (URDF units, rad or m; quaternions x, y, z, w).
#[allow(clippy::approx_constant)]
pub const Q0: [{{ real }}; NQ] = {{ q0 }};
/// Operating point x₀ = (q₀, v₀): velocity v₀ (rad/s or m/s).
#[allow(clippy::approx_constant)]
pub const V0: [{{ real }}; NV] = {{ v0 }};
/// The measurement at the operating point (physical units); the observer sees `y − Y_OP`.
/// Joint-coordinate rows are the coefficient times q₀ / v₀; orientation rows are 0 (they are
/// measured relative to the operating posture); angular-rate rows are J_ω(q₀)·v₀.
#[allow(clippy::approx_constant)]
pub const Y_OP: [{{ real }}; P] = {{ y_op }};
/// Operating-point torque u₀ (N·m or N); the controller returns `U0 + K x̂`.
#[allow(clippy::approx_constant)]
pub const U0: [{{ real }}; U] = {{ u0 }};
/// Lower torque bound applied to the output (−effort limit of the URDF, or −∞).
#[allow(clippy::approx_constant)]
pub const TAU_MIN: [{{ real }}; U] = {{ tau_min }};
/// Upper torque bound applied to the output (effort limit of the URDF, or +∞).
#[allow(clippy::approx_constant)]
pub const TAU_MAX: [{{ real }}; U] = {{ tau_max }};

/// State-feedback gain K_r on the active directions (U × N_ACTIVE).
#[allow(clippy::approx_constant)]
pub const K_R: [[{{ real }}; N_ACTIVE]; U] = {{ k_r }};
/// Static-state gain K_ρ = −B⁺A_ρ (U × N_STATIC).
#[allow(clippy::approx_constant)]
pub const K_RHO: [[{{ real }}; N_STATIC]; U] = {{ k_rho }};
/// Continuous observer gain L (N × P).
#[allow(clippy::approx_constant)]
pub const L: [[{{ real }}; P]; N] = {{ l }};
/// The gain applied to x̂: K = [K_r K_ρ] (U × N).
#[allow(clippy::approx_constant)]
pub const GAIN_K: [[{{ real }}; N]; U] = {{ k }};
/// Discrete observer: a predictor on the plant's sampled model (zero-order hold at T),
/// x̂[k+1] = e^{A_c T} x̂[k] + Γ_u u[k] + Γ (y[k] − Y_OP − C E x̂[k]). With u = K x̂ its
/// transition is Φ = OBSERVER_PHI_E + OBSERVER_GAMMA_U · K (N × N).
#[allow(clippy::approx_constant)]
pub const OBSERVER_PHI: [[{{ real }}; N]; N] = {{ phi }};
/// Discrete observer input Γ = ∫₀ᵀ e^{A_c τ} dτ · L (N × P).
#[allow(clippy::approx_constant)]
pub const OBSERVER_GAMMA: [[{{ real }}; P]; N] = {{ gamma_y }};
/// Φ_e = e^{A_c T} − Γ C E: the observer's transition with the torque as an input (N × N).
#[allow(clippy::approx_constant)]
pub const OBSERVER_PHI_E: [[{{ real }}; N]; N] = {{ phi_e }};
/// Γ_u = ∫₀ᵀ e^{A_c τ} dτ · B̄: how the applied torque (minus U0) enters the update (N × U).
#[allow(clippy::approx_constant)]
pub const OBSERVER_GAMMA_U: [[{{ real }}; U]; N] = {{ gamma_u }};

/// Sample rate (Hz): call [`Controller::step`] at exactly this rate.
#[allow(clippy::approx_constant)]
pub const SAMPLE_RATE_HZ: f64 = {{ rate }};
/// Sample period T (s).
#[allow(clippy::approx_constant)]
pub const SAMPLE_PERIOD: f64 = {{ dt }};
/// γ: the H∞ bound the continuous design was certified for (Theorem 1), ‖T_wz‖∞ < γ.
#[allow(clippy::approx_constant)]
pub const GAMMA: f64 = {{ gamma_bound }};
/// ε of the chosen solve.
#[allow(clippy::approx_constant)]
pub const EPSILON: f64 = {{ epsilon }};
/// ‖T_wz‖∞ of the continuous closed loop, verified independently of the SDP.
#[allow(clippy::approx_constant)]
pub const HINF_NORM_CONTINUOUS: f64 = {{ hinf_c }};
/// ‖T_wz‖∞ of the sampled-data loop at [`SAMPLE_RATE_HZ`] (plant by zero-order hold).
#[allow(clippy::approx_constant)]
pub const HINF_NORM_SAMPLED: f64 = {{ hinf_d }};
/// Spectral radius of the sampled-data closed loop (< 1).
#[allow(clippy::approx_constant)]
pub const SPECTRAL_RADIUS_SAMPLED: f64 = {{ radius_d }};
{%- if f32 %}
/// Spectral radius of the sampled-data loop this crate closes: its matrices rounded to f32,
/// re-verified by hinfgen (< 1).
#[allow(clippy::approx_constant)]
pub const SPECTRAL_RADIUS_SAMPLED_F32: f64 = {{ radius_f32 }};
/// ‖T_wz‖∞ of the sampled-data loop with the matrices rounded to f32.
#[allow(clippy::approx_constant)]
pub const HINF_NORM_SAMPLED_F32: f64 = {{ hinf_f32 }};
{%- endif %}

/// Why a step was refused. The controller state is unchanged when a step fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum StepError {
    /// `y[index]` is NaN or infinite.
    NonFinite {
        /// The offending entry (see [`SENSOR_NAMES`]).
        index: usize,
    },
    /// The update would leave the observer state non-finite (overflow).
    Diverged,
}

impl core::fmt::Display for StepError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StepError::NonFinite { index } => write!(
                f,
                "measurement {} (`{}`) is not finite",
                index, SENSOR_NAMES[*index]
            ),
            StepError::Diverged => f.write_str("the observer state would overflow"),
        }
    }
}

/// The discrete observer-based controller. One [`Controller::step`] per sample:
/// first the torque from the current estimate, `τ[k] = U0 + K x̂[k]`{% if saturate %} (clamped to
/// [`TAU_MIN`], [`TAU_MAX`]), then the update with the torque as applied,
/// `x̂[k+1] = Φ_e x̂[k] + Γ_u (τ[k] − U0) + Γ (y[k] − Y_OP)`: a clamped torque does not
/// corrupt the estimate (the estimation error does not depend on the torque){% else %}, then
/// the update `x̂[k+1] = Φ x̂[k] + Γ (y[k] − Y_OP)`{% endif %}.
///
/// `#[repr(C)]`: the C ABI's caller-owned struct (feature `capi`) has this layout.
#[derive(Debug, Clone, PartialEq)]
#[repr(C)]
pub struct Controller {
    x: [{{ real }}; N],
}

impl Default for Controller {
    fn default() -> Self {
        Self::new()
    }
}

impl Controller {
    /// A controller at the operating point (x̂ = 0).
    pub const fn new() -> Self {
        Controller { x: [0.0; N] }
    }

    /// Back to the operating point (x̂ = 0).
    pub fn reset(&mut self) {
        self.x = [0.0; N];
    }

    /// The observer state x̂ = (r̂, ρ̂).
    pub fn state(&self) -> &[{{ real }}; N] {
        &self.x
    }

    /// One sample: `y` is the physical measurement (units of the spec's sensors), the result
    /// the torque for the actuators in [`ACTUATOR_NAMES`] (N·m or N), to be held until the
    /// next sample. A non-finite `y` is refused and leaves the state untouched.
    ///
    /// # Errors
    /// [`StepError::NonFinite`] for a NaN or infinite measurement, [`StepError::Diverged`]
    /// if the state update overflows.
    pub fn step(&mut self, y: &[{{ real }}; P]) -> Result<[{{ real }}; U], StepError> {
        let mut dy = [0.0; P];
        for (i, ((d, &yi), &yo)) in dy.iter_mut().zip(y.iter()).zip(Y_OP.iter()).enumerate() {
            if !yi.is_finite() {
                return Err(StepError::NonFinite { index: i });
            }
            *d = yi - yo;
        }
        let mut tau = [0.0; U];
        for (j, t) in tau.iter_mut().enumerate() {
            *t = (U0[j] + dot(&GAIN_K[j], &self.x)){% if saturate %}.clamp(TAU_MIN[j], TAU_MAX[j]){% endif %};
        }
        let mut next = [0.0; N];
{%- if saturate %}
        let mut du = [0.0; U];
        for (d, (&t, &u0)) in du.iter_mut().zip(tau.iter().zip(U0.iter())) {
            *d = t - u0;
        }
        for (i, x) in next.iter_mut().enumerate() {
            *x = dot(&OBSERVER_PHI_E[i], &self.x)
                + dot(&OBSERVER_GAMMA_U[i], &du)
                + dot(&OBSERVER_GAMMA[i], &dy);
        }
{%- else %}
        for (i, x) in next.iter_mut().enumerate() {
            *x = dot(&OBSERVER_PHI[i], &self.x) + dot(&OBSERVER_GAMMA[i], &dy);
        }
{%- endif %}
        if next.iter().any(|x| !x.is_finite()) {
            return Err(StepError::Diverged);
        }
        self.x = next;
        Ok(tau)
    }
}

/// Σ a[i]·b[i] as a left fold from 0 in index order (hinfgen's reference uses the same order).
#[inline(always)]
fn dot<const M: usize>(a: &[{{ real }}; M], b: &[{{ real }}; M]) -> {{ real }} {
    a.iter().zip(b.iter()).fold(0.0, |acc, (x, y)| acc + x * y)
}
