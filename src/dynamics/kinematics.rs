//! Forward kinematics, frame placements, frame Jacobians and J̇v.
//!
//! World axes throughout; positions in m, velocities in m/s and rad/s, accelerations in
//! m/s² and rad/s².

use nalgebra::{DVector, Isometry3, Matrix3, Matrix3xX, Point3, Vector3};

use super::joint::{joint_transform, local_subspace};
use super::spatial::Motion;
use super::workspace::{check_len, Stage, Workspace};
use super::DynamicsError;
use crate::model::{Frame, Model};

impl Workspace {
    /// Position stage: the world placement of every body and the world-frame motion
    /// subspace of every velocity coordinate at configuration `q` (length nq; floating
    /// quaternions are normalized, a zero one is an error).
    pub fn forward_kinematics(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
    ) -> Result<(), DynamicsError> {
        self.check(model)?;
        check_len("q", q, model.nq)?;
        let key = model as *const Model as usize;
        if self.stage != Stage::Empty {
            if let Some((m, bits)) = &self.kinematics_of {
                if *m == key && bits.iter().zip(q.iter()).all(|(b, x)| *b == x.to_bits()) {
                    // the same placements: only the velocity stage (if any) is dropped
                    self.stage = Stage::Position;
                    return Ok(());
                }
            }
        }
        self.stage = Stage::Empty;
        // the key's buffer is kept: this runs at every dynamics evaluation
        let mut bits = match self.kinematics_of.take() {
            Some((_, b)) => b,
            None => Vec::with_capacity(q.len()),
        };
        self.inertias_of = None;
        self.placements[0] = Isometry3::identity();
        for (i, j) in model.joints.iter().enumerate() {
            let qj = &q.as_slice()[j.idx_q..j.idx_q + j.kind.nq()];
            let local = j.origin * joint_transform(j, qj)?;
            let world = self.placements[j.parent] * local;
            self.placements[i + 1] = world;
            for k in 0..j.kind.nv() {
                self.subspace[j.idx_v + k] = local_subspace(&j.kind, k).transformed(&world);
            }
        }
        self.stage = Stage::Position;
        bits.clear();
        bits.extend(q.iter().map(|x| x.to_bits()));
        self.kinematics_of = Some((key, bits));
        Ok(())
    }

    /// Velocity stage: [`Workspace::forward_kinematics`] plus every body's spatial
    /// velocity for velocity `v` (length nv) and its spatial acceleration when q̈ = 0
    /// without gravity (the velocity-product terms that give J̇v).
    pub fn forward_kinematics_velocity(
        &mut self,
        model: &Model,
        q: &DVector<f64>,
        v: &DVector<f64>,
    ) -> Result<(), DynamicsError> {
        check_len("v", v, model.nv)?;
        self.forward_kinematics(model, q)?;
        self.velocity[0] = Motion::zero();
        self.bias_acc[0] = Motion::zero();
        for (i, j) in model.joints.iter().enumerate() {
            let mut vj = Motion::zero();
            for k in 0..j.kind.nv() {
                vj.add_scaled(&self.subspace[j.idx_v + k], v[j.idx_v + k]);
            }
            let vb = self.velocity[j.parent].add(&vj);
            self.bias_acc[i + 1] = self.bias_acc[j.parent].add(&vb.cross(&vj));
            self.velocity[i + 1] = vb;
        }
        self.stage = Stage::Velocity;
        Ok(())
    }

    fn need(&self, stage: Stage) -> Result<(), DynamicsError> {
        let ok = match stage {
            Stage::Empty => true,
            Stage::Position => self.stage != Stage::Empty,
            Stage::Velocity => self.stage == Stage::Velocity,
        };
        if ok {
            Ok(())
        } else {
            Err(DynamicsError::Stage { needed: stage })
        }
    }

    /// Frame `frame` of `model` once the workspace fits `model` and has reached `stage`.
    fn frame_at<'m>(
        &self,
        model: &'m Model,
        frame: usize,
        stage: Stage,
    ) -> Result<&'m Frame, DynamicsError> {
        self.check(model)?;
        self.need(stage)?;
        model
            .frames
            .get(frame)
            .ok_or(DynamicsError::UnknownFrame(frame))
    }

    /// World placement of body `body` (its frame relative to the world frame) from the
    /// last kinematics pass.
    pub fn body_placement(&self, body: usize) -> Result<Isometry3<f64>, DynamicsError> {
        self.need(Stage::Position)?;
        self.placements
            .get(body)
            .copied()
            .ok_or(DynamicsError::UnknownBody(body))
    }

    /// World placement of frame `frame` (an index into `model.frames`, i.e. a URDF link):
    /// translation = the link origin in world coordinates (m), rotation = link axes in
    /// world axes.
    pub fn frame_placement(
        &self,
        model: &Model,
        frame: usize,
    ) -> Result<Isometry3<f64>, DynamicsError> {
        let f = self.frame_at(model, frame, Stage::Position)?;
        Ok(self.placements[f.body] * f.placement)
    }

    /// Rotation matrix of frame `frame` (columns = the link's axes in world axes).
    pub fn frame_rotation(
        &self,
        model: &Model,
        frame: usize,
    ) -> Result<Matrix3<f64>, DynamicsError> {
        Ok(*self
            .frame_placement(model, frame)?
            .rotation
            .to_rotation_matrix()
            .matrix())
    }

    /// World position (m) of the point with coordinates `point` in frame `frame`.
    pub fn frame_point(
        &self,
        model: &Model,
        frame: usize,
        point: &Vector3<f64>,
    ) -> Result<Vector3<f64>, DynamicsError> {
        Ok((self.frame_placement(model, frame)? * Point3::from(*point)).coords)
    }

    /// Calls `f(k)` for every velocity coordinate k that moves `body` (the dofs of the
    /// joints on the path from the root to `body`), leaf first.
    fn for_each_support(&self, model: &Model, body: usize, mut f: impl FnMut(usize)) {
        let mut joint = model.bodies[body].parent_joint;
        while let Some(j) = joint {
            let jt = &model.joints[j];
            for k in jt.idx_v..jt.idx_v + jt.kind.nv() {
                f(k);
            }
            joint = model.bodies[jt.parent].parent_joint;
        }
    }

    /// Linear Jacobian (3 × nv, world axes) of the point with coordinates `point` in
    /// frame `frame`: ṗ = J v with p in world coordinates and v the model's velocity
    /// coordinates. Equals the linear part of Pinocchio's `LOCAL_WORLD_ALIGNED` frame
    /// Jacobian (for `point` = 0). Writes into `out`, resized if needed.
    pub(crate) fn frame_jacobian_linear_into(
        &self,
        model: &Model,
        frame: usize,
        point: &Vector3<f64>,
        out: &mut Matrix3xX<f64>,
    ) -> Result<(), DynamicsError> {
        let p = self.frame_point(model, frame, point)?;
        if out.ncols() != model.nv {
            *out = Matrix3xX::zeros(model.nv);
        } else {
            out.fill(0.0);
        }
        let body = model.frames[frame].body;
        self.for_each_support(model, body, |k| {
            out.set_column(k, &self.subspace[k].point_linear(&p));
        });
        Ok(())
    }

    /// [`Workspace::frame_jacobian_linear_into`], allocating the result.
    pub fn frame_jacobian_linear(
        &self,
        model: &Model,
        frame: usize,
        point: &Vector3<f64>,
    ) -> Result<Matrix3xX<f64>, DynamicsError> {
        let mut out = Matrix3xX::zeros(model.nv);
        self.frame_jacobian_linear_into(model, frame, point, &mut out)?;
        Ok(out)
    }

    /// Angular-velocity Jacobian (3 × nv, world axes) of frame `frame`: ω = J v, the
    /// frame's angular velocity in world axes (rad/s). The same for every point of the
    /// frame; the angular part of Pinocchio's `LOCAL_WORLD_ALIGNED` / `WORLD` Jacobian.
    pub fn frame_jacobian_angular(
        &self,
        model: &Model,
        frame: usize,
    ) -> Result<Matrix3xX<f64>, DynamicsError> {
        let f = self.frame_at(model, frame, Stage::Position)?;
        let mut out = Matrix3xX::zeros(model.nv);
        self.for_each_support(model, f.body, |k| {
            out.set_column(k, &self.subspace[k].ang);
        });
        Ok(out)
    }

    /// The world position of `point` on frame `frame`, with the spatial velocity and the
    /// q̈ = 0 acceleration of the body carrying it: what every point-velocity query reads.
    /// Needs the velocity stage.
    fn moving_point(
        &self,
        model: &Model,
        frame: usize,
        point: &Vector3<f64>,
    ) -> Result<(Vector3<f64>, &Motion, &Motion), DynamicsError> {
        self.need(Stage::Velocity)?;
        let p = self.frame_point(model, frame, point)?;
        let body = model.frames[frame].body;
        Ok((p, &self.velocity[body], &self.bias_acc[body]))
    }

    /// J̇v for the point with coordinates `point` in frame `frame`: the point's classical
    /// acceleration (world axes, m/s²) when q̈ = 0 and there is no gravity, i.e.
    /// `p̈ = J q̈ + J̇v` with the ω × ṗ term included. Equals Pinocchio's classical frame
    /// acceleration (`LOCAL_WORLD_ALIGNED`) with a = 0. Needs the velocity stage.
    pub fn frame_jdot_v_linear(
        &self,
        model: &Model,
        frame: usize,
        point: &Vector3<f64>,
    ) -> Result<Vector3<f64>, DynamicsError> {
        let (p, vel, acc) = self.moving_point(model, frame, point)?;
        Ok(acc.point_linear(&p) + vel.ang.cross(&vel.point_linear(&p)))
    }

    /// Angular acceleration of frame `frame` when q̈ = 0 (world axes, rad/s²): J̇_ω v.
    /// Needs the velocity stage.
    pub fn frame_jdot_v_angular(
        &self,
        model: &Model,
        frame: usize,
    ) -> Result<Vector3<f64>, DynamicsError> {
        let f = self.frame_at(model, frame, Stage::Velocity)?;
        Ok(self.bias_acc[f.body].ang)
    }

    /// World velocity (m/s) of the point with coordinates `point` in frame `frame`.
    /// Needs the velocity stage.
    pub fn frame_point_velocity(
        &self,
        model: &Model,
        frame: usize,
        point: &Vector3<f64>,
    ) -> Result<Vector3<f64>, DynamicsError> {
        let (p, vel, _) = self.moving_point(model, frame, point)?;
        Ok(vel.point_linear(&p))
    }
}
