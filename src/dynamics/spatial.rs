//! Spatial (6-D) motion, force and inertia, Featherstone style, with Pinocchio's
//! ordering: linear part first, angular part second.
//!
//! Every spatial quantity in this stage is expressed **at the world origin in world
//! axes** (Pinocchio's `WORLD` convention): a motion `(v, ω)` means the body's angular
//! velocity ω and the velocity v of the (possibly imaginary) body point that coincides
//! with the world origin; a force `(f, n)` means the resultant f and the moment n about
//! the world origin. Units: m/s and rad/s for motions (m/s², rad/s² for accelerations),
//! N and N·m for forces.

use nalgebra::{Isometry3, Matrix3, Matrix6, Vector3, Vector6};

/// A spatial motion vector (velocity or acceleration), linear part first.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Linear part: velocity (or acceleration) of the body point at the reference origin.
    pub lin: Vector3<f64>,
    /// Angular part: angular velocity (or acceleration).
    pub ang: Vector3<f64>,
}

/// A spatial force vector, resultant first.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// Resultant force (N).
    pub lin: Vector3<f64>,
    /// Moment about the reference origin (N·m).
    pub ang: Vector3<f64>,
}

impl Motion {
    /// The zero motion.
    pub fn zero() -> Motion {
        Motion::default()
    }

    /// Builds a motion from its linear and angular parts.
    pub fn new(lin: Vector3<f64>, ang: Vector3<f64>) -> Motion {
        Motion { lin, ang }
    }

    /// The motion as a 6-vector `(lin, ang)`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.lin.x, self.lin.y, self.lin.z, self.ang.x, self.ang.y, self.ang.z,
        )
    }

    /// Scales both parts by `s`.
    pub fn scale(&self, s: f64) -> Motion {
        Motion::new(self.lin * s, self.ang * s)
    }

    /// Component-wise sum.
    pub fn add(&self, o: &Motion) -> Motion {
        Motion::new(self.lin + o.lin, self.ang + o.ang)
    }

    /// In-place `self += o · s`.
    pub fn add_scaled(&mut self, o: &Motion, s: f64) {
        self.lin += o.lin * s;
        self.ang += o.ang * s;
    }

    /// Spatial cross product of motions `self × m` (the derivative of `m` when it is
    /// carried by a body moving with velocity `self`).
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion::new(
            self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
            self.ang.cross(&m.ang),
        )
    }

    /// Spatial cross product with a force `self ×* f`.
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            lin: self.ang.cross(&f.lin),
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
        }
    }

    /// Power pairing `self · f` (W when a velocity meets a force).
    pub fn dot(&self, f: &Force) -> f64 {
        self.lin.dot(&f.lin) + self.ang.dot(&f.ang)
    }

    /// Linear velocity (or, for an acceleration, the linear spatial acceleration) of the
    /// body point currently at `p` (reference axes): `lin + ang × p`.
    pub fn point_linear(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.lin + self.ang.cross(p)
    }

    /// Re-expresses a motion given in a frame `m` (at its origin, in its axes) in the
    /// frame that `m` is placed in.
    pub fn transformed(&self, m: &Isometry3<f64>) -> Motion {
        let ang = m.rotation * self.ang;
        let lin = m.rotation * self.lin + m.translation.vector.cross(&ang);
        Motion::new(lin, ang)
    }
}

impl Force {
    /// The zero force.
    pub fn zero() -> Force {
        Force::default()
    }

    /// Builds a force from a 6-vector `(f, n)`.
    pub fn from_vector(x: &Vector6<f64>) -> Force {
        Force {
            lin: Vector3::new(x[0], x[1], x[2]),
            ang: Vector3::new(x[3], x[4], x[5]),
        }
    }

    /// Component-wise sum.
    pub fn add(&self, o: &Force) -> Force {
        Force {
            lin: self.lin + o.lin,
            ang: self.ang + o.ang,
        }
    }
}

/// Skew-symmetric matrix `[c]×` with `[c]× x = c × x`.
pub fn skew(c: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -c.z, c.y, c.z, 0.0, -c.x, -c.y, c.x, 0.0)
}

/// The 6×6 spatial inertia (ordering `(lin, ang)`, about the reference origin) of a rigid
/// body of mass `m` (kg) with centre of mass `c` (m) and rotational inertia `ic` about the
/// centre of mass (kg·m²), all in the reference axes. Maps a motion to the momentum
/// `(m (v − c × ω), I_c ω + m c × (v − c × ω))`. Symmetric positive semi-definite when
/// `m ≥ 0` and `ic` is.
pub fn spatial_inertia(m: f64, c: &Vector3<f64>, ic: &Matrix3<f64>) -> Matrix6<f64> {
    let cx = skew(c);
    let mcx = cx * m;
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0)
        .copy_from(&(Matrix3::identity() * m));
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-mcx));
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&mcx);
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(ic - mcx * cx));
    out
}

/// `I · m` for a 6×6 spatial inertia and a motion: the momentum (or inertial force).
pub fn inertia_times(i: &Matrix6<f64>, m: &Motion) -> Force {
    Force::from_vector(&(i * m.to_vector()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_matches_momentum_formula() {
        let c = Vector3::new(0.3, -0.2, 0.5);
        let ic = Matrix3::new(2.0, 0.1, 0.0, 0.1, 3.0, 0.2, 0.0, 0.2, 4.0);
        let m = 1.7;
        let v = Motion::new(Vector3::new(1.0, 2.0, -1.0), Vector3::new(0.5, -0.3, 0.2));
        let h = inertia_times(&spatial_inertia(m, &c, &ic), &v);
        let vc = v.lin - c.cross(&v.ang);
        assert!((h.lin - vc * m).norm() < 1e-14);
        assert!((h.ang - (ic * v.ang + c.cross(&(vc * m)))).norm() < 1e-14);
    }

    #[test]
    fn cross_products_are_dual() {
        // (v × m) · f = −m · (v ×* f)
        let v = Motion::new(Vector3::new(1.0, 2.0, -1.0), Vector3::new(0.5, -0.3, 0.2));
        let m = Motion::new(Vector3::new(-0.4, 0.1, 0.9), Vector3::new(0.2, 0.7, -0.6));
        let f = Force {
            lin: Vector3::new(0.3, -1.1, 0.4),
            ang: Vector3::new(2.0, 0.5, -0.8),
        };
        let lhs = v.cross(&m).dot(&f);
        let rhs = -m.dot(&v.cross_force(&f));
        assert!((lhs - rhs).abs() < 1e-14);
    }
}
