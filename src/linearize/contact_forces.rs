//! The ground contacts' forces, linear in the state, the torque and the push at the
//! operating point: what `[output] contact` adds to z and what the certified contact
//! margin is measured on (docs/method.md §1d).
//!
//! For each ground contact the floor's wrench at the held point gives, in the floor's
//! axes at q₀ (e_x, e_y, n), the quantities s = (f·e_x, f·e_y, f·n) and, for a sole, the
//! centre of pressure (r·e_x, r·e_y) with r = n × m / f_n. At fixed (q, v) the KKT solve is
//! linear in u and w, so ∂s/∂u and ∂s/∂w are differences of two solves, exact to rounding;
//! ∂s/∂(δq, v) are central differences (step 1e-6, as the linearization's own).

use nalgebra::{DMatrix, DVector, Vector3};
use serde::{Deserialize, Serialize};

use super::error::LinearizeError;
use crate::dynamics::{ConstrainedPlant, ContactWrench, RobotPlant};
use crate::spec::Sole;

/// Faces of the inner polygon of a three-dimensional friction cone.
pub const CONE_FACES: usize = 8;

/// Which margin of a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MarginKind {
    /// f_n > 0: the foot does not lift off.
    Normal,
    /// Inside the (inner) friction cone: the foot does not slip.
    Friction,
    /// The centre of pressure inside the sole: the foot does not tip.
    CentreOfPressure,
}

crate::names::serde_names!(MarginKind);

/// One linear margin g = g₀ + aᵀ δs of one contact.
#[derive(Debug, Clone, PartialEq)]
pub struct Margin {
    /// Index of the contact.
    pub contact: usize,
    /// What it keeps.
    pub kind: MarginKind,
    /// g₀ (N, or m for the centre of pressure).
    pub standing: f64,
    /// a (length of the contact's s).
    pub a: DVector<f64>,
}

/// The linear margins of every contact: the normal force, the faces of an inner polygon
/// of `cone_faces` faces of the friction cone (two, exact, for a planar contact), and for a
/// sole the centre of pressure's distance to each of its edges.
pub fn margins(contacts: &[ContactForces], cone_faces: usize) -> Vec<Margin> {
    let mut out = Vec::new();
    for (i, c) in contacts.iter().enumerate() {
        let k = c.standing.len();
        let unit = |j: usize, x: f64| {
            let mut a = DVector::zeros(k);
            a[j] = x;
            a
        };
        let n = ContactForces::NORMAL;
        out.push(Margin {
            contact: i,
            kind: MarginKind::Normal,
            standing: c.normal(),
            a: unit(n, 1.0),
        });
        // Planar: nothing moves f_y and it is zero at rest, so the cone is the two faces
        // ±f_x ≤ μ f_n, exactly.
        let planar = c.standing[1] == 0.0
            && c.d_state.row(1).amax() == 0.0
            && c.d_input.row(1).amax() == 0.0
            && c.d_push.row(1).amax() == 0.0;
        let faces: Vec<(f64, f64, f64)> = if planar {
            vec![(1.0, 0.0, 1.0), (-1.0, 0.0, 1.0)]
        } else {
            let shrink = (std::f64::consts::PI / cone_faces as f64).cos();
            (0..cone_faces)
                .map(|f| {
                    let th = 2.0 * std::f64::consts::PI * f as f64 / cone_faces as f64;
                    (th.cos(), th.sin(), shrink)
                })
                .collect()
        };
        for (cx, cy, shrink) in faces {
            let mut a = unit(n, c.friction * shrink);
            a[0] = -cx;
            a[1] = -cy;
            out.push(Margin {
                contact: i,
                kind: MarginKind::Friction,
                standing: a.dot(&c.standing),
                a,
            });
        }
        if let Some(s) = c.sole {
            for (j, lo, hi) in [(3, s.x[0], s.x[1]), (4, s.y[0], s.y[1])] {
                out.push(Margin {
                    contact: i,
                    kind: MarginKind::CentreOfPressure,
                    standing: hi - c.standing[j],
                    a: unit(j, -1.0),
                });
                out.push(Margin {
                    contact: i,
                    kind: MarginKind::CentreOfPressure,
                    standing: c.standing[j] - lo,
                    a: unit(j, 1.0),
                });
            }
        }
    }
    out
}

/// Step of the central differences in (δq, v).
const STATE_STEP: f64 = 1e-6;

/// One ground contact's force quantities at the operating point and their Jacobians.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactForces {
    /// The constraint's name.
    pub name: String,
    /// μ.
    pub friction: f64,
    /// The sole, for a weld that holds a tilt.
    pub sole: Option<Sole>,
    /// Standing values s₀ at (q₀, v₀, u₀, w = 0): f_x, f_y, f_n (N) in the floor's axes,
    /// then for a sole the centre of pressure (r_x, r_y) (m).
    pub standing: DVector<f64>,
    /// ∂s/∂(δq, v) (k × 2n_v).
    pub d_state: DMatrix<f64>,
    /// ∂s/∂u (k × n_u).
    pub d_input: DMatrix<f64>,
    /// ∂s/∂w (k × n_w).
    pub d_push: DMatrix<f64>,
}

impl ContactForces {
    /// Index of f_n in s.
    pub const NORMAL: usize = 2;

    /// The standing normal force f_n₀ (N).
    pub fn normal(&self) -> f64 {
        self.standing[Self::NORMAL]
    }

    /// The standing tangential force ‖f_t₀‖ (N).
    pub fn tangential(&self) -> f64 {
        self.standing[0].hypot(self.standing[1])
    }

    /// The standing friction margin μ f_n₀ − ‖f_t₀‖ (N).
    pub fn friction_margin(&self) -> f64 {
        self.friction * self.normal() - self.tangential()
    }

    /// The standing centre of pressure's distance to the nearer edge along the sole's x
    /// and y axes (m), for a sole.
    pub fn cop_margins(&self) -> Option<[f64; 2]> {
        self.sole.map(|s| {
            let (rx, ry) = (self.standing[3], self.standing[4]);
            [
                (s.x[1] - rx).min(rx - s.x[0]),
                (s.y[1] - ry).min(ry - s.y[0]),
            ]
        })
    }
}

/// s of every contact from the wrenches, in the floor's axes `axes` (taken at q₀).
fn quantities(
    wrenches: &[ContactWrench],
    plant: &RobotPlant,
    axes: &[(Vector3<f64>, Vector3<f64>)],
) -> Vec<DVector<f64>> {
    wrenches
        .iter()
        .zip(&plant.contacts)
        .zip(axes)
        .map(|((w, c), (ex, ey))| {
            let n = c.normal;
            let fnorm = w.force.dot(&n);
            let mut s = vec![w.force.dot(ex), w.force.dot(ey), fnorm];
            if c.sole.is_some() {
                // a foot that does not push has no centre of pressure: put it at the point
                // (its normal margin, not positive, says what is wrong)
                let r = if fnorm > 0.0 {
                    n.cross(&w.moment) / fnorm
                } else {
                    Vector3::zeros()
                };
                s.push(r.dot(ex));
                s.push(r.dot(ey));
            }
            DVector::from_vec(s)
        })
        .collect()
}

/// The force quantities of every ground contact of `plant` at (q₀, v₀, u₀, w = 0) and
/// their Jacobians (empty when the plant has no ground contact).
///
/// # Errors
/// A failed solve.
pub fn contact_forces(
    plant: &RobotPlant,
    q0: &DVector<f64>,
    v0: &DVector<f64>,
    u0: &DVector<f64>,
) -> Result<Vec<ContactForces>, LinearizeError> {
    if plant.contacts.is_empty() {
        return Ok(Vec::new());
    }
    let (nv, nu, nw) = (plant.nv(), plant.nu(), plant.nw());
    let w0 = DVector::zeros(nw);
    let at_rest = plant.contact_wrenches(q0, v0, u0, &w0)?;
    let axes: Vec<_> = at_rest.iter().map(|w| (w.ex, w.ey)).collect();
    let standing = quantities(&at_rest, plant, &axes);
    let eval = |q: &DVector<f64>, v: &DVector<f64>, u: &DVector<f64>, w: &DVector<f64>| {
        plant
            .contact_wrenches(q, v, u, w)
            .map(|ws| quantities(&ws, plant, &axes))
            .map_err(LinearizeError::from)
    };
    let mut out: Vec<ContactForces> = plant
        .contacts
        .iter()
        .zip(&standing)
        .map(|(c, s)| ContactForces {
            name: c.name.clone(),
            friction: c.friction,
            sole: c.sole,
            standing: s.clone(),
            d_state: DMatrix::zeros(s.len(), 2 * nv),
            d_input: DMatrix::zeros(s.len(), nu),
            d_push: DMatrix::zeros(s.len(), nw),
        })
        .collect();
    let mut set = |col: usize,
                   which: fn(&mut ContactForces) -> &mut DMatrix<f64>,
                   plus: Vec<DVector<f64>>,
                   minus: Vec<DVector<f64>>,
                   h: f64| {
        for ((o, p), m) in out.iter_mut().zip(plus).zip(minus) {
            which(o).set_column(col, &((p - m) / (2.0 * h)));
        }
    };
    for k in 0..nv {
        let mut d = DVector::zeros(nv);
        d[k] = STATE_STEP;
        let plus = eval(&plant.integrate(q0, &d), v0, u0, &w0)?;
        let minus = eval(&plant.integrate(q0, &(-&d)), v0, u0, &w0)?;
        set(k, |o| &mut o.d_state, plus, minus, STATE_STEP);
        let plus = eval(q0, &(v0 + &d), u0, &w0)?;
        let minus = eval(q0, &(v0 - &d), u0, &w0)?;
        set(nv + k, |o| &mut o.d_state, plus, minus, STATE_STEP);
    }
    // Linear in u and w: a unit step either side is exact to rounding, and far above it.
    for k in 0..nu {
        let mut d = DVector::zeros(nu);
        d[k] = 1.0;
        let plus = eval(q0, v0, &(u0 + &d), &w0)?;
        let minus = eval(q0, v0, &(u0 - &d), &w0)?;
        set(k, |o| &mut o.d_input, plus, minus, 1.0);
    }
    for k in 0..nw {
        let mut d = DVector::zeros(nw);
        d[k] = 1.0;
        let plus = eval(q0, v0, u0, &d)?;
        let minus = eval(q0, v0, u0, &(-&d))?;
        set(k, |o| &mut o.d_push, plus, minus, 1.0);
    }
    Ok(out)
}

/// The rows `[output] contact` adds to z ([`contact_rows`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ContactRows {
    /// One per row, e.g. `FL.friction3`.
    pub names: Vec<String>,
    /// On the physical state (δq, v) (rows × 2n_v).
    pub on_state: DMatrix<f64>,
    /// On u (rows × n_u).
    pub on_input: DMatrix<f64>,
    /// On w (rows × n_w).
    pub on_push: DMatrix<f64>,
    /// Margins that were not positive at the operating point, named.
    pub warnings: Vec<String>,
}

/// Faces of the inner friction polygon in the rows of z: four (a square inside the cone)
/// keep z small; the certified margin uses [`CONE_FACES`].
pub const OUTPUT_CONE_FACES: usize = 4;

/// The rows `[output] contact` adds to z, on the physical state (δq, v), u and w: each
/// weighted contact's margins ([`margins`], with [`OUTPUT_CONE_FACES`] faces of the cone),
/// each deviation over its standing value, times the weight, so that a row reaching 1 is a
/// margin used up. The normal force's and the friction faces' rows are what "how close a
/// push brings a foot to lifting or slipping" means: weighing the normal and tangential
/// forces separately instead lets the norm be set by the normal force's shift, which no
/// controller can change (the push's moment needs it), while the tangential forces are
/// left to load the foot that is unloading (measured on the quadruped: separately weighed,
/// the certified push stayed at 30–38 N for weights 1–100). Of a sole's two edges along an
/// axis, only the nearer one's row is kept (the other is the same direction, less
/// scaled). A row that is identically zero is left out.
///
/// Returns the rows and their names.
///
/// A margin that is not positive at the operating point has no standing value to scale by:
/// its row is scaled by the weight per foot, and a warning says so (the gate then refuses
/// the design, naming the foot).
pub fn contact_rows(contacts: &[ContactForces], weights: &[f64]) -> ContactRows {
    let mut names = Vec::new();
    let mut warnings = Vec::new();
    let mut rows: Vec<[DVector<f64>; 3]> = Vec::new();
    let all = margins(contacts, OUTPUT_CONE_FACES);
    // The weight each foot carries on average (N), the scale of a margin that is not positive.
    let share = {
        let total: f64 = contacts.iter().map(|c| c.normal().abs()).sum();
        if total > 0.0 {
            total / contacts.len() as f64
        } else {
            1.0
        }
    };
    for (i, (c, &wt)) in contacts.iter().zip(weights).enumerate() {
        if wt == 0.0 {
            continue;
        }
        let mine: Vec<&Margin> = all.iter().filter(|m| m.contact == i).collect();
        let mut face = 0;
        for (k, m) in mine.iter().enumerate() {
            // A margin used up standing (a foot that slips or lifts at q₀): the gate refuses
            // the design with the physical reason; its row is scaled by the foot's share of
            // the weight meanwhile, so that the design still runs to that verdict.
            let standing = if m.standing > 0.0 {
                m.standing
            } else {
                let why = match m.kind {
                    MarginKind::Normal => "it does not push on the floor",
                    MarginKind::Friction => "it needs more friction than μ gives",
                    MarginKind::CentreOfPressure => "its centre of pressure is not on its sole",
                };
                warnings.push(format!(
                    "[output] `contact`: the foot `{}` has no {} margin at the operating point ({why}); its row \
                     is scaled by the robot's weight per foot instead",
                    c.name,
                    m.kind.name()
                ));
                share
            };
            let what = match m.kind {
                MarginKind::Normal => "normal".to_string(),
                MarginKind::Friction => {
                    face += 1;
                    format!("friction{face}")
                }
                MarginKind::CentreOfPressure => {
                    // the pair (upper edge, lower edge) of one axis: keep the nearer (the
                    // first of two equally near)
                    let j = if m.a[3] != 0.0 { 3 } else { 4 };
                    let nearer = mine.iter().enumerate().any(|(l, o)| {
                        l != k
                            && o.kind == MarginKind::CentreOfPressure
                            && o.a[j] != 0.0
                            && (o.standing < m.standing || (o.standing == m.standing && l < k))
                    });
                    if nearer {
                        continue;
                    }
                    let axis = if j == 3 { "x" } else { "y" };
                    format!("cop_{axis}")
                }
            };
            let scale = wt / standing;
            let row = [
                c.d_state.transpose() * &m.a * scale,
                c.d_input.transpose() * &m.a * scale,
                c.d_push.transpose() * &m.a * scale,
            ];
            let size = row.iter().map(|r| r.amax()).fold(0.0, f64::max);
            if size <= 1e-9 * scale.abs() {
                continue;
            }
            names.push(format!("{}.{what}", c.name));
            rows.push(row);
        }
    }
    let stack =
        |part: usize, cols: usize| DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][part][j]);
    let cols = |pick: fn(&ContactForces) -> usize| contacts.first().map_or(0, pick);
    ContactRows {
        names,
        warnings,
        on_state: stack(0, cols(|c| c.d_state.ncols())),
        on_input: stack(1, cols(|c| c.d_input.ncols())),
        on_push: stack(2, cols(|c| c.d_push.ncols())),
    }
}
