//! The model's kinematics and dynamics over symbols: the same algorithms as
//! [`crate::dynamics`] (world-frame spatial algebra, CRBA, RNEA), run on [`Expr`]s, in
//! files named as there: [`spatial`] (the algebra), `kinematics` (placements, point
//! Jacobians, J̇v), `crba` (H(q)), `rnea` (inverse dynamics, damping) and `rows` (the
//! constraint rows of [`crate::dynamics::Row`]).
//!
//! Symbols: q (nq, named `q0…`) and v (nv, `v0…`), created by [`SymbolicModel::new`];
//! more (e.g. q̈, λ) with [`SymbolicModel::symbols`]. Floating-joint quaternions enter
//! unnormalized: the rotation is built as R(q̄/|q̄|) by a rational formula (no sqrt),
//! which is what the numeric stage computes after normalizing. Joint axes, origins,
//! masses and inertias are constants, so structural zeros fold away.

mod crba;
mod kinematics;
mod rnea;
mod rows;
pub(crate) mod spatial;

pub use spatial::{M3, V3};

use spatial::{Inertia, Motion};

use super::graph::{Expr, Graph};
use super::SymbolicError;
use crate::dynamics;
use crate::model::Model;

/// The model over symbols q and v, with the position and velocity stages built.
#[derive(Debug, Clone)]
pub struct SymbolicModel<'m> {
    model: &'m Model,
    graph: Graph,
    q: Vec<Expr>,
    v: Vec<Expr>,
    rot: Vec<M3>,
    pos: Vec<V3>,
    /// World motion subspace per velocity coordinate.
    subspace: Vec<Motion>,
    /// Joint velocity S v per body (zero for the root).
    joint_velocity: Vec<Motion>,
    velocity: Vec<Motion>,
    bias_acc: Vec<Motion>,
    inertia: Option<Vec<Inertia>>,
}

impl<'m> SymbolicModel<'m> {
    /// Builds q, v and the kinematics of every body. An error for an inconsistent model.
    pub fn new(model: &'m Model) -> Result<SymbolicModel<'m>, SymbolicError> {
        dynamics::validate_model(model)?;
        let mut g = Graph::new();
        let q: Vec<Expr> = (0..model.nq).map(|i| g.symbol(&format!("q{i}"))).collect();
        let v: Vec<Expr> = (0..model.nv).map(|i| g.symbol(&format!("v{i}"))).collect();
        let (rot, pos, subspace) = kinematics::placements(&mut g, model, &q);
        let (joint_velocity, velocity, bias_acc) =
            kinematics::motions(&mut g, model, &subspace, &v);
        Ok(SymbolicModel {
            model,
            graph: g,
            q,
            v,
            rot,
            pos,
            subspace,
            joint_velocity,
            velocity,
            bias_acc,
            inertia: None,
        })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        self.model
    }

    /// The graph holding every expression.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// The graph, for building more expressions.
    pub(crate) fn graph_mut(&mut self) -> &mut Graph {
        &mut self.graph
    }

    /// The configuration symbols (nq).
    pub fn q(&self) -> &[Expr] {
        &self.q
    }

    /// The velocity symbols (nv).
    pub fn v(&self) -> &[Expr] {
        &self.v
    }

    /// `n` new symbols named `<prefix>0…`.
    pub fn symbols(&mut self, prefix: &str, n: usize) -> Vec<Expr> {
        (0..n)
            .map(|i| self.graph.symbol(&format!("{prefix}{i}")))
            .collect()
    }
}
