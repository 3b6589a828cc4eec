//! A compiled evaluator: the nodes reachable from a set of outputs as a linear
//! instruction list over a register array (inputs, then constants, then one register per
//! operation, in topological order).

use super::graph::{Expr, Graph, Node};
use super::SymbolicError;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Neg,
    Sin,
    Cos,
    Sqrt,
}

#[derive(Debug, Clone, Copy)]
struct Ins {
    op: Op,
    a: u32,
    b: u32,
}

/// Outputs of a [`Graph`] compiled for fast repeated evaluation.
#[derive(Debug, Clone)]
pub struct Tape {
    n_inputs: usize,
    /// Register template: inputs (overwritten per call), then constants.
    init: Vec<f64>,
    ins: Vec<Ins>,
    outputs: Vec<u32>,
}

impl Tape {
    /// Compiles `outputs` as functions of the symbols `inputs` (in that order). An error
    /// if an output depends on a symbol not listed, or an expression is not of `graph`.
    pub fn compile(
        graph: &Graph,
        inputs: &[Expr],
        outputs: &[Expr],
    ) -> Result<Tape, SymbolicError> {
        let seen = graph.reachable(outputs)?;
        let mut reg = vec![u32::MAX; graph.len()];
        let mut init = Vec::new();
        for &s in inputs {
            if s.index() >= graph.len() || !matches!(graph.node(s), Node::Sym(_)) {
                return Err(SymbolicError::NotASymbol(s.index()));
            }
            reg[s.index()] = init.len() as u32;
            init.push(0.0);
        }
        for (i, seen) in seen.iter().enumerate() {
            if !seen {
                continue;
            }
            match graph.node(Expr(i as u32)) {
                Node::Const(b) => {
                    reg[i] = init.len() as u32;
                    init.push(f64::from_bits(b));
                }
                Node::Sym(_) if reg[i] == u32::MAX => {
                    return Err(SymbolicError::UnboundSymbol(graph.symbol_name(i)));
                }
                _ => {}
            }
        }
        let mut next = init.len() as u32;
        let mut ins = Vec::new();
        for (i, seen) in seen.iter().enumerate() {
            if !seen {
                continue;
            }
            let n = graph.node(Expr(i as u32));
            let r = |e: Expr| reg[e.index()];
            let (op, a, b) = match n {
                Node::Const(_) | Node::Sym(_) => continue,
                Node::Add(a, b) => (Op::Add, r(a), r(b)),
                Node::Sub(a, b) => (Op::Sub, r(a), r(b)),
                Node::Mul(a, b) => (Op::Mul, r(a), r(b)),
                Node::Div(a, b) => (Op::Div, r(a), r(b)),
                Node::Neg(a) => (Op::Neg, r(a), 0),
                Node::Sin(a) => (Op::Sin, r(a), 0),
                Node::Cos(a) => (Op::Cos, r(a), 0),
                Node::Sqrt(a) => (Op::Sqrt, r(a), 0),
            };
            ins.push(Ins { op, a, b });
            reg[i] = next;
            next += 1;
        }
        Ok(Tape {
            n_inputs: inputs.len(),
            init,
            ins,
            outputs: outputs.iter().map(|e| reg[e.index()]).collect(),
        })
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Number of instructions (operations after CSE).
    pub fn n_instructions(&self) -> usize {
        self.ins.len()
    }

    /// Size of the register array.
    pub(crate) fn n_registers(&self) -> usize {
        self.init.len() + self.ins.len()
    }

    /// A register array for [`Tape::eval_into`].
    pub fn scratch(&self) -> Vec<f64> {
        let mut r = self.init.clone();
        r.resize(self.n_registers(), 0.0);
        r
    }

    /// Evaluates into `out` using `regs` (from [`Tape::scratch`]); no allocation.
    pub fn eval_into(
        &self,
        inputs: &[f64],
        regs: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), SymbolicError> {
        if inputs.len() != self.n_inputs {
            return Err(SymbolicError::Inputs {
                expected: self.n_inputs,
                got: inputs.len(),
            });
        }
        if out.len() != self.outputs.len() {
            return Err(SymbolicError::Inputs {
                expected: self.outputs.len(),
                got: out.len(),
            });
        }
        if regs.len() != self.n_registers() {
            return Err(SymbolicError::Scratch);
        }
        regs[..self.n_inputs].copy_from_slice(inputs);
        let base = self.init.len();
        for (k, ins) in self.ins.iter().enumerate() {
            let a = regs[ins.a as usize];
            let b = regs[ins.b as usize];
            regs[base + k] = match ins.op {
                Op::Add => a + b,
                Op::Sub => a - b,
                Op::Mul => a * b,
                Op::Div => a / b,
                Op::Neg => -a,
                Op::Sin => a.sin(),
                Op::Cos => a.cos(),
                Op::Sqrt => a.sqrt(),
            };
        }
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = regs[r as usize];
        }
        Ok(())
    }

    /// Evaluates, allocating the registers and the result.
    pub fn eval(&self, inputs: &[f64]) -> Result<Vec<f64>, SymbolicError> {
        let mut regs = self.scratch();
        let mut out = vec![0.0; self.outputs.len()];
        self.eval_into(inputs, &mut regs, &mut out)?;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tape_matches_graph_eval() {
        let mut g = Graph::new();
        let x = g.symbol("x");
        let y = g.symbol("y");
        let s = g.sin(x);
        let c = g.cos(y);
        let p = g.mul(s, c);
        let q = g.div(p, y);
        let r = g.sqrt(x);
        let f = g.sub(q, r);
        let k = g.constant(2.5);
        let outs = [f, k, x];
        let tape = Tape::compile(&g, &[x, y], &outs).unwrap();
        let a = tape.eval(&[0.4, 1.7]).unwrap();
        let b = g.eval(&[0.4, 1.7], &outs).unwrap();
        assert_eq!(a, b);
        assert!(Tape::compile(&g, &[x], &outs).is_err());
    }
}
