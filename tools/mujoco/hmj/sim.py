"""One closed-loop run: the generated crate's `step` on a MuJoCo scene.

As `hinfgen simulate` (src/simulate/run.rs): at each sample instant t_k = k·T the sensors
are read at x(t_k), the crate returns τ_k (clamped at the URDF effort limits, which the
crate already does), and τ_k is held over [t_k, t_k + T] (zero-order hold) while MuJoCo
takes `substeps` physics steps of T / substeps. Every run starts from q₀ at rest with a
fresh controller (x̂ = 0) and is judged on ‖q ⊖ q₀‖∞ (hinfgen's coordinates: rad or m,
the free flyer's as Pinocchio's SE(3) log); beyond 1 it stops as fallen.

The push w(t) = A·e^(−t) is a force A·e^(−t)·direction at the disturbance's point
(`xfrc_applied`, its value at the middle of the sample held over the sample's physics
steps). Joint damping (URDF `<dynamics damping>`, negative values included) is MuJoCo's
own joint damping.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .harness import Crate
from .scene import Scene


@dataclass
class FootStats:
    name: str
    rest_fn: float = float("nan")  # N, normal force in the first sample
    min_fn: float = float("inf")  # N, over the run
    max_ratio: float = 0.0  # max |f_t| / f_n while loaded
    lift_t: float | None = None  # s, first sample with f_n below the lift threshold
    slide_t: float | None = None  # s, first sample its slip passes SLIDE_DISTANCE
    max_slip: float = 0.0  # m, slip: ∫ |tangential velocity of its contact points| dt
    max_cop: float | None = None  # sole: max over loaded samples of the centre of pressure's
    # distance to the sole's centre, per half-size (1 = on an edge: the sole tips)
    tip_t: float | None = None  # s, first sample the centre of pressure is on an edge (≥ 0.98)
    max_moved: float = 0.0  # m, largest horizontal distance of the foot point from its start
    final_moved: float = 0.0  # m, the same at the end

    def as_dict(self):
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in self.__dict__.items()}


@dataclass
class Run:
    samples: int
    dt: float
    peak: float = 0.0
    final: float = float("nan")
    final_vmax: float = float("nan")
    peak_torque: float = 0.0
    limit_hit: bool = False
    failure: tuple | None = None  # (t, reason)
    feet: list[FootStats] = field(default_factory=list)
    deviation: list | None = None
    t_rec: list | None = None
    q_rec: list | None = None


SLIDE_DISTANCE = 1e-3  # m: a foot whose contact points slipped this far has slid
LIFT_FRACTION = 0.01  # a foot carrying less than this share of the robot's weight has lifted


def _skew(w):
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _jl_inv(w):
    """Inverse left Jacobian of SO(3) (src/dynamics/configuration.rs)."""
    x, y, z = float(w[0]), float(w[1]), float(w[2])
    t = math.sqrt(x * x + y * y + z * z)
    if t < 1e-6:
        c = 1.0 / 12.0 + t * t / 720.0
    else:
        c = (1.0 - t * math.sin(t) / (2.0 * (1.0 - math.cos(t)))) / (t * t)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    out = c * (k @ k) - 0.5 * k
    out[0, 0] += 1.0
    out[1, 1] += 1.0
    out[2, 2] += 1.0
    return out


def _quat_mat(q_wxyz):
    r = np.zeros(9)
    mujoco.mju_quat2Mat(r, q_wxyz)
    return r.reshape(3, 3)


class Simulator:
    def __init__(self, scene: Scene, crate: Crate, design: dict, substeps: int):
        self.sc = scene
        self.m = scene.model
        self.d = mujoco.MjData(self.m)
        self.crate = crate
        self.nv = scene.nv
        self.q0 = np.array(design["q0"], dtype=float)
        self.v0 = np.array(design["v0"], dtype=float)
        c = np.array(design["model"]["C_physical"], dtype=float)
        self.cq, self.cv = c[:, : self.nv], c[:, self.nv:]
        self.y_op = crate.y_op.copy()
        self.dt = crate.sample_period
        self.substeps = substeps
        self.h = self.dt / substeps
        if abs(self.m.opt.timestep - self.h) > 1e-15:
            raise ValueError("scene timestep is not the sample period / substeps")
        self.effort = np.array([e if e is not None else math.inf for e in self._efforts()])
        self.body_mass0 = self.m.body_mass.copy()
        self.body_inertia0 = self.m.body_inertia.copy()
        # hinfgen ↔ MuJoCo index maps
        self.hq, self.hv, self.mq, self.mv = scene.hinge_q, scene.hinge_v, scene.mj_q, scene.mj_v
        self.free = scene.free
        self.q0_hinge = self.q0[self.hq]
        self.free0 = []
        for (iq, iv, aq, av) in self.free:
            x, y, z, qx, qy, qz, qw = self.q0[iq:iq + 7]
            quat0 = np.array([qw, qx, qy, qz])
            self.free0.append((np.array([x, y, z]), quat0, _quat_mat(quat0)))
        self.act = np.array([mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in scene.spec.actuated])
        # disturbances
        self.dist = []
        self.arm = {}
        for k, dd in enumerate(scene.spec.disturbances):
            if dd.kind == "force":
                sid = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_SITE, scene.disturbance_sites[k])
                b = int(self.m.site_bodyid[sid])
                self.dist.append(("force", sid, b, dd.direction.copy()))
                # a lever arm about the body's centre of mass (else the force alone)
                self.arm[sid] = bool(np.linalg.norm(self.m.site_pos[sid] - self.m.body_ipos[b]) > 1e-12)
            elif dd.kind == "joint":
                jid = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_JOINT, dd.joint)
                if jid < 0 or self.m.jnt_type[jid] not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
                    raise ValueError(f"disturbance `{dd.name}`: joint `{dd.joint}` is not a 1-DoF joint")
                self.dist.append(("joint", int(self.m.jnt_dofadr[jid]), None, None))
            else:
                raise ValueError(f"disturbance `{dd.name}`: kind {dd.kind!r}")
        # feet
        self.foot_of_geom = {}
        self.foot_sites = []
        for i, f in enumerate(scene.feet):
            for g in f.geom_names:
                self.foot_of_geom[mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_GEOM, g)] = i
            self.foot_sites.append(mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_SITE, f.site))
        # pins mode: the equality rows of each bolted foot (their force on the foot, world axes)
        # (eq id, None) for a connect or weld: its first three rows are the force; (eq id, k)
        # for a one-axis tendon row along world axis k: its force is λ·e_k
        self.eq_feet = []
        for c in scene.pinned_feet:
            eid = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_EQUALITY, c.name)
            if eid >= 0:
                self.eq_feet.append([(eid, None)])
            else:
                self.eq_feet.append([(mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_EQUALITY, f"{c.name}.{ax}"),
                                      "xyz".index(ax)) for ax in c.axes if ax in "xyz"])
        self.weight = float(np.sum(self.body_mass0)) * float(np.linalg.norm(self.m.opt.gravity))
        self._f6 = np.zeros(6)
        self._v6 = np.zeros(6)
        self._speed = np.zeros(len(scene.feet))
        self._foot_of_geom = np.full(self.m.ngeom, -1, dtype=int)
        for g, i in self.foot_of_geom.items():
            self._foot_of_geom[g] = i
        self._foot_of_geom_list = self._foot_of_geom.tolist()
        self._sole = []
        for f in scene.feet:
            if f.shape == "sole":
                g = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_GEOM, f.geom_names[0])
                hx, hy = self.m.geom_size[g][0], self.m.geom_size[g][1]
                self._sole.append((g, float(hx), float(hy)))
            else:
                self._sole.append(None)
        self._elliptic = self.m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
        self._ang = np.zeros(3)

    def _efforts(self):
        out = []
        for a in self.sc.spec.actuated:
            c = next(c for c in self.sc.coords if c.name == a)
            out.append(c.joint.effort)
        return out

    # -- state maps ------------------------------------------------------------------------

    def set_state(self, q: np.ndarray, v: np.ndarray):
        d = self.d
        mujoco.mj_resetData(self.m, d)
        # the first torque (x̂ = 0: U0), so that the contact forces of sample 0 are the ones
        # the first physics step starts from
        d.ctrl[self.act] = np.clip(self.crate.u0, -self.effort, self.effort)
        d.qpos[self.mq] = q[self.hq]
        d.qvel[self.mv] = v[self.hv]
        for (iq, iv, aq, av) in self.free:
            x, y, z, qx, qy, qz, qw = q[iq:iq + 7]
            quat = np.array([qw, qx, qy, qz])
            quat /= np.linalg.norm(quat)
            d.qpos[aq:aq + 3] = [x, y, z]
            d.qpos[aq + 3:aq + 7] = quat
            d.qvel[av:av + 3] = _quat_mat(quat) @ v[iv:iv + 3]
            d.qvel[av + 3:av + 6] = v[iv + 3:iv + 6]
        mujoco.mj_forward(self.m, d)

    def dq_v(self):
        """(q ⊖ q₀, v) in hinfgen's velocity coordinates."""
        d = self.d
        dq = np.empty(self.nv)
        v = np.empty(self.nv)
        dq[self.hv] = d.qpos[self.mq] - self.q0_hinge
        v[self.hv] = d.qvel[self.mv]
        for (iq, iv, aq, av), (p0, quat0, r0) in zip(self.free, self.free0):
            quat = d.qpos[aq + 3:aq + 7]
            mujoco.mju_subQuat(self._ang, quat, quat0)
            ang = self._ang
            dp = d.qpos[aq:aq + 3] - p0
            dq[iv:iv + 3] = _jl_inv(ang) @ (r0.T @ dp)
            dq[iv + 3:iv + 6] = ang
            r = _quat_mat(quat)
            v[iv:iv + 3] = r.T @ d.qvel[av:av + 3]
            v[iv + 3:iv + 6] = d.qvel[av + 3:av + 6]
        return dq, v

    def calibrate_floor(self, duration: float = 1.0) -> float:
        """Raises the floor by the feet's mean penetration after `duration` s at rest in
        closed loop (MuJoCo's contacts are soft: the robot sinks by some µm), so that runs
        start where the robot rests. Returns the raise (m)."""
        fid = mujoco.mj_name2id(self.m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        if fid < 0:
            return 0.0
        self.run(None, duration, feet=False)
        pen = [-self.d.contact[i].dist for i in range(self.d.ncon)
               if self.d.contact[i].geom1 == fid or self.d.contact[i].geom2 == fid]
        raise_ = float(np.mean(pen)) if pen else 0.0
        self.m.geom_pos[fid][2] += raise_
        self.floor_raise = getattr(self, "floor_raise", 0.0) + raise_
        return raise_

    # -- model error ---------------------------------------------------------------------

    def scale_masses(self, s: float):
        """Every link's mass and rotational inertia times s (centres of mass kept)."""
        self.m.body_mass[:] = self.body_mass0 * s
        self.m.body_inertia[:] = self.body_inertia0 * s
        mujoco.mj_setConst(self.m, self.d)

    # -- one run -------------------------------------------------------------------------

    def run(self, push: np.ndarray | None, duration: float, abort: float = 1.0, record_every: int = 0,
            feet: bool = True) -> Run:
        m, d, crate = self.m, self.d, self.crate
        dt, h, sub = self.dt, self.h, self.substeps
        samples = int(round(duration / dt))
        nw = len(self.dist)
        push = np.zeros(nw) if push is None else np.asarray(push, dtype=float)
        zero_v = np.zeros(self.nv)
        self.set_state(self.q0, self.v0 if self.v0.any() else zero_v)
        crate.reset()
        run = Run(samples, dt)
        run.deviation = []
        if record_every:
            run.t_rec, run.q_rec = [], []
        y, u = crate.y, crate.u
        cq, cv, y_op, v0 = self.cq, self.cv, self.y_op, self.v0
        effort = self.effort
        names = [f.constraint.name for f in self.sc.feet] + [c.name for c in self.sc.pinned_feet]
        stats = [FootStats(n) for n in names] if feet else []
        start_xy = [d.site_xpos[s][:2].tolist() for s in self.foot_sites] if feet else []
        eq_stats = stats[len(self.foot_sites):]
        stats = stats[:len(self.foot_sites)]
        lift_force = LIFT_FRACTION * self.weight
        xfrc = d.xfrc_applied
        qfrc = d.qfrc_applied
        active = [(kind, a, b, dirn, A) for (kind, a, b, dirn), A in zip(self.dist, push) if A != 0.0]
        dev = 0.0
        for k in range(samples + 1):
            t = k * dt
            dq, v = self.dq_v()
            if not (np.all(np.isfinite(dq)) and np.all(np.isfinite(v))):
                run.failure = (t, "the state is not finite")
                break
            dev = float(np.max(np.abs(dq)))
            run.deviation.append(dev)
            if dev > run.peak:
                run.peak = dev
            if dev > abort:
                run.failure = (t, f"fell: ‖q ⊖ q₀‖∞ = {dev:.3f} beyond {abort}")
                break
            if stats:
                self._feet(stats, start_xy, t, lift_force, k == 0)
            if eq_stats:
                self._eq_feet(eq_stats, t, k == 0)
            if record_every and k % record_every == 0:
                run.t_rec.append(t)
                run.q_rec.append(dq.tolist())
            np.dot(cq, dq, out=y)
            y += cv @ (v - v0)
            y += y_op
            rc = crate.step()
            if rc != 0:
                run.failure = (t, f"controller step refused the sample (code {rc})")
                break
            tau = u
            if np.any(np.abs(tau) >= effort):
                run.limit_hit = True
                tau = np.clip(tau, -effort, effort)
            pt = float(np.max(np.abs(tau))) if len(tau) else 0.0
            if pt > run.peak_torque:
                run.peak_torque = pt
            if k == samples:
                break
            d.ctrl[self.act] = tau
            if active:
                # w at the middle of the sample, held over it: the impulse of A·e^(−t) over
                # each sample to a relative O(T²/24) (4e-8 at 1 kHz).
                e = math.exp(-(t + 0.5 * dt))
                for kind, a, b, dirn, A in active:
                    if kind == "force":
                        xfrc[b] = 0.0
                    else:
                        qfrc[a] = 0.0
                for kind, a, b, dirn, A in active:
                    if kind == "force":
                        f = (A * e) * dirn
                        xfrc[b, :3] += f
                        if self.arm[a]:
                            r = d.site_xpos[a] - d.xipos[b]
                            xfrc[b, 3] += r[1] * f[2] - r[2] * f[1]
                            xfrc[b, 4] += r[2] * f[0] - r[0] * f[2]
                            xfrc[b, 5] += r[0] * f[1] - r[1] * f[0]
                    else:
                        qfrc[a] += A * e
            mujoco.mj_step(m, d, sub)
            if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
                run.failure = (t, "MuJoCo: bad acceleration (simulation unstable)")
                break
        run.final = run.deviation[-1] if run.deviation else float("nan")
        _, v = self.dq_v()
        run.final_vmax = float(np.max(np.abs(v)))
        xfrc[:] = 0
        qfrc[:] = 0
        for fs, xy0, s in zip(stats, start_xy, self.foot_sites):
            fs.final_moved = float(np.linalg.norm(d.site_xpos[s][:2] - np.array(xy0)))
        run.feet = stats + eq_stats
        return run

    def _eq_feet(self, stats, t, first):
        """A bolted foot's force from its equality constraint: normal (world z; negative is
        a pull the floor could not give) and |tangential| / normal."""
        d = self.d
        rows = np.nonzero(d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY)[0]
        ids = d.efc_id[rows]
        for fs, eqs in zip(stats, self.eq_feet):
            f = np.zeros(3)
            found = False
            for eid, k in eqs:
                r = rows[ids == eid]
                if k is None and len(r) >= 3:
                    f += d.efc_force[r[:3]]
                    found = True
                elif k is not None and len(r) >= 1:
                    f[k] += d.efc_force[r[0]]
                    found = True
            if not found:
                continue
            fn = float(f[2])
            if first:
                fs.rest_fn = fn
            fs.min_fn = min(fs.min_fn, fn)
            if fn > 0:
                ratio = math.hypot(f[0], f[1]) / fn
                if ratio > fs.max_ratio:
                    fs.max_ratio = ratio
            else:
                fs.max_ratio = math.inf

    def _feet(self, stats, start_xy, t, lift_force, first):
        """Contact forces of each foot (summed over its contacts, world axes), and its slip:
        the tangential velocity of the contact points relative to the floor (a rolling
        sphere's contact point does not slip), integrated over the run."""
        m, d = self.m, self.d
        nf = len(stats)
        cop = [[0.0, 0.0, 0.0] for _ in range(nf)]
        fz = [0.0] * nf
        fx = [0.0] * nf
        fy = [0.0] * nf
        speed = [0.0] * nf
        n = d.ncon
        if n:
            con = d.contact
            fog = self._foot_of_geom_list
            g1, g2, adr = con.geom1.tolist(), con.geom2.tolist(), con.efc_address.tolist()
            frames = None
            if self._elliptic:
                ef, ev = d.efc_force, d.efc_vel
            for i in range(n):
                fi = fog[g1[i]]
                if fi < 0:
                    fi = fog[g2[i]]
                if fi < 0 or adr[i] < 0:
                    continue
                if frames is None:
                    frames = con.frame.tolist()
                fr = frames[i]  # normal, tangent 1, tangent 2 (world), row-major
                a = adr[i]
                if self._elliptic:
                    fn, f1, f2 = float(ef[a]), float(ef[a + 1]), float(ef[a + 2])
                    sp = math.hypot(float(ev[a + 1]), float(ev[a + 2]))
                else:
                    f6 = self._f6
                    mujoco.mj_contactForce(m, d, i, f6)
                    fn, f1, f2 = float(f6[0]), float(f6[1]), float(f6[2])
                    g = g1[i] if fog[g1[i]] >= 0 else g2[i]
                    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_GEOM, g, self._v6, 0)
                    w, v = self._v6[:3], self._v6[3:]
                    vp = v + np.cross(w, con.pos[i] - d.geom_xpos[g])
                    sp = math.hypot(float(vp @ np.array(fr[3:6])), float(vp @ np.array(fr[6:9])))
                fz[fi] += fn
                if self._sole[fi] is not None:
                    pos = con.pos[i]
                    cp = cop[fi]
                    cp[0] += fn * pos[0]
                    cp[1] += fn * pos[1]
                    cp[2] += fn * pos[2]
                fx[fi] += f1 * fr[3] + f2 * fr[6]
                fy[fi] += f1 * fr[4] + f2 * fr[7]
                if sp > speed[fi]:
                    speed[fi] = sp
        dt = self.dt
        sx = d.site_xpos
        for i, fs in enumerate(stats):
            fn = fz[i]
            if first:
                fs.rest_fn = fn
            if fn < fs.min_fn:
                fs.min_fn = fn
            if fn > lift_force:
                r = math.hypot(fx[i], fy[i]) / fn
                if r > fs.max_ratio:
                    fs.max_ratio = r
            elif fs.lift_t is None and not first:
                fs.lift_t = t
            sole = self._sole[i]
            if sole is not None:
                if fs.max_cop is None:
                    fs.max_cop = 0.0
                if fn > lift_force:
                    g, hx, hy = sole
                    c = np.array(cop[i]) / fn - d.geom_xpos[g]
                    ax = d.geom_xmat[g].reshape(3, 3)
                    e = max(abs(float(c @ ax[:, 0])) / hx, abs(float(c @ ax[:, 1])) / hy)
                else:
                    e = 1.0  # lifted: on (past) an edge
                if e > fs.max_cop:
                    fs.max_cop = e
                if fs.tip_t is None and e >= 0.98 and not first:
                    fs.tip_t = t
            fs.max_slip += speed[i] * dt
            if fs.slide_t is None and fs.max_slip > SLIDE_DISTANCE:
                fs.slide_t = t
            p = sx[self.foot_sites[i]].tolist()
            moved = math.hypot(p[0] - start_xy[i][0], p[1] - start_xy[i][1])
            if moved > fs.max_moved:
                fs.max_moved = moved
