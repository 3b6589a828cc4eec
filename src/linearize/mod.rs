//! Stage `linearize`: the orthogonal decomposition into active and static states and the
//! linear model on the tangent space of the constraint manifold (docs/method.md §2–§3).

pub mod contact_forces;
pub mod decompose;
pub mod equilibrium;
pub mod error;
pub mod exact;
pub mod findings;
pub mod internal_forces;
pub mod loads;
pub mod pipeline;
pub mod reduce;
pub mod scheme;

pub use crate::analysis::LinearModel;
pub use crate::dynamics::ConstrainedPlant;
pub use decompose::{decompose, Decomposition, StaticModel};
pub use equilibrium::{ContactChoice, Holding, StandingChoice, StandingForces};
pub use error::LinearizeError;
pub use findings::Checks;
pub use pipeline::{linearize, Linearization, LinearizeOptions, Unreduced};
pub use scheme::{Method, OperatingPoint};

#[cfg(test)]
mod toy_tests {
    //! Two point masses on a line held at a fixed distance (x₂ − x₁ = ℓ), force u on the
    //! first, w on the second, viscous damping d on both: the closed form is known.
    use super::*;
    use nalgebra::{DMatrix, DVector};

    struct Dumbbell {
        m1: f64,
        m2: f64,
        d: f64,
        /// A constant load (N) on the pair, as gravity would be.
        load: f64,
    }

    impl ConstrainedPlant for Dumbbell {
        fn nv(&self) -> usize {
            2
        }
        fn nu(&self) -> usize {
            1
        }
        fn nw(&self) -> usize {
            1
        }
        fn nc(&self) -> usize {
            1
        }
        fn integrate(&self, q: &DVector<f64>, dq: &DVector<f64>) -> DVector<f64> {
            q + dq
        }
        fn constraint(&self, q: &DVector<f64>) -> DVector<f64> {
            DVector::from_element(1, q[1] - q[0] - 1.0)
        }
        fn constraint_jacobian(&self, _q: &DVector<f64>) -> DMatrix<f64> {
            DMatrix::from_row_slice(1, 2, &[-1.0, 1.0])
        }
        fn constraint_jdot_v(&self, _q: &DVector<f64>, _v: &DVector<f64>) -> DVector<f64> {
            DVector::zeros(1)
        }
        fn acceleration(
            &self,
            _q: &DVector<f64>,
            v: &DVector<f64>,
            u: &DVector<f64>,
            w: &DVector<f64>,
        ) -> Result<DVector<f64>, crate::dynamics::DynamicsError> {
            let m = self.m1 + self.m2;
            let a = (u[0] + w[0] - self.d * (v[0] + v[1])) / m;
            Ok(DVector::from_element(2, a - self.load / m))
        }
    }

    #[test]
    fn dumbbell_matches_closed_form() {
        let p = Dumbbell {
            m1: 1.5,
            m2: 2.5,
            d: 0.3,
            load: 0.0,
        };
        let j = p.constraint_jacobian(&DVector::zeros(2));
        let dec = decompose(&j, &DMatrix::zeros(1, 2), StaticModel::Position, None);
        assert_eq!(dec.rank_j, 1);
        let op = OperatingPoint {
            q: DVector::from_vec(vec![0.0, 1.0]),
            v: DVector::zeros(2),
            u: DVector::zeros(1),
        };
        let m = p.m1 + p.m2;
        let s2 = 2f64.sqrt();
        for (method, tol) in [(Method::Central, 1e-9), (Method::Paper, 1e-6)] {
            let lin = scheme::project(&p, &op, &dec.null_basis, &dec.static_basis, method).unwrap();
            let a_r = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -2.0 * p.d / m]);
            assert!((&lin.a_r - a_r).abs().max() < tol, "{:?}", lin.a_r);
            let b = DMatrix::from_row_slice(2, 1, &[0.0, s2 / m]);
            assert!((&lin.b - &b).abs().max() < tol);
            assert!((&lin.d1 - &b).abs().max() < tol);
            assert!(lin.a_rho.abs().max() < tol);
        }
    }

    #[test]
    fn equilibrium_input_cancels_a_constant_load() {
        let p = Dumbbell {
            m1: 1.0,
            m2: 1.0,
            d: 0.0,
            load: 7.0,
        };
        let dec = decompose(
            &p.constraint_jacobian(&DVector::zeros(2)),
            &DMatrix::zeros(1, 2),
            StaticModel::Position,
            None,
        );
        let mut op = OperatingPoint {
            q: DVector::from_vec(vec![0.0, 1.0]),
            v: DVector::zeros(2),
            u: DVector::zeros(1),
        };
        op.u = scheme::equilibrium_input(&p, &op, &dec.null_basis).unwrap();
        assert!((op.u[0] - 7.0).abs() < 1e-8);
        assert!(scheme::drift(&p, &op, &dec.null_basis).unwrap().norm() < 1e-9);
    }
}
