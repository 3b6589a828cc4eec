//! The structural findings of a linearization as data: directions in physical
//! coordinates, how they move the contacts, the PBH reports with their margins. Each type
//! renders itself through `Display` (the CLI, the JSON and the report print that text),
//! so the numbers travel as numbers and the wording lives in one place.

use std::fmt;

use nalgebra::{Complex, DMatrix, DVector};
use serde::Serialize;

use crate::analysis::PbhReport;

/// A direction of the state x = (δq, v), scaled so that its largest entry is +1, with
/// the terms of at least 1 % of it named, largest first.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Direction {
    /// (state name, coefficient), largest |coefficient| first; the first is +1.
    pub terms: Vec<(String, f64)>,
}

impl Direction {
    /// Names the significant terms of `x` (entries ≥ 1 % of the largest).
    pub fn new(x: &DVector<f64>, names: &[String]) -> Direction {
        let max = x.amax();
        if max == 0.0 {
            return Direction { terms: Vec::new() };
        }
        let mut terms: Vec<(usize, f64)> = x
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, v)| v.abs() >= 0.01 * max)
            .collect();
        terms.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()).then(a.0.cmp(&b.0)));
        let sign = if x[terms[0].0] < 0.0 { -1.0 } else { 1.0 };
        Direction {
            terms: terms
                .iter()
                .map(|(i, v)| (names[*i].clone(), v / max * sign))
                .collect(),
        }
    }
}

impl fmt::Display for Direction {
    /// "0.52·q.joint2 + 0.85·v.joint3" (two decimals).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.terms.is_empty() {
            return f.write_str("0");
        }
        for (k, (name, v)) in self.terms.iter().enumerate() {
            if k == 0 {
                write!(f, "{v:.2}·{name}")?;
            } else {
                let op = if *v < 0.0 { "−" } else { "+" };
                write!(f, " {op} {:.2}·{name}", v.abs())?;
            }
        }
        Ok(())
    }
}

/// How a state change moves the constraint rows: J δq (moved) and J δv (moving), each
/// as (row name, amount) for the rows of at least 1 % of the largest.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactShift {
    /// Rows displaced by J δq (None when negligible).
    pub moved: Option<Vec<(String, f64)>>,
    /// Rows moving at J δv (None when negligible).
    pub moving: Option<Vec<(String, f64)>>,
    /// No constraint rows at all (or a direction of the wrong size): nothing to say.
    pub empty: bool,
}

impl ContactShift {
    /// The shift of `dx` = (δq, δv) through the constraint Jacobian `j` (rows named `rows`).
    pub fn new(j: &DMatrix<f64>, dx: &DVector<f64>, rows: &[String]) -> ContactShift {
        let nv = j.ncols();
        if j.nrows() == 0 || dx.len() != 2 * nv {
            return ContactShift {
                moved: None,
                moving: None,
                empty: true,
            };
        }
        let scale = dx.amax().max(1e-300);
        let list = |d: DVector<f64>| -> Option<Vec<(String, f64)>> {
            let max = d.amax();
            if max < 1e-6 * scale {
                return None;
            }
            Some(
                d.iter()
                    .enumerate()
                    .filter(|(_, v)| v.abs() >= 0.01 * max)
                    .map(|(i, v)| (rows[i].clone(), *v))
                    .collect(),
            )
        };
        ContactShift {
            moved: list(j * dx.rows(0, nv)),
            moving: list(j * dx.rows(nv, nv)),
            empty: false,
        }
    }
}

impl fmt::Display for ContactShift {
    /// "with the contacts moved by (back_foot.x +1.00, …)", "… moving at (…)", or
    /// "(the contacts do not move)".
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.empty {
            return Ok(());
        }
        let list = |l: &[(String, f64)]| {
            l.iter()
                .map(|(n, v)| format!("{n} {v:+.2}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match (&self.moved, &self.moving) {
            (None, None) => f.write_str("(the contacts do not move)"),
            (Some(p), None) => write!(f, "with the contacts moved by ({})", list(p)),
            (None, Some(v)) => write!(f, "with the contacts moving at ({})", list(v)),
            (Some(p), Some(v)) => write!(
                f,
                "with the contacts moved by ({}) and moving at ({})",
                list(p),
                list(v)
            ),
        }
    }
}

fn eigenvalue_text(l: Complex<f64>) -> String {
    format!("λ = {:.4}{:+.4}i", l.re, l.im)
}

/// A mode of (A_r, B) the inputs cannot move (PBH defect).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UncontrollableMode {
    /// Its eigenvalue (rad/s).
    pub eigenvalue: Complex<f64>,
}

impl fmt::Display for UncontrollableMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&eigenvalue_text(self.eigenvalue))
    }
}

/// Which single-coordinate sensors would make an undetectable mode visible (each one
/// checked by re-running the PBH test with it added).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum SensorFix {
    /// Any one of these state coordinates (`q.<coord>` / `v.<coord>`), largest first.
    AnyOf(Vec<String>),
    /// None of them works alone; the direction's largest coordinate.
    NoSingle {
        /// Its largest coordinate's name.
        largest: String,
    },
}

impl fmt::Display for SensorFix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SensorFix::NoSingle { largest } => write!(
                f,
                "no single-coordinate sensor makes it visible (its largest coordinate is {largest})"
            ),
            SensorFix::AnyOf(v) if v.len() == 1 => {
                write!(f, "a sensor on {} would see it (checked)", v[0])
            }
            SensorFix::AnyOf(v) => write!(
                f,
                "a sensor on any one of {} would see it (checked)",
                v.join(", ")
            ),
        }
    }
}

/// A mode of (A_c, C E) with Re λ ≥ 0 that the sensors cannot see.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UndetectableMode {
    /// Its eigenvalue (rad/s).
    pub eigenvalue: Complex<f64>,
    /// The invisible direction in physical coordinates.
    pub direction: Direction,
    /// How that direction moves the contacts.
    pub shift: ContactShift,
    /// The sensors that would see it.
    pub fix: SensorFix,
}

impl fmt::Display for UndetectableMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: {} {} is invisible to the sensors; {}",
            eigenvalue_text(self.eigenvalue),
            self.direction,
            self.shift,
            self.fix
        )
    }
}

/// An undetectable direction that is purely static (normal to the constraints).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticDirection {
    /// The direction in physical coordinates.
    pub direction: Direction,
    /// How it moves the contacts.
    pub shift: ContactShift,
}

impl fmt::Display for StaticDirection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} normal to the constraints {}",
            self.direction, self.shift
        )
    }
}

/// An equilibrium family the sensors cannot see, removed from the static states.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RemovedFamily {
    /// The family's direction in physical coordinates.
    pub direction: Direction,
    /// How it moves the contacts.
    pub shift: ContactShift,
    /// (‖A_c X‖, ‖C E X‖), relative: how exactly it is an invisible equilibrium.
    pub residuals: (f64, f64),
}

impl fmt::Display for RemovedFamily {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {} — an equilibrium the sensors cannot see (residuals: ‖A_c X‖ = {:.1e}, ‖C E X‖ = {:.1e} relative); \
             the controller regulates the state modulo it",
            self.direction, self.shift, self.residuals.0, self.residuals.1
        )
    }
}

/// Structural checks before synthesis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Checks {
    /// (A_r, B) stabilizable (PBH).
    pub stabilizable: bool,
    /// (A_c, C E) detectable (PBH).
    pub detectable: bool,
    /// Static directions invisible to the sensors.
    pub unobservable_static_directions: Vec<StaticDirection>,
    /// n_ρ after removing static directions that affect neither dynamics nor sensors.
    pub reduced_n_rho: usize,
    /// Uncontrollable modes.
    pub uncontrollable_modes: Vec<UncontrollableMode>,
    /// Undetectable modes with their direction in physical coordinates.
    pub undetectable_modes: Vec<UndetectableMode>,
    /// Removed equilibrium families.
    pub removed: Vec<RemovedFamily>,
    /// The PBH report of (A_r, B), with every tested eigenvalue's margin (None when the
    /// test itself failed).
    #[serde(skip)]
    pub stabilizability: Option<PbhReport>,
    /// The PBH report of (A_c, C E).
    #[serde(skip)]
    pub detectability: Option<PbhReport>,
    /// The relative rank tolerance both tests used.
    pub rank_tolerance: f64,
}

/// `Display` of each item, for the CLI and the JSON.
pub fn texts<T: fmt::Display>(items: &[T]) -> Vec<String> {
    items.iter().map(ToString::to_string).collect()
}
