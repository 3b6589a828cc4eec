//! The hash-consed expression DAG.
//!
//! Every node is stored once: building `a + b` twice returns the same [`Expr`], so common
//! subexpressions are shared by construction (CSE comes for free). Nodes are appended in
//! creation order and only refer to older nodes, so node order is a topological order.
//!
//! # Simplification
//!
//! Constructors fold constants (with the same IEEE operation the evaluator would run, so
//! folding never changes a value) and apply rewrites that are exact in IEEE arithmetic:
//!
//! | rewrite | exact when |
//! | --- | --- |
//! | `x + 0`, `0 + x`, `x − 0` → `x` | always, up to the sign of a zero result |
//! | `0 − x` → `−x`, `x + (−y)` → `x − y`, `x − (−y)` → `x + y` | always, up to the sign of zero |
//! | `x · 1`, `x / 1` → `x`; `x · (−1)`, `x / (−1)` → `−x`; `(−x)(−y)` → `x y` | always |
//! | `−(−x)` → `x`; `−(a − b)` → `b − a` | always, up to the sign of zero |
//! | `x · 0`, `0 / x` → `0`; `x − x` → `0` | `x` finite (and `x ≠ 0` for `0 / x`) |
//!
//! "Up to the sign of zero" means the result compares equal (`==`) to the unrewritten
//! one. The last row assumes finite operands: for an infinite or NaN `x` the unrewritten
//! expression would be NaN. Dynamics of a finite state never produce such values; the
//! rows are what makes structural zeros (axis components, zero offsets) vanish from the
//! graph. Nothing is re-associated or distributed (that would change rounding).
//! Commutative operations store their operands in id order, which IEEE allows exactly.

use std::collections::HashMap;

use super::SymbolicError;

/// A node of a [`Graph`] (an index; cheap to copy). Only meaningful with its graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Expr(pub(crate) u32);

impl Expr {
    /// The node's index in its graph (creation order, a topological order).
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// An operation. Constants are stored by bit pattern so that hashing is exact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Node {
    /// A constant (`f64::to_bits`).
    Const(u64),
    /// The `k`-th symbol (input) of the graph.
    Sym(u32),
    Add(Expr, Expr),
    Sub(Expr, Expr),
    Mul(Expr, Expr),
    Div(Expr, Expr),
    Neg(Expr),
    Sin(Expr),
    Cos(Expr),
    Sqrt(Expr),
}

impl Node {
    /// The operands of the node (none for constants and symbols).
    pub(crate) fn operands(&self) -> (Option<Expr>, Option<Expr>) {
        match *self {
            Node::Const(_) | Node::Sym(_) => (None, None),
            Node::Add(a, b) | Node::Sub(a, b) | Node::Mul(a, b) | Node::Div(a, b) => {
                (Some(a), Some(b))
            }
            Node::Neg(a) | Node::Sin(a) | Node::Cos(a) | Node::Sqrt(a) => (Some(a), None),
        }
    }

    /// Whether the node is an arithmetic operation (not a leaf).
    pub(crate) fn is_op(&self) -> bool {
        !matches!(self, Node::Const(_) | Node::Sym(_))
    }
}

/// A hash-consed expression DAG over `f64`.
#[derive(Debug, Clone, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Expr>,
    symbols: Vec<(String, Expr)>,
}

/// Operation counts of a set of outputs (see [`Graph::op_counts`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OpCounts {
    /// Operations if every output were an expression tree (no sharing): the cost of
    /// evaluating the formulas as written out, before common-subexpression elimination.
    /// Saturates at `u64::MAX`.
    pub tree: u64,
    /// Distinct operations reachable from the outputs (after CSE): what a tape runs.
    pub dag: u64,
    /// Of `dag`, how many are sin/cos/sqrt.
    pub transcendental: u64,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Graph {
        Graph::default()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no nodes.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node behind `e`.
    pub fn node(&self, e: Expr) -> Node {
        self.nodes[e.index()]
    }

    /// Every symbol in creation order, with its name.
    pub fn symbols(&self) -> &[(String, Expr)] {
        &self.symbols
    }

    /// The name of the symbol at node index `i` (empty if that node is no symbol).
    pub(crate) fn symbol_name(&self, i: usize) -> String {
        self.symbols
            .iter()
            .find(|(_, e)| e.index() == i)
            .map_or_else(String::new, |(n, _)| n.clone())
    }

    fn intern(&mut self, n: Node) -> Expr {
        if let Some(&e) = self.index.get(&n) {
            return e;
        }
        let e = Expr(self.nodes.len() as u32);
        self.nodes.push(n);
        self.index.insert(n, e);
        e
    }

    /// A constant.
    pub fn constant(&mut self, x: f64) -> Expr {
        self.intern(Node::Const(x.to_bits()))
    }

    /// `0.0`.
    pub fn zero(&mut self) -> Expr {
        self.constant(0.0)
    }

    /// `1.0`.
    pub fn one(&mut self) -> Expr {
        self.constant(1.0)
    }

    /// A new symbol (an input). Names are for emitted code and messages only; two
    /// symbols with the same name are still different symbols.
    pub(crate) fn symbol(&mut self, name: &str) -> Expr {
        let k = self.symbols.len() as u32;
        let e = self.intern(Node::Sym(k));
        self.symbols.push((name.to_string(), e));
        e
    }

    /// The value of `e` if it is a constant.
    pub fn value(&self, e: Expr) -> Option<f64> {
        match self.node(e) {
            Node::Const(b) => Some(f64::from_bits(b)),
            _ => None,
        }
    }

    fn is(&self, e: Expr, x: f64) -> bool {
        self.value(e) == Some(x)
    }

    /// `a + b`.
    pub(crate) fn add(&mut self, a: Expr, b: Expr) -> Expr {
        if let (Some(x), Some(y)) = (self.value(a), self.value(b)) {
            return self.constant(x + y);
        }
        if self.is(a, 0.0) {
            return b;
        }
        if self.is(b, 0.0) {
            return a;
        }
        if let Node::Neg(y) = self.node(b) {
            return self.sub(a, y);
        }
        if let Node::Neg(x) = self.node(a) {
            return self.sub(b, x);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    /// `a − b`.
    pub fn sub(&mut self, a: Expr, b: Expr) -> Expr {
        if let (Some(x), Some(y)) = (self.value(a), self.value(b)) {
            return self.constant(x - y);
        }
        if self.is(b, 0.0) {
            return a;
        }
        if self.is(a, 0.0) {
            return self.neg(b);
        }
        if a == b {
            return self.zero();
        }
        if let Node::Neg(y) = self.node(b) {
            return self.add(a, y);
        }
        self.intern(Node::Sub(a, b))
    }

    /// `a · b`.
    pub(crate) fn mul(&mut self, a: Expr, b: Expr) -> Expr {
        if let (Some(x), Some(y)) = (self.value(a), self.value(b)) {
            return self.constant(x * y);
        }
        if self.is(a, 0.0) || self.is(b, 0.0) {
            return self.zero();
        }
        if self.is(a, 1.0) {
            return b;
        }
        if self.is(b, 1.0) {
            return a;
        }
        if self.is(a, -1.0) {
            return self.neg(b);
        }
        if self.is(b, -1.0) {
            return self.neg(a);
        }
        if let (Node::Neg(x), Node::Neg(y)) = (self.node(a), self.node(b)) {
            return self.mul(x, y);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// `a / b`.
    pub(crate) fn div(&mut self, a: Expr, b: Expr) -> Expr {
        if let (Some(x), Some(y)) = (self.value(a), self.value(b)) {
            return self.constant(x / y);
        }
        if self.is(b, 1.0) {
            return a;
        }
        if self.is(b, -1.0) {
            return self.neg(a);
        }
        if self.is(a, 0.0) {
            return self.zero();
        }
        self.intern(Node::Div(a, b))
    }

    /// `−a`.
    pub fn neg(&mut self, a: Expr) -> Expr {
        match self.node(a) {
            Node::Const(b) => self.constant(-f64::from_bits(b)),
            Node::Neg(x) => x,
            Node::Sub(x, y) => self.sub(y, x),
            _ => self.intern(Node::Neg(a)),
        }
    }

    /// `sin a`.
    pub fn sin(&mut self, a: Expr) -> Expr {
        self.unary(a, f64::sin, Node::Sin)
    }

    /// `cos a`.
    pub fn cos(&mut self, a: Expr) -> Expr {
        self.unary(a, f64::cos, Node::Cos)
    }

    /// `√a`.
    pub fn sqrt(&mut self, a: Expr) -> Expr {
        self.unary(a, f64::sqrt, Node::Sqrt)
    }

    /// `f(a)`: folded to a constant when `a` is one, else the node `node(a)`.
    fn unary(&mut self, a: Expr, f: fn(f64) -> f64, node: fn(Expr) -> Node) -> Expr {
        match self.value(a) {
            Some(x) => self.constant(f(x)),
            None => self.intern(node(a)),
        }
    }

    /// `a · x` with a constant `x`.
    pub fn scale(&mut self, a: Expr, x: f64) -> Expr {
        let c = self.constant(x);
        self.mul(a, c)
    }

    /// Σ terms (left to right; zero for none).
    pub fn sum(&mut self, terms: &[Expr]) -> Expr {
        let mut acc = self.zero();
        for &t in terms {
            acc = self.add(acc, t);
        }
        acc
    }

    fn check(&self, e: Expr) -> Result<(), SymbolicError> {
        if e.index() < self.nodes.len() {
            Ok(())
        } else {
            Err(SymbolicError::ForeignExpr(e.index()))
        }
    }

    /// Marks every node reachable from `roots` (a vector indexed by node).
    pub fn reachable(&self, roots: &[Expr]) -> Result<Vec<bool>, SymbolicError> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack = Vec::new();
        for &r in roots {
            self.check(r)?;
            stack.push(r);
        }
        while let Some(e) = stack.pop() {
            if std::mem::replace(&mut seen[e.index()], true) {
                continue;
            }
            let (a, b) = self.node(e).operands();
            stack.extend(a);
            stack.extend(b);
        }
        Ok(seen)
    }

    /// Operation counts of `outputs` before and after CSE.
    pub fn op_counts(&self, outputs: &[Expr]) -> Result<OpCounts, SymbolicError> {
        let seen = self.reachable(outputs)?;
        let mut tree = vec![0u64; self.nodes.len()];
        let (mut dag, mut transcendental) = (0u64, 0u64);
        for (i, n) in self.nodes.iter().enumerate() {
            if !seen[i] || !n.is_op() {
                continue;
            }
            dag += 1;
            if matches!(n, Node::Sin(_) | Node::Cos(_) | Node::Sqrt(_)) {
                transcendental += 1;
            }
            let (a, b) = n.operands();
            let t = |e: Option<Expr>| e.map_or(0, |e| tree[e.index()]);
            tree[i] = 1u64.saturating_add(t(a)).saturating_add(t(b));
        }
        let total = outputs
            .iter()
            .fold(0u64, |s, e| s.saturating_add(tree[e.index()]));
        Ok(OpCounts {
            tree: total,
            dag,
            transcendental,
        })
    }

    /// Forward-mode derivative of every output with respect to every symbol in `wrt`:
    /// `result[i][j] = ∂outputs[i]/∂wrt[j]`, as new expressions in this graph (one
    /// forward sweep per symbol, over the nodes that depend on it).
    pub(crate) fn jacobian(
        &mut self,
        outputs: &[Expr],
        wrt: &[Expr],
    ) -> Result<Vec<Vec<Expr>>, SymbolicError> {
        for &s in wrt {
            self.check(s)?;
            if !matches!(self.node(s), Node::Sym(_)) {
                return Err(SymbolicError::NotASymbol(s.index()));
            }
        }
        let seen = self.reachable(outputs)?;
        let end = self.nodes.len();
        let zero = self.zero();
        let mut out = vec![vec![zero; wrt.len()]; outputs.len()];
        let mut d: Vec<Option<Expr>> = vec![None; end];
        for (j, &s) in wrt.iter().enumerate() {
            d.iter_mut().for_each(|x| *x = None);
            if s.index() < end {
                d[s.index()] = Some(self.one());
            }
            for i in (s.index() + 1)..end {
                if !seen[i] {
                    continue;
                }
                d[i] = self.tangent(Expr(i as u32), &d);
            }
            for (k, &o) in outputs.iter().enumerate() {
                out[k][j] = d[o.index()].unwrap_or(zero);
            }
        }
        Ok(out)
    }

    /// The forward-mode tangent of node `e` from its operands' tangents (`None` = zero).
    fn tangent(&mut self, e: Expr, d: &[Option<Expr>]) -> Option<Expr> {
        let n = self.node(e);
        let (a, b) = n.operands();
        let da = a.and_then(|x| d[x.index()]);
        let db = b.and_then(|x| d[x.index()]);
        if da.is_none() && db.is_none() {
            return None;
        }
        let zero = self.zero();
        let (ea, eb) = (a.unwrap_or(zero), b.unwrap_or(zero));
        let (ta, tb) = (da.unwrap_or(zero), db.unwrap_or(zero));
        Some(match n {
            Node::Const(_) | Node::Sym(_) => return None,
            Node::Add(..) => self.add(ta, tb),
            Node::Sub(..) => self.sub(ta, tb),
            Node::Mul(..) => {
                let l = self.mul(ta, eb);
                let r = self.mul(ea, tb);
                self.add(l, r)
            }
            Node::Div(..) => {
                // d(a/b) = (da − (a/b)·db) / b
                let q = self.mul(e, tb);
                let num = self.sub(ta, q);
                self.div(num, eb)
            }
            Node::Neg(_) => self.neg(ta),
            Node::Sin(_) => {
                let c = self.cos(ea);
                self.mul(c, ta)
            }
            Node::Cos(_) => {
                let s = self.sin(ea);
                let m = self.mul(s, ta);
                self.neg(m)
            }
            Node::Sqrt(_) => {
                let two = self.add(e, e);
                self.div(ta, two)
            }
        })
    }

    /// Reverse-mode gradient of one output with respect to the symbols `wrt`: one
    /// backward sweep accumulating adjoints, as new expressions in this graph.
    pub fn gradient(&mut self, output: Expr, wrt: &[Expr]) -> Result<Vec<Expr>, SymbolicError> {
        for &s in wrt {
            self.check(s)?;
            if !matches!(self.node(s), Node::Sym(_)) {
                return Err(SymbolicError::NotASymbol(s.index()));
            }
        }
        let seen = self.reachable(&[output])?;
        let end = output.index() + 1;
        let mut adj: Vec<Option<Expr>> = vec![None; end];
        adj[output.index()] = Some(self.one());
        for i in (0..end).rev() {
            if !seen[i] {
                continue;
            }
            let Some(g) = adj[i] else { continue };
            let e = Expr(i as u32);
            let n = self.node(e);
            let mut push = |gr: &mut Graph, x: Expr, c: Expr| {
                let cur = adj[x.index()];
                adj[x.index()] = Some(match cur {
                    Some(s) => gr.add(s, c),
                    None => c,
                });
            };
            match n {
                Node::Const(_) | Node::Sym(_) => {}
                Node::Add(a, b) => {
                    push(self, a, g);
                    push(self, b, g);
                }
                Node::Sub(a, b) => {
                    push(self, a, g);
                    let m = self.neg(g);
                    push(self, b, m);
                }
                Node::Mul(a, b) => {
                    let ga = self.mul(g, b);
                    push(self, a, ga);
                    let gb = self.mul(g, a);
                    push(self, b, gb);
                }
                Node::Div(a, b) => {
                    let ga = self.div(g, b);
                    push(self, a, ga);
                    // ∂(a/b)/∂b = −(a/b)/b
                    let t = self.mul(ga, e);
                    let gb = self.neg(t);
                    push(self, b, gb);
                }
                Node::Neg(a) => {
                    let m = self.neg(g);
                    push(self, a, m);
                }
                Node::Sin(a) => {
                    let c = self.cos(a);
                    let m = self.mul(g, c);
                    push(self, a, m);
                }
                Node::Cos(a) => {
                    let s = self.sin(a);
                    let m = self.mul(g, s);
                    let m = self.neg(m);
                    push(self, a, m);
                }
                Node::Sqrt(a) => {
                    let two = self.add(e, e);
                    let m = self.div(g, two);
                    push(self, a, m);
                }
            }
        }
        let zero = self.zero();
        Ok(wrt
            .iter()
            .map(|s| adj.get(s.index()).copied().flatten().unwrap_or(zero))
            .collect())
    }

    /// Evaluates `outputs` directly on the graph (slow reference; use a
    /// [`super::Tape`] in loops). `inputs[k]` is the value of the `k`-th symbol.
    pub fn eval(&self, inputs: &[f64], outputs: &[Expr]) -> Result<Vec<f64>, SymbolicError> {
        if inputs.len() != self.symbols.len() {
            return Err(SymbolicError::Inputs {
                expected: self.symbols.len(),
                got: inputs.len(),
            });
        }
        let seen = self.reachable(outputs)?;
        let mut val = vec![0.0; self.nodes.len()];
        for (i, n) in self.nodes.iter().enumerate() {
            if !seen[i] {
                continue;
            }
            let g = |e: Expr| val[e.index()];
            val[i] = match *n {
                Node::Const(b) => f64::from_bits(b),
                Node::Sym(k) => inputs[k as usize],
                Node::Add(a, b) => g(a) + g(b),
                Node::Sub(a, b) => g(a) - g(b),
                Node::Mul(a, b) => g(a) * g(b),
                Node::Div(a, b) => g(a) / g(b),
                Node::Neg(a) => -g(a),
                Node::Sin(a) => g(a).sin(),
                Node::Cos(a) => g(a).cos(),
                Node::Sqrt(a) => g(a).sqrt(),
            };
        }
        Ok(outputs.iter().map(|e| val[e.index()]).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_consing_shares_nodes() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let y = g.symbol("y");
        let a = g.mul(x, y);
        let b = g.mul(y, x);
        assert_eq!(a, b);
        let s1 = g.sin(a);
        let s2 = g.sin(b);
        assert_eq!(s1, s2);
        let n = g.len();
        let _ = g.add(s1, a);
        let _ = g.add(a, s2);
        assert_eq!(g.len(), n + 1);
    }

    #[test]
    fn exact_simplifications() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let (zero, one) = (g.zero(), g.one());
        assert_eq!(g.add(x, zero), x);
        assert_eq!(g.mul(x, one), x);
        assert_eq!(g.mul(x, zero), zero);
        let m = g.neg(x);
        assert_eq!(g.neg(m), x);
        let two = g.constant(2.0);
        let three = g.constant(3.0);
        let six = g.mul(two, three);
        assert_eq!(g.value(six), Some(6.0));
        assert_eq!(g.sub(x, x), zero);
        let mx = g.constant(-1.0);
        assert_eq!(g.mul(mx, x), m);
    }

    #[test]
    fn forward_and_reverse_agree() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let y = g.symbol("y");
        // f = sin(x y) / (1 + y²) + sqrt(x) cos(y)
        let xy = g.mul(x, y);
        let s = g.sin(xy);
        let y2 = g.mul(y, y);
        let one = g.one();
        let den = g.add(one, y2);
        let a = g.div(s, den);
        let r = g.sqrt(x);
        let c = g.cos(y);
        let b = g.mul(r, c);
        let f = g.add(a, b);
        let jf = g.jacobian(&[f], &[x, y]).unwrap();
        let gr = g.gradient(f, &[x, y]).unwrap();
        let (px, py) = (0.7, -1.3);
        let vals = g
            .eval(&[px, py], &[jf[0][0], jf[0][1], gr[0], gr[1]])
            .unwrap();
        let h = 1e-6;
        let fd = |dx: f64, dy: f64| {
            let v = |x: f64, y: f64| (x * y).sin() / (1.0 + y * y) + x.sqrt() * y.cos();
            (v(px + dx, py + dy) - v(px - dx, py - dy)) / (2.0 * h)
        };
        let (fx, fy) = (fd(h, 0.0), fd(0.0, h));
        assert!((vals[0] - fx).abs() < 1e-8, "{} {}", vals[0], fx);
        assert!((vals[1] - fy).abs() < 1e-8);
        assert!((vals[0] - vals[2]).abs() < 1e-14);
        assert!((vals[1] - vals[3]).abs() < 1e-14);
    }

    #[test]
    fn op_counts_see_sharing() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let mut e = g.sin(x);
        for _ in 0..10 {
            e = g.mul(e, e);
        }
        let c = g.op_counts(&[e]).unwrap();
        assert_eq!(c.dag, 11);
        assert_eq!(c.tree, (1 << 11) - 1);
    }
}
