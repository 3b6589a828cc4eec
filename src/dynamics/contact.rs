//! Ground contacts read from the plant's multipliers: a foot held by pin or weld rows is
//! on the floor only while the force those rows apply is one the floor can give.
//!
//! With H q̈ = … + Jᵀλ, the multiplier of a point row along world axis i is the world
//! force along i on the foot at the point; those of a weld's rotation rows give the moment
//! about the point, m = A(M)ᵀ λ_rot (the rows are ∂e/∂q = A(M)·J_ω, see
//! [`super::robot`]). From the wrench (f, m) at the point p, with n the ground's normal:
//!
//! * normal force f_n = f·n, tangential force f_t = f − f_n n;
//! * the centre of pressure, where the tangential moment vanishes, on the plane through
//!   p normal to n: r = n × m / f_n from p (so that m_t = f_n r × n);
//! * the torsion about it, τ = m·n − (r × f)·n.
//!
//! The floor can give that wrench when f_n > 0 (else the foot lifts off), |f_t| ≤ μ f_n
//! and |τ| ≤ μ f_n ρ (else it slips; ρ the sole's mean radius) and the centre of pressure
//! is on the sole (else the foot tips about its edge).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::spec::Sole;

/// How a ground contact fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ViolationKind {
    /// The normal force is not positive: the foot would have to pull on the floor.
    LiftOff,
    /// The tangential force (or the torsion) exceeds what friction gives.
    Slip,
    /// The centre of pressure left the sole: the foot rotates about its edge.
    Tip,
}

crate::names::serde_names!(ViolationKind);

/// One ground contact of a plant: its rows and what the floor allows.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundPoint {
    /// The constraint's name.
    pub name: String,
    /// Friction coefficient μ.
    pub friction: f64,
    /// Unit normal of the ground (world, out of the ground).
    pub normal: Vector3<f64>,
    /// The frame the foot is on.
    pub frame: usize,
    /// The held point in the frame's axes (m).
    pub point: Vector3<f64>,
    /// The support rectangle (welds that hold a tilt).
    pub sole: Option<Sole>,
    /// [`Sole::torsion_radius`] of `sole` (0 without one), computed once: the check runs
    /// at every sample of every run.
    pub torsion_radius: f64,
    /// The plant row holding each world axis of the point's position, if any.
    pub force_rows: [Option<usize>; 3],
    /// The plant row holding the rotation about each world axis, if any.
    pub moment_rows: [Option<usize>; 3],
    /// The reference orientation R₀ of those rows.
    pub reference: Matrix3<f64>,
}

/// The wrench a ground contact applies at one instant, and its margins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactState {
    /// The force at the held point (world axes, N).
    pub force: Vector3<f64>,
    /// Normal force f_n (N; positive pushes the foot up).
    pub normal: f64,
    /// |f_t| (N).
    pub tangential: f64,
    /// |f_t| / f_n (+∞ when f_n ≤ 0).
    pub friction_ratio: f64,
    /// Torsion about the centre of pressure (N·m).
    pub torsion: f64,
    /// Signed distance of the centre of pressure from the sole's nearest edge (m,
    /// positive inside; `None` for a point foot, −∞ when f_n ≤ 0).
    pub cop_margin: Option<f64>,
    /// The first way the floor cannot give this wrench (lift-off, then tip, then slip).
    pub violation: Option<ViolationKind>,
}

impl GroundPoint {
    /// The state of this contact for the plant's per-row multipliers `lambda` at a
    /// configuration where the frame is at `rotation` (world). The sole is measured from the
    /// held point along the frame's x and y axes laid flat on the ground (x: the frame's x
    /// axis projected on the ground plane; y = n × x), so a foot frame that is tilted (a
    /// shank-fixed frame with the knee bent) still has its sole on the floor.
    pub fn state(&self, lambda: &[f64], rotation: &Matrix3<f64>) -> ContactState {
        let n = self.normal;
        let (f, m) = self.wrench(lambda, rotation);
        let fnorm = f.dot(&n);
        let ft = f - n * fnorm;
        let tangential = ft.norm();
        let friction_ratio = if fnorm > 0.0 {
            tangential / fnorm
        } else {
            f64::INFINITY
        };
        let (r, torsion) = if fnorm > 0.0 {
            let r = n.cross(&m) / fnorm;
            (r, m.dot(&n) - r.cross(&f).dot(&n))
        } else {
            (Vector3::zeros(), m.dot(&n))
        };
        let cop_margin = self.sole.map(|s| {
            if fnorm > 0.0 {
                let (ex, ey) = ground_axes(rotation, &n);
                s.margin(r.dot(&ex), r.dot(&ey))
            } else {
                f64::NEG_INFINITY
            }
        });
        let torsion_limit = self
            .sole
            .map_or(0.0, |_| self.friction * fnorm * self.torsion_radius);
        let violation = if fnorm <= 0.0 {
            Some(ViolationKind::LiftOff)
        } else if cop_margin.is_some_and(|c| c < 0.0) {
            Some(ViolationKind::Tip)
        } else if tangential > self.friction * fnorm
            || torsion.abs() > torsion_limit + 1e-12 * fnorm
        {
            Some(ViolationKind::Slip)
        } else {
            None
        };
        ContactState {
            force: f,
            normal: fnorm,
            tangential,
            friction_ratio,
            torsion,
            cop_margin,
            violation,
        }
    }
}

impl GroundPoint {
    /// The wrench (f, m) the floor applies at the held point (world axes; N, N·m) for the
    /// plant's per-row multipliers `lambda`, the frame at `rotation`: f from the point rows,
    /// m = A(M)ᵀ λ_rot from the rotation rows (zero for what no row holds).
    pub fn wrench(&self, lambda: &[f64], rotation: &Matrix3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        let pick = |rows: &[Option<usize>; 3]| {
            Vector3::from_fn(|i, _| rows[i].and_then(|r| lambda.get(r).copied()).unwrap_or(0.0))
        };
        let f = pick(&self.force_rows);
        let lambda_rot = pick(&self.moment_rows);
        let m = super::orientation_rate_map(&(rotation * self.reference.transpose())).transpose()
            * lambda_rot;
        (f, m)
    }

    /// The sole's axes on the floor at `rotation` (see [`GroundPoint::state`]): (e_x, e_y)
    /// with (e_x, e_y, n) right-handed.
    pub fn floor_axes(&self, rotation: &Matrix3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        ground_axes(rotation, &self.normal)
    }
}

/// The frame's x axis projected on the ground plane (its y axis when x is along the
/// normal), and n × that: the sole's axes on the floor.
fn ground_axes(rotation: &Matrix3<f64>, n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let flat = |a: Vector3<f64>| a - n * a.dot(n);
    let x = flat(rotation.column(0).into_owned());
    let x = if x.norm() > 1e-6 {
        x.normalize()
    } else {
        flat(rotation.column(1).into_owned()).normalize()
    };
    (x, n.cross(&x))
}

/// A foot at the origin of frame 0 on a level floor, rows 0–2 its force and 3–5 its
/// moment, μ = 0.5: the unit tests' contact.
#[cfg(test)]
pub(crate) fn test_point(sole: Option<Sole>) -> GroundPoint {
    GroundPoint {
        name: "foot".into(),
        friction: 0.5,
        normal: Vector3::z(),
        frame: 0,
        point: Vector3::zeros(),
        sole,
        torsion_radius: sole.map_or(0.0, |s| s.torsion_radius()),
        force_rows: [Some(0), Some(1), Some(2)],
        moment_rows: [Some(3), Some(4), Some(5)],
        reference: Matrix3::identity(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(sole: Option<Sole>) -> GroundPoint {
        test_point(sole)
    }

    /// A foot on a sole 0.1 m long (x) and 0.04 m wide (y), centred on the point.
    fn long_sole() -> GroundPoint {
        point(Some(Sole {
            x: [-0.05, 0.05],
            y: [-0.02, 0.02],
        }))
    }

    #[test]
    fn a_point_foot_lifts_and_slips_where_coulomb_says() {
        let g = point(None);
        let rot = Matrix3::identity();
        let s = g.state(&[3.0, 4.0, 20.0, 0.0, 0.0, 0.0], &rot);
        assert_eq!(
            (s.normal, s.tangential, s.friction_ratio),
            (20.0, 5.0, 0.25)
        );
        assert_eq!(s.violation, None);
        let s = g.state(&[6.0, 8.0, 19.9, 0.0, 0.0, 0.0], &rot);
        assert_eq!(s.violation, Some(ViolationKind::Slip));
        let s = g.state(&[0.0, 0.0, -1.0, 0.0, 0.0, 0.0], &rot);
        assert_eq!(s.violation, Some(ViolationKind::LiftOff));
        assert!(s.friction_ratio.is_infinite());
    }

    #[test]
    fn the_centre_of_pressure_balances_the_moment() {
        // 10 N down on a sole 0.1 m long; a moment of 0.3 N·m about y puts the centre of
        // pressure 3 cm behind the point (m_y = z·f_x − x·f_z = −x·10 → x = −0.03).
        let g = long_sole();
        let rot = Matrix3::identity();
        let s = g.state(&[0.0, 0.0, 10.0, 0.0, 0.3, 0.0], &rot);
        assert!((s.cop_margin.unwrap() - 0.02).abs() < 1e-12, "{s:?}");
        assert_eq!(s.violation, None);
        // past the heel: 0.6 N·m → x = −0.06, 1 cm beyond the edge
        let s = g.state(&[0.0, 0.0, 10.0, 0.0, 0.6, 0.0], &rot);
        assert!((s.cop_margin.unwrap() + 0.01).abs() < 1e-12);
        assert_eq!(s.violation, Some(ViolationKind::Tip));
    }

    #[test]
    fn a_tilted_foot_frame_measures_its_sole_on_the_floor() {
        // the frame pitched by 0.36 rad (a shank-fixed foot frame, knee bent): the centre of
        // pressure 3 cm behind the point along the floor is still 3 cm behind, not 2.8
        let g = long_sole();
        let rot = *nalgebra::Rotation3::from_axis_angle(&Vector3::y_axis(), -0.36).matrix();
        // the moment rows are at R₀ = rot, so A(M) = I and m = λ_rot
        let g = GroundPoint {
            reference: rot,
            ..g
        };
        let s = g.state(&[0.0, 0.0, 10.0, 0.0, 0.3, 0.0], &rot);
        assert!((s.cop_margin.unwrap() - 0.02).abs() < 1e-12, "{s:?}");
    }

    #[test]
    fn torsion_beyond_the_sole_s_friction_is_a_slip() {
        let sole = Sole {
            x: [-0.05, 0.05],
            y: [-0.05, 0.05],
        };
        // mean distance from the centre of a square of side a: a·(√2 + ln(1 + √2))/6
        let closed = 0.1 * (2f64.sqrt() + (1.0 + 2f64.sqrt()).ln()) / 6.0;
        assert!((sole.torsion_radius() - closed).abs() < 1e-3 * closed);
        let g = point(Some(sole));
        let limit = 0.5 * 10.0 * sole.torsion_radius();
        let rot = Matrix3::identity();
        let under = g.state(&[0.0, 0.0, 10.0, 0.0, 0.0, 0.99 * limit], &rot);
        let over = g.state(&[0.0, 0.0, 10.0, 0.0, 0.0, 1.01 * limit], &rot);
        assert_eq!(under.violation, None);
        assert_eq!(over.violation, Some(ViolationKind::Slip));
    }
}
