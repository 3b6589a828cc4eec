//! Emission of straight-line Rust: one `let` per distinct operation (the graph's CSE),
//! fixed-size array arguments and results, no allocation, no `unsafe`, and no `std`:
//! sin, cos and sqrt are emitted as private helper functions when used (`core` has no
//! float math on stable Rust), so the code builds in a `#![no_std]` crate with no
//! dependencies. A function of more than [`MAX_STATEMENTS`] operations is emitted as
//! private parts of at most that many, so that every rustc profile compiles it (a debug
//! build of one huge function overflows rustc's stack); its results are bit-identical.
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

/// Most operations (`let` statements) in one emitted function; a function with more is
/// split into parts of at most this many (see [`Emitter::function`]). rustc nests one
/// scope per `let`, and its debug info recurses through that nesting: a debug build of a
/// single function of about 2 900 `let`s overflowed rustc's stack (SIGSEGV; rustc 1.95,
/// an 18-DoF robot's mass matrix, issue 13), while release builds were fine.
pub const MAX_STATEMENTS: usize = 400;

/// An argument of an emitted function.
struct Param<'a> {
    name: &'a str,
    len: usize,
    /// Whether any output depends on it.
    used: bool,
}

/// A constant as its literal, any other node by `name` (of its index).
fn atom(g: &Graph, e: Expr, name: &dyn Fn(usize) -> String) -> String {
    match g.node(e) {
        Node::Const(b) => literal(f64::from_bits(b)),
        _ => name(e.index()),
    }
}

/// The result expression of `f`, its entries named by `atom`.
fn result_expr(f: &Function, atom: &dyn Fn(Expr) -> String) -> String {
    let list = |es: &[Expr]| es.iter().map(|e| atom(*e)).collect::<Vec<_>>().join(", ");
    match f.shape {
        Shape::Vector => format!("[{}]", list(f.outputs)),
        Shape::Matrix { cols, .. } if cols > 0 => {
            let rows: Vec<String> = f
                .outputs
                .chunks(cols)
                .map(|r| format!("[{}]", list(r)))
                .collect();
            format!("[{}]", rows.join(", "))
        }
        Shape::Matrix { rows, .. } => format!("[[]; {rows}]"),
    }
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
    pub(crate) fn raw(&mut self, text: &str) {
        self.out.push_str(text);
    }

    /// Emits one function. Up to [`MAX_STATEMENTS`] operations it is one function of
    /// `let`s; beyond, the statements are split in order into private functions
    /// `<name>_part<k>` of at most that many, which pass the values a later part (or the
    /// result) needs through one array `s` of reused slots. Either way every operation is
    /// the same f64 operation on the same operands, so the results are bit-identical.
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
        // One reachability pass for the whole function (not one per argument); its
        // error, if any, comes after the arguments' own errors.
        let reach = g.reachable(f.outputs);
        // input[node] = `arg[i]` for a bound symbol; arg_of[node] = its argument.
        let mut input: Vec<Option<String>> = vec![None; g.len()];
        let mut arg_of: Vec<Option<usize>> = vec![None; g.len()];
        let mut params = Vec::new();
        for (a, (arg, syms)) in f.args.iter().enumerate() {
            if !is_ident(arg) {
                return Err(SymbolicError::Emit(format!("`{arg}` is not an identifier")));
            }
            let used = reach
                .as_ref()
                .is_ok_and(|seen| syms.iter().any(|s| s.index() < g.len() && seen[s.index()]));
            params.push(Param {
                name: arg,
                len: syms.len(),
                used,
            });
            for (i, s) in syms.iter().enumerate() {
                if s.index() >= g.len() || !matches!(g.node(*s), Node::Sym(_)) {
                    return Err(SymbolicError::NotASymbol(s.index()));
                }
                input[s.index()] = Some(format!("{arg}[{i}]"));
                arg_of[s.index()] = Some(a);
            }
        }
        let seen = reach?;
        // The operations, in graph (topological) order.
        let mut stmts = Vec::new();
        for (i, &s) in seen.iter().enumerate() {
            if !s {
                continue;
            }
            match g.node(Expr(i as u32)) {
                Node::Const(_) => {}
                Node::Sym(_) => {
                    if input[i].is_none() {
                        return Err(SymbolicError::UnboundSymbol(g.symbol_name(i)));
                    }
                }
                _ => stmts.push(i),
            }
        }
        for line in f.doc.lines() {
            let _ = writeln!(self.out, "/// {line}");
        }
        let _ = writeln!(self.out, "#[allow(clippy::all, clippy::pedantic)]");
        if stmts.len() <= MAX_STATEMENTS {
            self.whole(f, &ret, &params, &input, &stmts);
        } else {
            self.split(f, &ret, &params, &input, &arg_of, &stmts);
        }
        Ok(())
    }

    /// The right-hand side of operation `i`, its operands named by `atom`.
    fn rhs(&mut self, i: usize, atom: &dyn Fn(Expr) -> String) -> String {
        match self.graph.node(Expr(i as u32)) {
            Node::Add(a, b) => format!("{} + {}", atom(a), atom(b)),
            Node::Sub(a, b) => format!("{} - {}", atom(a), atom(b)),
            Node::Mul(a, b) => format!("{} * {}", atom(a), atom(b)),
            Node::Div(a, b) => format!("{} / {}", atom(a), atom(b)),
            Node::Neg(a) => format!("-{}", atom(a)),
            Node::Sin(a) => {
                self.used.insert("sin");
                format!("sin({})", atom(a))
            }
            Node::Cos(a) => {
                self.used.insert("cos");
                format!("cos({})", atom(a))
            }
            Node::Sqrt(a) => {
                self.used.insert("sqrt");
                format!("sqrt({})", atom(a))
            }
            Node::Const(_) | Node::Sym(_) => atom(Expr(i as u32)),
        }
    }

    /// One function: a `let t<i>` per operation, then the result.
    fn whole(
        &mut self,
        f: &Function,
        ret: &str,
        params: &[Param],
        input: &[Option<String>],
        stmts: &[usize],
    ) {
        let g = self.graph;
        let mut name_of: Vec<Option<String>> = input.to_vec();
        let mut body = String::new();
        for &i in stmts {
            let rhs = {
                let names = &name_of;
                self.rhs(i, &|e| {
                    atom(g, e, &|j| names[j].clone().unwrap_or_default())
                })
            };
            let t = format!("t{i}");
            let _ = writeln!(body, "    let {t} = {rhs};");
            name_of[i] = Some(t);
        }
        let result = result_expr(f, &|e| {
            atom(g, e, &|j| name_of[j].clone().unwrap_or_default())
        });
        let params: Vec<String> = params
            .iter()
            .map(|p| {
                let prefix = if p.used { "" } else { "_" };
                format!("{prefix}{}: &[f64; {}]", p.name, p.len)
            })
            .collect();
        let _ = writeln!(
            self.out,
            "pub fn {}({}) -> {ret} {{\n{body}    {result}\n}}\n",
            f.name,
            params.join(", ")
        );
    }

    /// The function as a sequence of parts of at most [`MAX_STATEMENTS`] operations.
    /// A value read by a later part or by the result is stored into a slot `s[k]` at the
    /// end of the part that computes it; a slot is reused once its value has been read
    /// for the last time (also by the part that stores into it next: its reads come
    /// before its stores).
    fn split(
        &mut self,
        f: &Function,
        ret: &str,
        params: &[Param],
        input: &[Option<String>],
        arg_of: &[Option<usize>],
        stmts: &[usize],
    ) {
        /// Not computed by any part / read only by its own part.
        const NONE: usize = usize::MAX;
        /// Read by the result.
        const RESULT: usize = usize::MAX - 1;
        let g = self.graph;
        let operands = |i: usize| {
            let (a, b) = g.node(Expr(i as u32)).operands();
            [a, b].into_iter().flatten()
        };
        let parts: Vec<&[usize]> = stmts.chunks(MAX_STATEMENTS).collect();
        let mut part_of = vec![NONE; g.len()];
        for (p, part) in parts.iter().enumerate() {
            for &i in *part {
                part_of[i] = p;
            }
        }
        // The last part reading each operation's value from an earlier part.
        let mut last_read = vec![NONE; g.len()];
        for (p, part) in parts.iter().enumerate() {
            for &i in *part {
                for a in operands(i) {
                    let j = a.index();
                    if part_of[j] < p {
                        last_read[j] = if last_read[j] == NONE {
                            p
                        } else {
                            last_read[j].max(p)
                        };
                    }
                }
            }
        }
        for e in f.outputs {
            if part_of[e.index()] != NONE {
                last_read[e.index()] = RESULT;
            }
        }
        // Slots: the lowest free one for each stored value, in statement order.
        let mut slot = vec![NONE; g.len()];
        let mut free: BTreeSet<usize> = BTreeSet::new();
        let mut expiring: Vec<Vec<usize>> = vec![Vec::new(); parts.len()];
        let mut stores: Vec<Vec<usize>> = vec![Vec::new(); parts.len()];
        let mut nslots = 0;
        for (p, part) in parts.iter().enumerate() {
            free.extend(std::mem::take(&mut expiring[p]));
            for &i in *part {
                if last_read[i] == NONE {
                    continue;
                }
                let k = free.pop_first().unwrap_or_else(|| {
                    nslots += 1;
                    nslots - 1
                });
                slot[i] = k;
                if last_read[i] != RESULT {
                    expiring[last_read[i]].push(k);
                }
                stores[p].push(i);
            }
        }
        // The public function: the slots, one call per part, the result.
        let args: Vec<&str> = params.iter().map(|p| p.name).collect();
        let mut body = format!("    let mut s = [0.0f64; {nslots}];\n");
        for p in 0..parts.len() {
            let _ = writeln!(body, "    {}_part{p}({}, &mut s);", f.name, args.join(", "));
        }
        let result = result_expr(f, &|e| {
            atom(g, e, &|j| match &input[j] {
                Some(n) => n.clone(),
                None => format!("s[{}]", slot[j]),
            })
        });
        let sig: Vec<String> = params
            .iter()
            .map(|p| format!("{}: &[f64; {}]", p.name, p.len))
            .collect();
        let _ = writeln!(
            self.out,
            "pub fn {}({}) -> {ret} {{\n{body}    {result}\n}}\n",
            f.name,
            sig.join(", ")
        );
        // The parts.
        for (p, part) in parts.iter().enumerate() {
            let mut reads = vec![false; params.len()];
            for &i in *part {
                for a in operands(i) {
                    if let Some(k) = arg_of[a.index()] {
                        reads[k] = true;
                    }
                }
            }
            let mut body = String::new();
            for &i in *part {
                let rhs = self.rhs(i, &|e| {
                    atom(g, e, &|j| match &input[j] {
                        Some(n) => n.clone(),
                        None if part_of[j] == p => format!("t{j}"),
                        None => format!("s[{}]", slot[j]),
                    })
                });
                let _ = writeln!(body, "    let t{i} = {rhs};");
            }
            for &i in &stores[p] {
                let _ = writeln!(body, "    s[{}] = t{i};", slot[i]);
            }
            let mut sig: Vec<String> = params
                .iter()
                .zip(&reads)
                .map(|(q, &r)| {
                    let prefix = if r { "" } else { "_" };
                    format!("{prefix}{}: &[f64; {}]", q.name, q.len)
                })
                .collect();
            sig.push(format!("s: &mut [f64; {nslots}]"));
            let _ = writeln!(
                self.out,
                "/// `{}`, part {} of {}.\n#[allow(clippy::all, clippy::pedantic)]\n\
                 fn {}_part{p}({}) {{\n{body}}}\n",
                f.name,
                p + 1,
                parts.len(),
                f.name,
                sig.join(", ")
            );
        }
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
    // sin and cos by quadrant k of x; cos x = sin(x + π/2) takes the table one quadrant on.
    let quadrants = [
        "sin_kernel(r)",
        "cos_kernel(r)",
        "-sin_kernel(r)",
        "-cos_kernel(r)",
    ];
    for (wanted, doc, name, shift) in [(sin, "sine", "sin", 0), (cos, "cosine", "cos", 1)] {
        if wanted {
            let [k0, k1, k2, k3] = [0, 1, 2, 3].map(|k| quadrants[(k + shift) % 4]);
            s.push_str(&format!(
                "/// {doc} without `std`.\n\
#[allow(clippy::all, clippy::pedantic)]\n\
                 fn {name}(x: f64) -> f64 {{\n    \
                     let (k, r) = reduce_half_pi(x);\n    \
                     match k & 3 {{\n        \
                         0 => {k0},\n        \
                         1 => {k1},\n        \
                         2 => {k2},\n        \
                         _ => {k3},\n    \
                     }}\n}}\n\n",
            ));
        }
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
