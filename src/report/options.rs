//! REPORT.md's section "Design options": what the robustness options of the spec (constant
//! loads, `min_decay_rate`, the effort weight) did to this design: how well the loads are
//! seen and how fast they are estimated, the decay rate asked and reached, and the
//! nonlinear figures of the same spec designed without them (`design.json`'s `baseline`).

use std::fmt::Write as _;

use nalgebra::{DMatrix, DVector};

use super::data::SimulationData;
use crate::design::Design;
use crate::present::{num, num_or_dash};

/// The heading the section starts with (the tests find it by this).
pub const HEADING: &str = "## Design options";

/// Horizon and step of the load-estimate settling times (s).
pub(crate) const LOAD_SETTLING_HORIZON: f64 = 120.0;
pub(crate) const LOAD_SETTLING_STEP: f64 = 0.01;

/// One estimated load state: its load part and how fast the observer estimates it.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadEstimate {
    /// The static state's name (ρ1, …).
    pub state: String,
    /// Its load part, d = Λ ρ per unit of ρ, as "a·load.x + b·load.y".
    pub combination: String,
    /// 2 % settling of the observer's load error after a unit load error (s); `None` past
    /// [`LOAD_SETTLING_HORIZON`].
    pub settling_s: Option<f64>,
}

/// The static states with a load part and the observer's 2 % settling time for each: the
/// error ė = (A_c − L C E) e from a unit error in that state, measured on the load part
/// Λ ρ̃ of the static-state error.
pub fn load_estimates(design: &Design) -> Vec<LoadEstimate> {
    let lin = &design.linearization;
    let m = &lin.model;
    let (nr, n) = (m.n_r(), m.n());
    let lambda = &lin.load_basis; // n_d × n_ρ
    if lin.load_names.is_empty() || lambda.ncols() != n - nr {
        return Vec::new();
    }
    let a_obs = m.a_c() - &design.gains.l * &m.ce;
    // P e = Λ ρ̃: the load error in physical units.
    let mut p = DMatrix::zeros(lambda.nrows(), n);
    p.view_mut((0, nr), (lambda.nrows(), n - nr))
        .copy_from(lambda);
    let mut out = Vec::new();
    for j in 0..n - nr {
        let col = lambda.column(j);
        if col.amax() <= 1e-9 {
            continue;
        }
        let mut e0 = DVector::zeros(n);
        e0[nr + j] = 1.0;
        let settling_s = crate::analysis::settling_time_2pct(
            &a_obs,
            &e0,
            &p,
            LOAD_SETTLING_STEP,
            LOAD_SETTLING_HORIZON,
        )
        .ok()
        .flatten();
        let mut combination = String::new();
        for (c, name) in col.iter().zip(&lin.load_names) {
            if c.abs() <= 1e-9 * col.amax() {
                continue;
            }
            let sign = match (combination.is_empty(), *c < 0.0) {
                (true, false) => "",
                (true, true) => "−",
                (false, false) => " + ",
                (false, true) => " − ",
            };
            let _ = write!(combination, "{sign}{}·load.{name}", num(c.abs()));
        }
        out.push(LoadEstimate {
            state: format!("ρ{}", j + 1),
            combination,
            settling_s,
        });
    }
    out
}

/// Appends the section.
pub fn section(
    out: &mut String,
    design: &Design,
    spec: &crate::spec::Spec,
    sim: Option<&SimulationData>,
) {
    let _ = writeln!(out, "{HEADING}\n");
    let lin = &design.linearization;
    let v = &design.verification;
    let alpha = spec.synthesis.min_decay_rate;
    let effort = lin.model.has_effort();
    if lin.load_names.is_empty() && alpha <= 0.0 && !effort {
        out.push_str(
            "None of the robustness options is used: no constant loads (`[loads]`, \
             `[[load]]`), no `[synthesis] min_decay_rate`, no `[output] effort` \
             (docs/spec.md).\n\n",
        );
        return;
    }
    out.push_str("| option | value |\n| --- | --- |\n");
    if !lin.load_names.is_empty() {
        let _ = writeln!(
            out,
            "| constant loads estimated | {} ({}), unit {} N·m or N per static state |",
            lin.load_names.len(),
            lin.load_names.join(", "),
            num(spec.loads.unit)
        );
    }
    if alpha > 0.0 {
        let _ = writeln!(
            out,
            "| min_decay_rate α | {} rad/s: reached {} rad/s (−max Re λ, continuous) |",
            num(alpha),
            num(-v.spectral_abscissa)
        );
        // The sampled verification's own spectral radius (the discrete poles it tabled
        // give the same).
        let sv = &design.sampled.verification;
        let (radius, t) = (sv.spectral_radius, sv.dt);
        if radius > 0.0 && t > 0.0 {
            let _ = writeln!(
                out,
                "| sampled decay rate | {} rad/s (−ln ρ / T, ρ = {}; e^(−αT) = {}) |",
                num(-radius.ln() / t),
                num(radius),
                num((-alpha * t).exp())
            );
        }
    }
    if effort {
        let _ = writeln!(
            out,
            "| control effort in z | D₁₂ = diag of `[output] effort` |"
        );
    }
    out.push('\n');
    let loads = load_estimates(design);
    if !loads.is_empty() {
        let pbh = lin.checks.detectability.as_ref().and_then(|r| {
            r.tested
                .iter()
                .filter(|(l, _)| l.norm() <= 1e-6)
                .map(|(_, s)| *s)
                .reduce(f64::min)
        });
        let _ = writeln!(
            out,
            "### Load estimates\n\nEach static state with a load part: the load it stands \
             for, and the observer's 2 % settling time for a unit error in it (the linear \
             error dynamics ė = (A_c − L C E) e, measured on the load part). Detectability \
             of the static and load states together (PBH at λ = 0, σ_min/σ₁): {}.\n",
            num_or_dash(pbh)
        );
        out.push_str(
            "| state | load (N·m or N per unit) | 2 % settling (s) |\n| --- | --- | --- |\n",
        );
        for l in &loads {
            let _ = writeln!(
                out,
                "| {} | {} | {} |",
                l.state,
                l.combination,
                l.settling_s
                    .map_or_else(|| format!("> {}", num(LOAD_SETTLING_HORIZON)), num)
            );
        }
        out.push('\n');
    }
    before_after(out, design, sim);
}

/// The table of the nonlinear figures with and without the options.
fn before_after(out: &mut String, design: &Design, sim: Option<&SimulationData>) {
    let Some(s) = sim else {
        return;
    };
    let Some(b) = &s.baseline else {
        return;
    };
    let without = b.without.join(" and ");
    let _ = writeln!(out, "### With and without {without}\n");
    if let Some(e) = &b.error {
        let _ = writeln!(out, "Without {without} the spec has no design: {e}\n");
        return;
    }
    let f = &s.figures;
    let _ = writeln!(
        out,
        "The same spec designed without {without}, pushed and given a mass error the same \
         way (`hinfgen simulate --experiment push`, `--experiment model`).\n"
    );
    out.push_str(&format!(
        "| figure | without {without} | this design |\n| --- | --- | --- |\n"
    ));
    let _ = writeln!(
        out,
        "| γ | {} | {} |",
        num_or_dash(b.gamma),
        num(design.gamma())
    );
    let _ = writeln!(
        out,
        "| slowest pole max Re λ (rad/s) | {} | {} |",
        num_or_dash(b.spectral_abscissa),
        num(design.verification.spectral_abscissa)
    );
    if let (Some(p0), Some(p1)) = (&b.push, &f.push) {
        let _ = writeln!(
            out,
            "| push A·e^(−t) recovered up to A | {} | {} |",
            num(p0.limit),
            num(p1.limit)
        );
        let first = |p: &crate::artifact::simulation::PushReport| {
            p.runs
                .iter()
                .min_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
                .map(|r| (r.amplitude, r.settle_s))
        };
        if let (Some((a0, t0)), Some((a1, t1))) = (first(p0), first(p1)) {
            if a0 == a1 {
                let _ = writeln!(
                    out,
                    "| 2 % settling after A = {} (s) | {} | {} |",
                    num(a0),
                    num(t0),
                    num(t1)
                );
            }
        }
    }
    if let (Some(m0), Some(m1)) = (&b.model_error, &f.model_error) {
        let _ = writeln!(
            out,
            "| mass and inertia error held | −{} % to +{} % | −{} % to +{} % |",
            num(100.0 * m0.limit_down),
            num(100.0 * m0.limit_up),
            num(100.0 * m1.limit_down),
            num(100.0 * m1.limit_up)
        );
    }
    out.push('\n');
}
