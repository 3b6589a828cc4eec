//! Emission of straight-line Rust: one `let` per distinct operation (the graph's CSE),
//! fixed-size array arguments and results, no allocation, no `unsafe`, and no `std`:
//! sin, cos and sqrt are emitted as private helper functions when used (`core` has no
//! float math on stable Rust), so the code builds in a `#![no_std]` crate with no
//! dependencies.
//!
//! The helpers: sin/cos reduce the argument by the nearest multiple k of π/2 with a
//! three-part Cody–Waite constant (exact products for |x| < 2²⁰·π/2 ≈ 1.6·10⁶; beyond
//! that accuracy degrades) and evaluate Taylor polynomials on |r| ≤ π/4 (degree 17/18,
//! truncation below 10⁻¹⁹), a few units in the last place from `std`'s. sqrt is Newton's
//! iteration from an exponent-halving first guess (NaN for negative input, like `std`).

use std::collections::BTreeSet;
use std::fmt::Write;

use super::graph::{Expr, Graph, Node};
use super::SymbolicError;

/// The shape of an emitted function's result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// `[f64; N]` with N = number of outputs.
    Vector,
    /// `[[f64; cols]; rows]`, outputs in row-major order.
    Matrix { rows: usize, cols: usize },
}

/// One function to emit: `pub fn name(arg0: &[f64; N0], …) -> result`.
#[derive(Debug, Clone)]
pub struct Function<'a> {
    /// Rust identifier.
    pub name: &'a str,
    /// Doc comment (one line per `\n`).
    pub doc: &'a str,
    /// Arguments: a name and the symbols it carries (`name[i]` is `symbols[i]`).
    pub args: Vec<(&'a str, &'a [Expr])>,
    /// The result entries.
    pub outputs: &'a [Expr],
    pub shape: Shape,
}

/// Collects functions into one Rust source text.
#[derive(Debug)]
pub struct Emitter<'g> {
    graph: &'g Graph,
    out: String,
    used: BTreeSet<&'static str>,
}

fn is_ident(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(x) if x.is_ascii_alphabetic() || x == '_')
        && c.all(|x| x.is_ascii_alphanumeric() || x == '_')
}

/// A Rust literal for `x` that round-trips exactly.
pub fn literal(x: f64) -> String {
    if x.is_nan() {
        "f64::NAN".into()
    } else if x == f64::INFINITY {
        "f64::INFINITY".into()
    } else if x == f64::NEG_INFINITY {
        "f64::NEG_INFINITY".into()
    } else {
        format!("{x:?}")
    }
}

impl<'g> Emitter<'g> {
    /// An emitter over `graph`.
    pub fn new(graph: &'g Graph) -> Emitter<'g> {
        Emitter {
            graph,
            out: String::new(),
            used: BTreeSet::new(),
        }
    }

    /// Appends free text (items such as constants) verbatim.
    pub fn raw(&mut self, text: &str) {
        self.out.push_str(text);
    }

    /// Emits one function.
    pub fn function(&mut self, f: &Function) -> Result<(), SymbolicError> {
        let g = self.graph;
        if !is_ident(f.name) {
            return Err(SymbolicError::Emit(format!(
                "`{}` is not an identifier",
                f.name
            )));
        }
        let ret = match f.shape {
            Shape::Vector => format!("[f64; {}]", f.outputs.len()),
            Shape::Matrix { rows, cols } => {
                if rows * cols != f.outputs.len() {
                    return Err(SymbolicError::Emit(format!(
                        "`{}`: {rows}×{cols} result from {} outputs",
                        f.name,
                        f.outputs.len()
                    )));
                }
                format!("[[f64; {cols}]; {rows}]")
            }
        };
        let mut name_of: Vec<Option<String>> = vec![None; g.len()];
        let mut params = Vec::new();
        for (arg, syms) in &f.args {
            if !is_ident(arg) {
                return Err(SymbolicError::Emit(format!("`{arg}` is not an identifier")));
            }
            let used = syms
                .iter()
                .any(|s| s.index() < g.len() && self.is_used(f.outputs, *s));
            let prefix = if used { "" } else { "_" };
            params.push(format!("{prefix}{arg}: &[f64; {}]", syms.len()));
            for (i, s) in syms.iter().enumerate() {
                if s.index() >= g.len() || !matches!(g.node(*s), Node::Sym(_)) {
                    return Err(SymbolicError::NotASymbol(s.index()));
                }
                name_of[s.index()] = Some(format!("{arg}[{i}]"));
            }
        }
        let seen = g.reachable(f.outputs)?;
        let mut body = String::new();
        for (i, &s) in seen.iter().enumerate() {
            if !s {
                continue;
            }
            let n = g.node(Expr(i as u32));
            let atom = |e: Expr, names: &[Option<String>]| -> String {
                match g.node(e) {
                    Node::Const(b) => literal(f64::from_bits(b)),
                    _ => names[e.index()].clone().unwrap_or_default(),
                }
            };
            let rhs = match n {
                Node::Const(_) => continue,
                Node::Sym(_) => {
                    if name_of[i].is_none() {
                        let name = g
                            .symbols()
                            .iter()
                            .find(|(_, e)| e.index() == i)
                            .map_or_else(String::new, |(n, _)| n.clone());
                        return Err(SymbolicError::UnboundSymbol(name));
                    }
                    continue;
                }
                Node::Add(a, b) => format!("{} + {}", atom(a, &name_of), atom(b, &name_of)),
                Node::Sub(a, b) => format!("{} - {}", atom(a, &name_of), atom(b, &name_of)),
                Node::Mul(a, b) => format!("{} * {}", atom(a, &name_of), atom(b, &name_of)),
                Node::Div(a, b) => format!("{} / {}", atom(a, &name_of), atom(b, &name_of)),
                Node::Neg(a) => format!("-{}", atom(a, &name_of)),
                Node::Sin(a) => {
                    self.used.insert("sin");
                    format!("sin({})", atom(a, &name_of))
                }
                Node::Cos(a) => {
                    self.used.insert("cos");
                    format!("cos({})", atom(a, &name_of))
                }
                Node::Sqrt(a) => {
                    self.used.insert("sqrt");
                    format!("sqrt({})", atom(a, &name_of))
                }
            };
            let t = format!("t{i}");
            let _ = writeln!(body, "    let {t} = {rhs};");
            name_of[i] = Some(t);
        }
        let atom = |e: &Expr| match g.node(*e) {
            Node::Const(b) => literal(f64::from_bits(b)),
            _ => name_of[e.index()].clone().unwrap_or_default(),
        };
        let result = match f.shape {
            Shape::Vector => format!(
                "[{}]",
                f.outputs.iter().map(atom).collect::<Vec<_>>().join(", ")
            ),
            Shape::Matrix { cols, .. } if cols > 0 => {
                let rows: Vec<String> = f
                    .outputs
                    .chunks(cols)
                    .map(|r| format!("[{}]", r.iter().map(atom).collect::<Vec<_>>().join(", ")))
                    .collect();
                format!("[{}]", rows.join(", "))
            }
            Shape::Matrix { rows, .. } => format!("[[]; {rows}]"),
        };
        for line in f.doc.lines() {
            let _ = writeln!(self.out, "/// {line}");
        }
        let _ = writeln!(self.out, "#[allow(clippy::all, clippy::pedantic)]");
        let _ = writeln!(
            self.out,
            "pub fn {}({}) -> {ret} {{\n{body}    {result}\n}}\n",
            f.name,
            params.join(", ")
        );
        Ok(())
    }

    fn is_used(&self, outputs: &[Expr], s: Expr) -> bool {
        self.graph
            .reachable(outputs)
            .map(|seen| seen[s.index()])
            .unwrap_or(false)
    }

    /// The source: every function, then the math helpers they need.
    pub fn finish(self) -> String {
        let mut out = self.out;
        if self.used.contains("sin") || self.used.contains("cos") {
            out.push_str(&trig_helpers(
                self.used.contains("sin"),
                self.used.contains("cos"),
            ));
        }
        if self.used.contains("sqrt") {
            out.push_str(SQRT_HELPER);
        }
        out
    }
}

/// π/2 as f64 and the remainder π/2 − fl(π/2).
const FRAC_PI_2_LO: f64 = 6.123233995736766e-17;

/// Cody–Waite split of π/2: (p1 with 33 significant bits, p2 = fl(π/2) − p1, p3).
fn pi_2_split() -> (f64, f64, f64) {
    let hi = std::f64::consts::FRAC_PI_2;
    let p1 = f64::from_bits(hi.to_bits() & !((1u64 << 20) - 1));
    let p2 = hi - p1;
    (p1, p2, FRAC_PI_2_LO)
}

fn factorial(n: u32) -> f64 {
    (1..=n).map(f64::from).product()
}

fn trig_helpers(sin: bool, cos: bool) -> String {
    let (p1, p2, p3) = pi_2_split();
    // sin r = r + r z Σ_{n≥1} (−1)ⁿ zⁿ⁻¹/(2n+1)!, cos r = 1 + z Σ_{n≥1} (−1)ⁿ zⁿ⁻¹/(2n)!
    let horner = |coef: Vec<f64>| -> String {
        let mut s = literal(*coef.last().unwrap_or(&0.0));
        for c in coef.iter().rev().skip(1) {
            s = format!("{} + z * ({s})", literal(*c));
        }
        s
    };
    let sign = |n: u32| if n % 2 == 0 { 1.0 } else { -1.0 };
    let sc: Vec<f64> = (1..=8).map(|n| sign(n) / factorial(2 * n + 1)).collect();
    let cc: Vec<f64> = (1..=9).map(|n| sign(n) / factorial(2 * n)).collect();
    let mut s = format!(
        "/// x = k·π/2 + r with |r| ≤ π/4 (Cody–Waite; exact products for |x| < 1.6e6).\n\
         #[allow(clippy::all, clippy::pedantic)]\n\
         fn reduce_half_pi(x: f64) -> (i64, f64) {{\n    \
             let y = x * core::f64::consts::FRAC_2_PI;\n    \
             let k = if y >= 0.0 {{ (y + 0.5) as i64 }} else {{ (y - 0.5) as i64 }};\n    \
             let kf = k as f64;\n    \
             (k, ((x - kf * {p1}) - kf * {p2}) - kf * {p3})\n}}\n\n\
         /// sin r for |r| ≤ π/4 (Taylor to r¹⁷).\n\
         #[allow(clippy::all, clippy::pedantic)]\n\
         fn sin_kernel(r: f64) -> f64 {{\n    let z = r * r;\n    r + r * z * ({sk})\n}}\n\n\
         /// cos r for |r| ≤ π/4 (Taylor to r¹⁸).\n\
         #[allow(clippy::all, clippy::pedantic)]\n\
         fn cos_kernel(r: f64) -> f64 {{\n    let z = r * r;\n    1.0 + z * ({ck})\n}}\n\n",
        p1 = literal(p1),
        p2 = literal(p2),
        p3 = literal(p3),
        sk = horner(sc),
        ck = horner(cc),
    );
    if sin {
        s.push_str(
            "/// sine without `std`.\n\
#[allow(clippy::all, clippy::pedantic)]\n\
             fn sin(x: f64) -> f64 {\n    \
                 let (k, r) = reduce_half_pi(x);\n    \
                 match k & 3 {\n        \
                     0 => sin_kernel(r),\n        \
                     1 => cos_kernel(r),\n        \
                     2 => -sin_kernel(r),\n        \
                     _ => -cos_kernel(r),\n    \
                 }\n}\n\n",
        );
    }
    if cos {
        s.push_str(
            "/// cosine without `std`.\n\
#[allow(clippy::all, clippy::pedantic)]\n\
             fn cos(x: f64) -> f64 {\n    \
                 let (k, r) = reduce_half_pi(x);\n    \
                 match k & 3 {\n        \
                     0 => cos_kernel(r),\n        \
                     1 => -sin_kernel(r),\n        \
                     2 => -cos_kernel(r),\n        \
                     _ => sin_kernel(r),\n    \
                 }\n}\n\n",
        );
    }
    s
}

const SQRT_HELPER: &str = "/// square root without `std` (Newton's iteration).\n\
#[allow(clippy::all, clippy::pedantic)]\n\
fn sqrt(x: f64) -> f64 {\n    \
    if !(x > 0.0) || x == f64::INFINITY {\n        \
        return if x >= 0.0 { x } else { f64::NAN };\n    \
    }\n    \
    let mut y = f64::from_bits((x.to_bits() >> 1) + 0x1FF8_0000_0000_0000);\n    \
    let mut k = 0;\n    \
    while k < 8 {\n        \
        y = 0.5 * (y + x / y);\n        \
        k += 1;\n    \
    }\n    \
    y\n}\n\n";

/// The generated crate's `model` module: `no_std` Rust source with
///
/// ```text
/// pub const NQ: usize; pub const NV: usize; pub const NC: usize; pub const GRAVITY: [f64; 3];
/// pub fn constraint_residual(q: &[f64; NQ]) -> [f64; NC]          // h(q)
/// pub fn constraint_jacobian(q: &[f64; NQ]) -> [[f64; NV]; NC]    // J(q) = ∂h/∂(tangent q)
/// pub fn constraint_jdot_v(q: &[f64; NQ], v: &[f64; NV]) -> [f64; NC]  // J̇v
/// pub fn mass_matrix(q: &[f64; NQ]) -> [[f64; NV]; NV]            // H(q)
/// pub fn bias(q: &[f64; NQ], v: &[f64; NV]) -> [f64; NV]          // C v + g + d·v
/// ```
///
/// so that `H q̈ + bias = S u + J_dᵀ w + Jᵀλ`, `J q̈ + J̇v = 0` (docs/method.md §1, with c including
/// joint friction). `rows` are the plant's constraint rows
/// ([`crate::dynamics::RobotPlant::rows`]), `gravity` in world axes (m/s²).
/// Deterministic: the same inputs give byte-identical text. The text is a module body
/// (items only, no inner attributes), for `mod model;` or `include!`.
pub fn model_module(
    model: &crate::model::Model,
    rows: &[crate::dynamics::Row],
    gravity: &nalgebra::Vector3<f64>,
) -> Result<String, SymbolicError> {
    let mut s = super::SymbolicModel::new(model)?;
    let h = s.constraint_residual(rows)?;
    let j: Vec<Expr> = s.constraint_jacobian(rows)?.into_iter().flatten().collect();
    let jdv = s.constraint_jdot_v(rows)?;
    let mm: Vec<Expr> = s.mass_matrix().into_iter().flatten().collect();
    let nle = s.nonlinear_effects(gravity);
    let damp = s.damping_torque();
    let bias: Vec<Expr> = {
        let g = s.graph_mut();
        nle.iter().zip(&damp).map(|(&a, &d)| g.sub(a, d)).collect()
    };
    let (nq, nv, nc) = (model.nq, model.nv, rows.len());
    let q = s.q().to_vec();
    let v = s.v().to_vec();
    let mut e = Emitter::new(s.graph());
    e.raw(&format!(
        "// Generated by hinfgen from the model `{name}` (symbolic stage). Do not edit.\n\
         // Straight-line code from a common-subexpression-eliminated expression graph;\n\
         // no allocation, no `std` (sin, cos, sqrt are implemented below).\n\n\
         /// Number of configuration coordinates q.\n\
         pub const NQ: usize = {nq};\n\
         /// Number of velocity coordinates v (degrees of freedom).\n\
         pub const NV: usize = {nv};\n\
         /// Number of constraint rows.\n\
         pub const NC: usize = {nc};\n\
         /// Gravity (world axes, m/s²) inside `bias`.\n\
         pub const GRAVITY: [f64; 3] = [{gx}, {gy}, {gz}];\n\n",
        name = model.name.replace(['\n', '\r'], " "),
        gx = literal(gravity.x),
        gy = literal(gravity.y),
        gz = literal(gravity.z),
    ));
    let qa = [("q", &q[..])];
    let qva = [("q", &q[..]), ("v", &v[..])];
    type Spec<'a> = (
        &'a str,
        &'a str,
        &'a [(&'a str, &'a [Expr])],
        &'a [Expr],
        Shape,
    );
    let fns: [Spec; 5] = [
        (
            "constraint_residual",
            "h(q): the constraint residuals (m, or rad for joint rows), zero on the manifold.",
            &qa,
            &h,
            Shape::Vector,
        ),
        (
            "constraint_jacobian",
            "J(q) = ∂h/∂q in the velocity coordinates (NC × NV, row-major).",
            &qa,
            &j,
            Shape::Matrix { rows: nc, cols: nv },
        ),
        (
            "constraint_jdot_v",
            "J̇(q, v)·v (the constraint acceleration when q̈ = 0).",
            &qva,
            &jdv,
            Shape::Vector,
        ),
        (
            "mass_matrix",
            "H(q): the joint-space mass matrix (NV × NV, symmetric positive definite).",
            &qa,
            &mm,
            Shape::Matrix { rows: nv, cols: nv },
        ),
        (
            "bias",
            "c(q, v) = C(q, v) v + g(q) + d·v: Coriolis, centrifugal, gravity and joint\n\
             friction, so that H q̈ + c = S u + J_dᵀ w + Jᵀλ.",
            &qva,
            &bias,
            Shape::Vector,
        ),
    ];
    for (name, doc, args, outputs, shape) in fns {
        e.function(&Function {
            name,
            doc,
            args: args.to_vec(),
            outputs,
            shape,
        })?;
    }
    Ok(e.finish())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pi_split_is_exact_in_its_parts() {
        let (p1, p2, p3) = pi_2_split();
        assert_eq!(p1 + p2, std::f64::consts::FRAC_PI_2);
        assert_eq!(p1.to_bits() & ((1 << 20) - 1), 0);
        assert!(p3 > 0.0 && p3 < 1e-16);
    }

    /// The helper polynomials, evaluated here the way the emitted code does.
    #[test]
    fn helper_math_matches_std() {
        let (p1, p2, p3) = pi_2_split();
        let sign = |n: u32| if n % 2 == 0 { 1.0 } else { -1.0 };
        let sc: Vec<f64> = (1..=8).map(|n| sign(n) / factorial(2 * n + 1)).collect();
        let cc: Vec<f64> = (1..=9).map(|n| sign(n) / factorial(2 * n)).collect();
        let poly = |c: &[f64], z: f64| c.iter().rev().fold(0.0, |acc, &k| k + z * acc);
        let sk = |r: f64| r + r * (r * r) * poly(&sc, r * r);
        let ck = |r: f64| 1.0 + (r * r) * poly(&cc, r * r);
        let mut worst: f64 = 0.0;
        for i in -4000..4000 {
            let x = i as f64 * 0.01234567 + 1e-3;
            let y = x * std::f64::consts::FRAC_2_PI;
            let k = if y >= 0.0 {
                (y + 0.5) as i64
            } else {
                (y - 0.5) as i64
            };
            let kf = k as f64;
            let r = ((x - kf * p1) - kf * p2) - kf * p3;
            let (s, c) = match k & 3 {
                0 => (sk(r), ck(r)),
                1 => (ck(r), -sk(r)),
                2 => (-sk(r), -ck(r)),
                _ => (-ck(r), sk(r)),
            };
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 5e-16, "{worst}");
    }
}
