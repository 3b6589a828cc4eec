//! The CLI's printers: what each command shows of the library's data, on stdout.

use nalgebra::DMatrix;

use hinfgen::linearize;
use hinfgen::present::{matrix, num, numbered};

pub(crate) fn print_linearization(lin: &linearize::Linearization) {
    let m = &lin.model;
    let r_names = numbered("r", m.n_r());
    let rho_names = numbered("ρ", m.n_rho());
    let e_names: Vec<String> = r_names.iter().chain(rho_names.iter()).cloned().collect();
    println!(
        "linearized with `{}` differences, `{}` static states",
        lin.method.name(),
        lin.static_model.name()
    );
    println!(
        "  constraint rank {} of {} rows; n_r = {} active, n_ρ = {} static",
        lin.decomposition.rank_j,
        lin.constraint_rows.len(),
        m.n_r(),
        m.n_rho()
    );
    print_projection(lin);
    println!(
        "  manifold residual ‖h(q₀)‖ = {:.3e}, ‖J q̇₀‖ = {:.3e}",
        lin.manifold_residual.0, lin.manifold_residual.1
    );
    let u = DMatrix::from_column_slice(lin.u0.len(), 1, lin.u0.as_slice());
    println!("{}", matrix("u₀", &u, &lin.input_names, &["".into()]));
    println!("  drift ‖Nᵀφ(x₀, u₀, 0)‖ = {:.3e}", lin.drift.norm());
    for c in &lin.contact_forces {
        let cop = c
            .cop_margins()
            .map(|[x, y]| {
                format!(
                    ", CoP {} mm from the sole's x edges, {} mm from its y edges",
                    num(1e3 * x),
                    num(1e3 * y)
                )
            })
            .unwrap_or_default();
        println!(
            "  ground contact `{}` standing: f_n = {} N, |f_t| = {} N (friction margin μ f_n − |f_t| = {} N){cop}",
            c.name,
            num(c.normal()),
            num(c.tangential()),
            num(c.friction_margin())
        );
    }
    if let Some(z) = &m.k_rho_null {
        println!(
            "  K_ρ = −B⁺A_ρ + ZΞ with its null(B) part chosen for the feet: ‖ZΞ‖ = {}, ‖−B⁺A_ρ‖ = {}",
            num(hinfgen::linalg::spectral_norm(z)),
            num(hinfgen::linalg::spectral_norm(&(m.k_rho() - z)))
        );
    }
    if !lin.contact_output_rows.is_empty() {
        let first = m.n_z() - lin.contact_output_rows.len();
        println!(
            "  z rows {}–{} ([output] contact): {}",
            first + 1,
            m.n_z(),
            lin.contact_output_rows.join(", ")
        );
    }
    if let Some(s) = &lin.standing {
        println!(
            "  standing (u₀: {}): smallest contact margin {} N (minimum-norm torque: {} N)",
            s.chosen.name(),
            num(s.margin_n),
            num(s.minimum_norm_margin_n)
        );
        for c in &s.contacts {
            println!(
                "    {}: f_n {} N, |f_t|/f_n {} (minimum-norm: {} N, {}; μ = {})",
                c.name,
                num(c.chosen.normal),
                num(c.chosen.friction_ratio),
                num(c.minimum_norm.normal),
                num(c.minimum_norm.friction_ratio),
                num(c.friction)
            );
        }
    }
    println!();
    println!(
        "{}",
        matrix(
            "Nᵀ (active directions)",
            &lin.null_basis.transpose(),
            &r_names,
            &lin.state_names
        )
    );
    println!(
        "{}",
        matrix(
            "Rᵀ (static directions)",
            &lin.static_basis.transpose(),
            &rho_names,
            &lin.state_names
        )
    );
    if !lin.load_names.is_empty() {
        println!(
            "{}",
            matrix(
                "Λᵀ (the constant loads in each static state, d = Λ ρ)",
                &lin.load_basis.transpose(),
                &rho_names,
                &lin.load_names
            )
        );
    }
    println!("{}", matrix("A_r", &m.a_r, &r_names, &r_names));
    println!("{}", matrix("A_ρ", &m.a_rho, &r_names, &rho_names));
    println!("{}", matrix("B", &m.b, &r_names, &lin.input_names));
    println!("{}", matrix("D₁", &m.d1, &r_names, &lin.disturbance_names));
    println!("{}", matrix("C E", &m.ce, &lin.sensor_names, &e_names));
    println!(
        "{}",
        matrix("D₂", &m.d2, &lin.sensor_names, &lin.disturbance_names)
    );
    println!("{}", matrix("C₁", &m.c1, &numbered("z", m.n_z()), &r_names));
    println!("{}", matrix("C₂", &m.c2, &numbered("z", m.n_z()), &e_names));
    if m.has_effort() {
        let z = numbered("z", m.n_z());
        println!("{}", matrix("D₁₂", &m.d12, &z, &lin.input_names));
    }
    println!(
        "{}",
        matrix("K_ρ = −B⁺A_ρ", &lin.k_rho, &lin.input_names, &rho_names)
    );
    println!("  ‖(I − BB⁺)A_ρ‖ = {:.3e}", lin.k_rho_residual);
    let c = &lin.checks;
    println!("checks");
    println!(
        "  (A_r, B) stabilizable: {}",
        if c.stabilizable { "yes" } else { "NO" }
    );
    println!(
        "  (A_c, C E) detectable: {}",
        if c.detectable { "yes" } else { "NO" }
    );
    for r in &c.removed {
        println!("  removed: {r}");
    }
    for u in &c.uncontrollable_modes {
        println!("  uncontrollable: {u}");
    }
    for u in &c.undetectable_modes {
        println!("  undetectable: {u}");
    }
    for w in &lin.warnings {
        println!("warning: {w}");
    }
}

/// How far `--project` moved q₀ and where to, as a line to paste into the spec.
pub(crate) fn print_projection(lin: &linearize::Linearization) {
    let Some(d) = lin.projected_by else {
        return;
    };
    println!("  q₀ projected onto the manifold: moved by ‖δq‖ = {d:.3e}; in the spec:");
    println!("    [operating_point] q = {{ {} }}", projected_q0(lin));
}

/// q₀ as `[operating_point] q` entries, one per coordinate (zeros left out, as the spec
/// defaults them), each the shortest text that reads back to the same f64.
fn projected_q0(lin: &linearize::Linearization) -> String {
    let names: Vec<&str> = lin
        .state_names
        .iter()
        .filter_map(|n| n.strip_prefix("q."))
        .collect();
    if names.len() != lin.q0.len() {
        // A joint with more configuration than velocity coordinates (a quaternion):
        // no one-to-one names, so the vector as it is.
        let all: Vec<String> = lin.q0.iter().map(|x| format!("{x:e}")).collect();
        return format!("(q = [{}])", all.join(", "));
    }
    names
        .iter()
        .zip(lin.q0.iter())
        .filter(|(_, x)| **x != 0.0)
        .map(|(n, x)| format!("{n} = {x:?}"))
        .collect::<Vec<_>>()
        .join(", ")
}

pub(crate) fn print_design(d: &hinfgen::design::Design) {
    let v = &d.verification;
    let lin = &d.linearization;
    let m = &lin.model;
    println!(
        "H∞ design for n_r = {} active, n_ρ = {} static states",
        m.n_r(),
        m.n_rho()
    );
    for r in &lin.checks.removed {
        println!("  removed: {r}");
    }
    print_projection(lin);
    println!(
        "  γ = {}  at ε = {:.4e} (κ = {:.5}), status {}",
        num(d.gamma()),
        d.chosen.epsilon,
        hinfgen::synthesis::search::kappa_of(d.chosen.epsilon),
        d.chosen.status.name()
    );
    println!(
        "  verified: closed loop Hurwitz (max Re λ = {}), ‖T_wz‖∞ = {} ≤ γ{}",
        num(v.spectral_abscissa),
        num(v.hinf_norm.unwrap_or(f64::NAN)),
        match v.peak_frequency {
            Some(f) if f.is_finite() => format!(" (peak at {f:.3} rad/s)"),
            _ => String::new(),
        }
    );
    if let Some(r) = v.l2_ratio_exp {
        println!("  response to w = e^(−t) from rest: ‖z‖₂/‖w‖₂ = {}", num(r));
    }
    if v.min_decay_rate > 0.0 {
        println!(
            "  decay rate: slowest pole Re λ = {} ≤ −α = −{}; α-shifted loop ‖T‖∞ = {} ≤ γ",
            num(v.spectral_abscissa),
            num(v.min_decay_rate),
            num(v.shifted_hinf_norm.unwrap_or(f64::NAN))
        );
    }
    println!(
        "  gains: ‖K_r‖ = {}, ‖L‖ = {}, fastest pole |λ| = {} rad/s, ρ residual ‖A_ρ + B K_ρ‖ = {:.2e}",
        num(v.gain_norm_kr),
        num(v.gain_norm_l),
        num(v.fastest_pole),
        v.rho_residual
    );
    if let Some(cm) = &d.contact_margin {
        for p in &cm.pushes {
            let at = match (&p.contact, p.margin, p.t) {
                (Some(c), Some(k), Some(t)) => format!(
                    " (then `{c}` reaches its {} margin at t = {t:.3} s)",
                    k.name()
                ),
                _ => String::new(),
            };
            match p.amplitude {
                Some(a) => println!(
                    "  certified contact margin: pushes `{}` up to A = {} keep every foot on the floor (linear model){at}",
                    p.disturbance,
                    num(a)
                ),
                None => println!(
                    "  certified contact margin: no push `{}` moves a foot toward its limits (linear model)",
                    p.disturbance
                ),
            }
            if let (Some(e), Some(c)) = (p.energy, &p.energy_contact) {
                println!(
                    "    any push of energy ∫w² dt ≤ {} keeps the margins without a direct term (first: `{c}`)",
                    num(e)
                );
            }
        }
    }
    let statuses: Vec<String> = d
        .search
        .statuses_by_name()
        .iter()
        .map(|(k, n)| format!("{n}× {k}"))
        .collect();
    println!(
        "  search: {} solves ({}), {:.1} ms per solve, {:.0} ms in all",
        d.search.solves(),
        statuses.join(", "),
        d.search.per_solve_ms(),
        d.search.search_ms
    );
    for r in &d.rejected {
        println!(
            "  rejected a candidate at ε = {:.4e}: {}",
            r.epsilon, r.reason
        );
    }
    let r_names = numbered("r", m.n_r());
    let e_names: Vec<String> = numbered("e", m.n());
    println!(
        "{}",
        matrix("K_r", &d.gains.k_r, &lin.input_names, &r_names)
    );
    println!(
        "{}",
        matrix(
            "K_ρ",
            &d.gains.k_rho,
            &lin.input_names,
            &numbered("ρ", m.n_rho())
        )
    );
    println!("{}", matrix("L", &d.gains.l, &e_names, &lin.sensor_names));
    let mut poles = v.poles.clone();
    poles.sort_by(|a, b| a.0.total_cmp(&b.0));
    let text: Vec<String> = poles
        .iter()
        .map(|(re, im)| {
            if *im == 0.0 {
                format!("{re:.3}")
            } else {
                format!("{re:.3}{im:+.3}i")
            }
        })
        .collect();
    println!("closed-loop poles: {}", text.join(", "));
}

/// What `tune = "auto"` chose, what stopped it, and every candidate it tried.
pub(crate) fn print_tuning(t: &hinfgen::job::tune::Tuning) {
    let bound = |b: Option<f64>| b.map_or_else(|| "none".to_string(), num);
    println!(
        "tune = \"auto\": min_decay_rate = {} rad/s, max_gain_kr = {}, max_gain_l = {} (limit: {}: {})",
        num(t.chosen.min_decay_rate),
        bound(t.chosen.max_gain_kr),
        bound(t.chosen.max_gain_l),
        t.limit,
        t.reason
    );
    for c in &t.candidates {
        println!(
            "  tried α = {} rad/s, K_r ≤ {}, L ≤ {}: {}{} ({})",
            num(c.knobs.min_decay_rate),
            bound(c.knobs.max_gain_kr),
            bound(c.knobs.max_gain_l),
            c.verdict,
            c.gamma
                .map_or_else(String::new, |g| format!(", γ = {}", num(g))),
            c.detail
        );
    }
}

/// One line comparing the design with the same spec designed without its options.
/// `reused`: taken from the output folder's previous `design.json` (same key).
pub(crate) fn print_baseline(
    stored: &hinfgen::codegen::StoredDesign,
    options: &[String],
    reused: bool,
) {
    let Some(b) = &stored.baseline else { return };
    let without = options.join(" and ");
    let from = if reused {
        " (the previous run's, from the same inputs: design.json's baseline.key)"
    } else {
        ""
    };
    if let Some(e) = &b.error {
        println!("without {without}{from}: no design ({e})");
        return;
    }
    let mut parts = Vec::new();
    if let (Some(p), Some(q)) = (
        &b.push,
        stored.simulation.as_ref().and_then(|s| s.push.as_ref()),
    ) {
        parts.push(format!("push limit {} → {}", num(p.limit), num(q.limit)));
    }
    if let (Some(m), Some(n)) = (
        &b.model_error,
        stored
            .simulation
            .as_ref()
            .and_then(|s| s.model_error.as_ref()),
    ) {
        parts.push(format!(
            "mass error held −{} … +{} % → −{} … +{} %",
            num(100.0 * m.limit_down),
            num(100.0 * m.limit_up),
            num(100.0 * n.limit_down),
            num(100.0 * n.limit_up)
        ));
    }
    if let Some(a) = b.spectral_abscissa {
        parts.push(format!(
            "slowest pole {} → {} rad/s",
            num(a),
            num(stored.figures.spectral_abscissa)
        ));
    }
    println!("without {without}{from} → with: {}", parts.join(", "));
}

/// The nonlinear experiments' headline figures (the tables are in REPORT.md).
pub(crate) fn print_simulation(r: &hinfgen::simulate::SimulationReport) {
    let f = &r.figures;
    let mut parts = Vec::new();
    if let Some(text) = f.push_limit_text("") {
        parts.push(format!("pushes recovered up to {text}"));
    }
    if let Some(m) = &f.model_error {
        parts.push(format!("mass error held {}", m.held_text(f.on_floor())));
    }
    if let Some(e) = f.smallest_roa() {
        parts.push(format!(
            "smallest region of attraction {} {}{}",
            e.coordinate,
            e.sign_symbol(),
            num(e.converges)
        ));
    }
    if let Some(a) = &f.linear_agreement {
        parts.push(format!(
            "small push vs linear {} % (peak)",
            num(100.0 * a.peak_difference)
        ));
    }
    parts.push(format!("max ‖h‖ {:.1e}", f.constraint_residual_max));
    println!("nonlinear experiments: {}", parts.join(", "));
    let t = &r.timings;
    println!(
        "  {} runs, {:.0} s of robot time in {:.1} s",
        t.runs, t.robot_s, t.wall_s
    );
}

/// The sampled-data re-verification beside the continuous figures.
pub(crate) fn print_sampled(d: &hinfgen::codegen::StoredDesign) {
    let s = &d.figures.sampled;
    println!(
        "sampled at {} Hz (T = {} s, zero-order hold): spectral radius {:.9} (< 1), ‖T_wz‖∞ = {:.6e} (continuous: verified {:.6e}, γ = {:.6e})",
        s.sample_rate_hz,
        s.dt,
        s.spectral_radius,
        s.hinf_norm,
        d.figures.hinf_norm,
        s.continuous_gamma
    );
    for w in &s.warnings {
        println!("  warning: {w}");
    }
}

/// The dynamics at a state as labelled matrices (Pinocchio's quantities).
pub(crate) fn print_snapshot(
    model: &hinfgen::model::Model,
    snap: &hinfgen::dynamics::DynamicsSnapshot,
) {
    let names = model.coordinate_names();
    let mm = DMatrix::from_fn(model.nv, model.nv, |i, j| snap.mass_matrix[i][j]);
    println!("{}", matrix("mass matrix H(q)", &mm, &names, &names));
    // The other quantities are one value per coordinate: a column with an empty header.
    let one = vec!["".to_string()];
    let column = |title: &str, x: &[f64]| {
        let m = DMatrix::from_column_slice(x.len(), 1, x);
        println!("{}", matrix(title, &m, &names, &one));
    };
    column("nonlinear effects C(q,v)v + g(q)", &snap.nonlinear_effects);
    column("gravity torque g(q)", &snap.gravity_torque);
    if let Some(fd) = &snap.forward_dynamics {
        column("forward dynamics q̈ for τ", fd);
    }
    column("inverse dynamics τ for a", &snap.inverse_dynamics);
    column(
        "joint damping torque −d·v (in none of the above)",
        &snap.joint_damping_torque,
    );
    println!("frame positions (world, m)");
    for (name, f) in &snap.frames {
        println!(
            "  {name:<24} {:>10} {:>10} {:>10}",
            num(f.position[0]),
            num(f.position[1]),
            num(f.position[2])
        );
    }
}
