//! REPORT.md's section "Nonlinear closed loop": the figures of `hinfgen simulate`'s
//! default set as tables (every number by [`num`], as `design.json`'s `simulation` holds
//! it), and the plots push.svg and roa.svg; or, when the main job skipped it, a plain
//! statement that it was not run and how to run it.

use std::fmt::Write as _;

use super::data::SimulationData;
use super::row;
use crate::design::contact_margin::ContactMargin;
use crate::present::{num, num_or_dash};

/// The heading the section starts with (the tests find it by this).
pub const HEADING: &str = "## Nonlinear closed loop";

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// Appends the section. `urdf` and `spec` are the file names for the command that runs
/// the simulation when it was not run.
pub fn section(
    out: &mut String,
    sim: Option<&SimulationData>,
    certified: Option<&ContactMargin>,
    urdf: &str,
    spec: &str,
) {
    let _ = writeln!(out, "{HEADING}\n");
    let Some(s) = sim else {
        let _ = writeln!(
            out,
            "Not run: the main job was run with `--no-simulate` (or this report was written by \
             `hinfgen report`), so the crate's controller was only checked on the nonlinear plant \
             at rest and after one small push (the gate). `hinfgen simulate {urdf} --spec {spec}` (with \
             their paths) runs the experiments (region of attraction, pushes, contact offsets, sensor noise, \
             model error) on the stored design; the main job runs them unless `--no-simulate` is \
             given.\n"
        );
        if let Some(cm) = certified {
            out.push_str("| figure | value |\n| --- | --- |\n");
            for r in crate::artifact::simulation::certified_rows(cm, |_| String::new()) {
                let _ = writeln!(out, "{r}");
            }
            out.push('\n');
        }
        return;
    };
    let f = &s.figures;
    out.push_str(
        "The crate's controller (its own step, bit for bit) in closed loop with the nonlinear \
         constrained plant: `hinfgen simulate`'s default experiment set, one RK4 step per \
         sample, the torque clamped at the effort limits and held over each sample. \
         Deviations are max |q − q₀| over all coordinates (rad, or m for translations).\n\n",
    );
    summary(out, s, certified);
    contacts(out, s);
    push(out, s);
    roa(out, s);
    model_error(out, s);
    offsets(out, s);
    noise(out, s);
    if !s.traces.is_empty() {
        out.push_str("![pushes: nonlinear plant and sampled linear loop](push.svg)\n\n");
    }
    if f.roa.is_some() {
        out.push_str("![region of attraction per coordinate](roa.svg)\n\n");
    }
    if f.on_floor() && s.traces.iter().any(|t| !t.contacts.is_empty()) {
        out.push_str(
            "![ground contacts during the pushes at ½ and 1 × the floor limit](contacts.svg)\n\n",
        );
    }
}

fn summary(out: &mut String, s: &SimulationData, certified: Option<&ContactMargin>) {
    let f = &s.figures;
    out.push_str("| figure | value |\n| --- | --- |\n");
    if let Some(p) = &f.push {
        let unit = p
            .runs
            .first()
            .map_or("", |r| s.disturbance_unit(&r.disturbance));
        let unit = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        if let Some(text) = f.push_limit_text(&unit) {
            let _ = writeln!(out, "| push limit, w = A·e^(−t) | {text} |");
        }
    }
    if let Some(cm) = certified {
        for r in
            crate::artifact::simulation::certified_rows(cm, |d| s.disturbance_unit(d).to_string())
        {
            let _ = writeln!(out, "{r}");
        }
    }
    if let Some(m) = &f.model_error {
        let _ = writeln!(out, "{}", m.held_row(f.on_floor()));
    }
    if let Some(row) = f.smallest_roa_row() {
        let _ = writeln!(out, "{row}");
    }
    if let Some(a) = &f.linear_agreement {
        let _ = writeln!(
            out,
            "| small push (A = {}) vs the sampled linear loop | peak {} %, L2 {} %; torque peak {} %, L2 {} % ({}) |",
            num(a.amplitude),
            num(100.0 * a.peak_difference),
            num(100.0 * a.l2_difference),
            num(100.0 * a.torque_peak_difference),
            num(100.0 * a.torque_l2_difference),
            if a.within_2_percent { "within 2 %" } else { "NOT within 2 %" }
        );
    }
    let (hits, runs) = f.limit_hits();
    let _ = writeln!(
        out,
        "| effort limit reached | in {hits} of {runs} runs (push, offset, noise, model error) |"
    );
    let _ = writeln!(
        out,
        "| max constraint residual ‖h‖ | {} |\n",
        num(f.constraint_residual_max)
    );
}

/// The ground contacts: what each foot is asked for standing, and at the push limit.
fn contacts(out: &mut String, s: &SimulationData) {
    let f = &s.figures;
    if f.contacts.is_empty() {
        out.push_str(
            "Every constraint is bilateral (none is `contact = \"ground\"`): the constraints hold \
             whatever force they are asked for, and nothing below judges them.\n\n",
        );
        return;
    }
    out.push_str(
        "### Ground contacts\n\nEach foot on the ground is held by its constraint rows only while the \
         floor can give the force they apply: a positive normal force f_n (else it lifts off), \
         abs f_t ≤ μ f_n (else it slips) and, for a sole, the centre of pressure on it (else it \
         tips). Every run below is judged so, at each sample; its first violation fails it. \
         Standing: at q₀ under u₀, at rest. At the push limit: the extremes over the largest push \
         recovered on the floor.\n\n\
         | contact | kind | μ | standing f_n (N) | standing abs f_t / f_n | standing CoP margin (mm) | push limit: min f_n (N) | max abs f_t / f_n | min CoP margin (mm) |\n\
         | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    let mm = |x: Option<f64>| num_or_dash(x.map(|m| 1e3 * m));
    for c in &f.contacts {
        let at = c.at_push_limit;
        row(
            out,
            &[
                &c.name,
                &c.kind,
                &num(c.friction),
                &num(c.rest.normal),
                &num(c.rest.friction_ratio),
                &mm(c.rest.cop_margin),
                &num_or_dash(at.map(|a| a.min_normal)),
                &num_or_dash(at.map(|a| a.max_friction_ratio)),
                &mm(at.and_then(|a| a.min_cop_margin)),
            ],
        );
    }
    out.push('\n');
}

fn violation(v: Option<&crate::artifact::simulation::ContactViolation>) -> String {
    v.map_or_else(|| "—".to_string(), |v| v.describe())
}

fn push(out: &mut String, s: &SimulationData) {
    let Some(p) = &s.figures.push else { return };
    out.push_str(
        "### Pushes\n\nw = A·e^(−t) through the disturbance's physical map only (D₂ w left out of the \
         sensors), from rest at q₀; recovered: the deviation ends within 2 % of its peak without a \
         fall, and no foot left the floor; bolted: the same with the contact forces not judged (— \
         when the run stopped at its contact violation). Every amplitude tried, in the order \
         tried.\n\n\
         | disturbance | A | recovered | bolted | contact violation | peak deviation | peak abs τ | 2 % settling (s) | effort limit |\n\
         | --- | ---: | --- | --- | --- | ---: | ---: | ---: | --- |\n",
    );
    for r in &p.runs {
        row(
            out,
            &[
                &r.disturbance,
                &num(r.amplitude),
                &yes(r.recovered),
                &r.bolted_recovered.map_or("—", yes),
                &violation(r.contact_violation.as_ref()),
                &num(r.peak),
                &num(r.peak_torque),
                &num(r.settle_s),
                &yes(r.limit_hit),
            ],
        );
    }
    out.push('\n');
}

fn roa(out: &mut String, s: &SimulationData) {
    let Some(roa) = &s.figures.roa else { return };
    out.push_str(
        "### Region of attraction\n\nThe posture offset along one coordinate (put back on the \
         constraint manifold with that coordinate kept) or along a slow mode, from rest; converges: the deviation ends \
         within 2 % of its start. Bisection bracket: the largest offset that converged and the \
         smallest that failed (— when none failed up to the largest tried), with the feet on \
         the floor and with them bolted.\n\n\
         | coordinate | sign | converges | fails | bolted: converges | fails | unit |\n| --- | --- | ---: | ---: | ---: | ---: | --- |\n",
    );
    for r in roa {
        row(
            out,
            &[
                &r.coordinate,
                &r.sign_symbol(),
                &num(r.converges),
                &num_or_dash(r.fails),
                &num(r.bolted_converges),
                &num_or_dash(r.bolted_fails),
                &s.coordinate_unit(r.unit_coordinate()),
            ],
        );
    }
    out.push('\n');
    let modes: Vec<String> = roa
        .iter()
        .filter(|r| r.sign > 0)
        .filter_map(|r| {
            r.mode
                .as_ref()
                .map(|m| format!("- `{}`: {}", r.coordinate, m.describe()))
        })
        .collect();
    if !modes.is_empty() {
        out.push_str(
            "The `slow_mode` rows offset the posture along the slowest modes of the \
             state-feedback loop (its eigenvector's position part, largest entry 1: the \
             offsets are that coordinate's):\n\n",
        );
        out.push_str(&modes.join("\n"));
        out.push_str("\n\n");
    }
    if let Some(line) = s.figures.held_by_contacts_sentence() {
        out.push_str(&line);
        out.push_str("\n\n");
    }
}

fn model_error(out: &mut String, s: &SimulationData) {
    let Some(m) = &s.figures.model_error else {
        return;
    };
    out.push_str(
        "### Model error\n\nThe plant's masses and inertias scaled, the controller unchanged, from \
         rest at q₀; held: at rest at the end within the allowed steady offset, no foot off the \
         floor; bolted: the same with the contact forces not judged.\n\n\
         | scale | held | bolted | contact violation | steady offset | peak abs τ | effort limit |\n| ---: | --- | --- | --- | ---: | ---: | --- |\n",
    );
    for r in &m.runs {
        row(
            out,
            &[
                &num(r.scale),
                &yes(r.held),
                &r.bolted_held.map_or("—", yes),
                &violation(r.contact_violation.as_ref()),
                &offset_text(r.offset),
                &num(r.peak_torque),
                &yes(r.limit_hit),
            ],
        );
    }
    out.push('\n');
}

fn offsets(out: &mut String, s: &SimulationData) {
    let Some(off) = &s.figures.offset else { return };
    out.push_str(
        "### Contact offsets\n\nEach constraint row's target moved (m, or rad for a joint row), from \
         rest on the moved manifold: the steady state.\n\n\
         | row | offset | settled | contact violation | steady deviation | Δτ from u₀ | effort limit |\n\
         | --- | ---: | --- | --- | ---: | --- | --- |\n",
    );
    for e in off {
        let dt: Vec<String> = e.torque_change.iter().map(|t| num(*t)).collect();
        row(
            out,
            &[
                &e.row,
                &num(e.offset),
                &yes(e.settled),
                &violation(e.contact_violation.as_ref()),
                &num(e.steady_deviation),
                &dt.join(", "),
                &yes(e.limit_hit),
            ],
        );
    }
    out.push('\n');
}

fn noise(out: &mut String, s: &SimulationData) {
    let Some(n) = &s.figures.noise else { return };
    let ripple: Vec<String> = n.torque_ripple.iter().map(|t| num(*t)).collect();
    let _ = writeln!(
        out,
        "### Sensor noise\n\nWhite noise of σ per sample on every sensor, from rest at q₀.\n\n\
         | σ | seed | max rms deviation | torque ripple (std of τ per actuator) | effort limit | fell | contact violation |\n\
         | ---: | ---: | ---: | --- | --- | --- | --- |\n\
         | {} | {} | {} | {} | {} | {} | {} |\n",
        num(n.sigma),
        n.seed,
        num(n.rms_deviation_max),
        ripple.join(", "),
        yes(n.limit_hit),
        yes(n.fell),
        violation(n.contact_violation.as_ref())
    );
}

/// A model-error run's steady offset: 0 stands for "at most the resolution" (below it the
/// last digits are how far the run was integrated, not a figure: they are stored as 0).
fn offset_text(offset: f64) -> String {
    if offset == 0.0 {
        format!("≤ {}", num(crate::simulate::experiments::OFFSET_RESOLUTION))
    } else {
        num(offset)
    }
}
