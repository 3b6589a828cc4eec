//! PBH stabilizability / detectability on textbook pairs.

use hinfgen::analysis::{detectability, stabilizability, PbhOptions, PbhRegion};
use nalgebra::DMatrix;

fn dm(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

fn all() -> PbhOptions {
    PbhOptions {
        region: PbhRegion::All,
        ..PbhOptions::default()
    }
}

/// ‖(I − P_S) v‖ for every column v of `dirs`, S = span(`basis`) (orthonormalised here).
fn outside(dirs: &DMatrix<f64>, basis: &DMatrix<f64>) -> f64 {
    let q = basis.clone().qr().q();
    let proj = &q * (q.transpose() * dirs);
    (dirs - proj).norm()
}

#[test]
fn uncontrollable_unstable_mode() {
    let a = dm(2, 2, &[-1.0, 0.0, 0.0, 2.0]);
    let b = dm(2, 1, &[1.0, 0.0]);
    let r = stabilizability(&a, &b, &PbhOptions::default()).unwrap();
    assert!(!r.is_ok());
    assert_eq!(r.defects.len(), 1);
    let d = &r.defects[0];
    assert!((d.eigenvalue.re - 2.0).abs() < 1e-12 && d.eigenvalue.im == 0.0);
    assert_eq!(d.deficiency, 1);
    assert_eq!(d.directions.ncols(), 1);
    assert!(d.directions[(0, 0)].abs() < 1e-12 && (d.directions[(1, 0)].abs() - 1.0).abs() < 1e-12);
    // stable uncontrollable mode: stabilizable, but not controllable
    let a2 = dm(2, 2, &[1.0, 0.0, 0.0, -2.0]);
    assert!(stabilizability(&a2, &b, &PbhOptions::default())
        .unwrap()
        .is_ok());
    let r = stabilizability(&a2, &b, &all()).unwrap();
    assert_eq!(r.defects.len(), 1);
    assert!((r.defects[0].eigenvalue.re + 2.0).abs() < 1e-12);
    // controllable pair
    let a3 = dm(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b3 = dm(2, 1, &[0.0, 1.0]);
    let r = stabilizability(&a3, &b3, &all()).unwrap();
    assert!(r.is_ok(), "{r:?}");
    // left direction is a functional: A = 0, B = [1; 1] → u = (1, −1)/√2
    let r = stabilizability(&DMatrix::zeros(2, 2), &dm(2, 1, &[1.0, 1.0]), &all()).unwrap();
    assert_eq!(r.defects.len(), 1);
    let u = r.defects[0].directions.column(0).into_owned();
    assert!((u[0] + u[1]).abs() < 1e-12 && (u[0].abs() - 0.5f64.sqrt()).abs() < 1e-12);
}

#[test]
fn double_integrator_velocity_only_is_undetectable() {
    // the paper's trap in miniature: position integrates velocity, only velocity is sensed
    let a = dm(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let r = detectability(&a, &dm(1, 2, &[0.0, 1.0]), &PbhOptions::default()).unwrap();
    assert!(!r.is_ok());
    assert_eq!(r.defects.len(), 1, "{r:?}");
    let d = &r.defects[0];
    assert!(d.eigenvalue.norm() < 1e-12);
    assert_eq!(d.directions.ncols(), 1);
    assert!((d.directions[(0, 0)].abs() - 1.0).abs() < 1e-12);
    // position sensed: observable
    assert!(detectability(&a, &dm(1, 2, &[1.0, 0.0]), &all())
        .unwrap()
        .is_ok());
}

#[test]
fn hidden_oscillator_complex_pair() {
    // blkdiag(oscillator ω = 2, −1); C sees only the third state. Then a random similarity.
    let a0 = dm(3, 3, &[0.0, 1.0, 0.0, -4.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
    let c0 = dm(1, 3, &[0.0, 0.0, 1.0]);
    let t = dm(3, 3, &[1.0, 0.3, -0.2, 0.5, 2.0, 0.1, -0.4, 0.7, 1.5]);
    let ti = t.clone().try_inverse().unwrap();
    let a = &t * &a0 * &ti;
    let c = &c0 * &ti;
    let r = detectability(&a, &c, &PbhOptions::default()).unwrap();
    assert_eq!(r.defects.len(), 1, "{r:?}");
    let d = &r.defects[0];
    assert!((d.eigenvalue.im - 2.0).abs() < 1e-10 && d.eigenvalue.re.abs() < 1e-10);
    assert_eq!(d.deficiency, 1);
    assert_eq!(d.directions.ncols(), 2, "real and imaginary parts");
    // directions = T·span(e1, e2)
    let expected = t.columns(0, 2).into_owned();
    let off = outside(&d.directions, &expected);
    println!("hidden oscillator: distance of directions from T·span(e1,e2) = {off:.2e}, σmin/σ1 = {:.2e}", d.relative_sigma_min);
    assert!(off < 1e-10);
    // dual: the same pair is uncontrollable from B = Cᵀ-like input into the third state only
    let b0 = dm(3, 1, &[0.0, 0.0, 1.0]);
    let r = stabilizability(&a0, &b0, &PbhOptions::default()).unwrap();
    assert_eq!(r.defects.len(), 1);
    assert_eq!(r.defects[0].directions.ncols(), 2);
}

#[test]
fn discrete_region_and_options() {
    // discrete: eigenvalue 1.0 (integrator) unobservable → not detectable; 0.5 would be fine
    let a = dm(2, 2, &[1.0, 0.0, 0.0, 0.5]);
    let c = dm(1, 2, &[0.0, 1.0]);
    let o = PbhOptions {
        region: PbhRegion::DiscreteUnstable { margin: 1e-9 },
        ..PbhOptions::default()
    };
    let r = detectability(&a, &c, &o).unwrap();
    assert_eq!(r.defects.len(), 1);
    let c2 = dm(1, 2, &[1.0, 0.0]);
    assert!(detectability(&a, &c2, &o).unwrap().is_ok());
    let bad = PbhOptions {
        rank_tol: -1.0,
        ..PbhOptions::default()
    };
    assert!(detectability(&a, &c, &bad).is_err());
    assert!(detectability(&a, &dm(1, 3, &[0.0; 3]), &o).is_err());
}
