//! The report of `hinfgen simulate`: JSON with stable keys and a readable text table.
//!
//! Top-level keys: `roa`, `push`, `offset`, `noise`, `model_error`,
//! `linear_agreement`, `constraint_residual_max`, `timings` (an experiment not run is
//! `null`). The report's types live with the experiments that fill them; this file
//! renders them.

pub use super::experiments::{SimulationReport, Timings};

impl SimulationReport {
    /// Pretty JSON.
    pub fn to_json(&self) -> String {
        // Non-finite numbers become null (serde_json's behaviour for f64).
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }

    /// The readable tables.
    pub(crate) fn to_text(&self) -> String {
        let mut s = String::new();
        let push_line = |s: &mut String, line: String| {
            s.push_str(&line);
            s.push('\n');
        };
        push_line(
            &mut s,
            format!("simulate `{}` (design {})", self.robot, self.design),
        );
        if let Some(roa) = &self.figures.roa {
            push_line(
                &mut s,
                "region of attraction (offset from q₀, converges to 2 % of it; bracket converges … fails):".into(),
            );
            push_line(
                &mut s,
                format!(
                    "  {:<20} {:>4} {:>12} {:>12}",
                    "coordinate", "sign", "converges", "fails"
                ),
            );
            for e in roa {
                push_line(
                    &mut s,
                    format!(
                        "  {:<20} {:>4} {:>12.4} {:>12}",
                        e.coordinate,
                        e.sign_symbol(),
                        e.converges,
                        e.fails.map_or("—".to_string(), |f| format!("{f:.4}"))
                    ),
                );
            }
            for e in roa.iter().filter(|e| e.sign > 0) {
                if let Some(m) = &e.mode {
                    push_line(&mut s, format!("  {}: {}", e.coordinate, m.describe()));
                }
            }
        }
        if let Some(line) = self.figures.held_by_contacts_sentence() {
            push_line(&mut s, line);
        }
        if let Some(p) = &self.figures.push {
            push_line(
                &mut s,
                format!(
                    "push w = A·e^(−t): recovers up to A = {:.4} (fails at {})",
                    p.limit,
                    p.fails.map_or("—".to_string(), |f| format!("{f:.4}"))
                ),
            );
            push_line(
                &mut s,
                format!(
                    "  {:<12} {:>12} {:>9} {:>12} {:>12} {:>9} {:>6}",
                    "disturbance", "A", "recovered", "peak", "peak |τ|", "settle s", "limit"
                ),
            );
            for r in &p.runs {
                push_line(
                    &mut s,
                    format!(
                        "  {:<12} {:>12.4} {:>9} {:>12.4e} {:>12.4} {:>9.3} {:>6}",
                        r.disturbance,
                        r.amplitude,
                        yes(r.recovered),
                        r.peak,
                        r.peak_torque,
                        r.settle_s,
                        yes(r.limit_hit)
                    ),
                );
            }
        }
        if let Some(off) = &self.figures.offset {
            push_line(
                &mut s,
                "contact offsets (target moved; steady state):".into(),
            );
            for e in off {
                let dt: Vec<String> = e.torque_change.iter().map(|t| format!("{t:+.3}")).collect();
                push_line(
                    &mut s,
                    format!(
                        "  {:<16} {:+.4}: settled {}, ‖Δq‖∞ = {:.4e}, Δτ = ({}){}",
                        e.row,
                        e.offset,
                        yes(e.settled),
                        e.steady_deviation,
                        dt.join(", "),
                        if e.limit_hit {
                            ", effort limit hit"
                        } else {
                            ""
                        }
                    ),
                );
            }
        }
        if let Some(n) = &self.figures.noise {
            let r: Vec<String> = n.torque_ripple.iter().map(|t| format!("{t:.3e}")).collect();
            push_line(
                &mut s,
                format!(
                    "sensor noise σ = {} (seed {}): rms ‖δq‖ max {:.3e}, torque ripple ({}){}{}",
                    n.sigma,
                    n.seed,
                    n.rms_deviation_max,
                    r.join(", "),
                    if n.limit_hit {
                        ", effort limit hit"
                    } else {
                        ""
                    },
                    if n.fell { ", FELL" } else { "" }
                ),
            );
        }
        if let Some(m) = &self.figures.model_error {
            push_line(
                &mut s,
                format!(
                    "model error (masses and inertias of {} scaled): held from −{:.1} % to +{:.1} %",
                    m.links_text(),
                    100.0 * m.limit_down,
                    100.0 * m.limit_up
                ),
            );
            for r in &m.runs {
                push_line(
                    &mut s,
                    format!(
                        "  scale {:>7.4}: held {:<3} steady offset {}, peak |τ| {:.3}{}",
                        r.scale,
                        yes(r.held),
                        if r.offset == 0.0 {
                            format!("≤ {:.0e}", super::experiments::OFFSET_RESOLUTION)
                        } else {
                            format!("{:.4e}", r.offset)
                        },
                        r.peak_torque,
                        if r.limit_hit {
                            ", effort limit hit"
                        } else {
                            ""
                        }
                    ),
                );
            }
        }
        if let Some(a) = &self.figures.linear_agreement {
            push_line(
                &mut s,
                format!(
                    "linear agreement (A = {}): peak {:.4e} vs linear {:.4e}: peak diff {:.3} %, L2 diff {:.3} %; torque peak {:.3} %, L2 {:.3} % — {}",
                    a.amplitude,
                    a.peak_nonlinear,
                    a.peak_linear,
                    100.0 * a.peak_difference,
                    100.0 * a.l2_difference,
                    100.0 * a.torque_peak_difference,
                    100.0 * a.torque_l2_difference,
                    if a.within_2_percent { "within 2 %" } else { "NOT within 2 %" }
                ),
            );
        }
        push_line(
            &mut s,
            format!(
                "constraint residual max ‖h‖ = {:.3e}",
                self.figures.constraint_residual_max
            ),
        );
        let t = &self.timings;
        push_line(
            &mut s,
            format!(
                "timings: {} runs, {:.0} s of robot time, in {:.2} s (roa {:.2} s, push {:.2} s, offset {:.2} s, noise {:.2} s, model {:.2} s, agreement {:.2} s of task time)",
                t.runs, t.robot_s, t.wall_s, t.roa_s, t.push_s, t.offset_s, t.noise_s, t.model_s, t.agreement_s
            ),
        );
        s
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}
