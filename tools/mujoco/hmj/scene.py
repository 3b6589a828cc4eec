"""URDF + spec → an MJCF scene, in one of two modes:

* ``pins``: every constraint an equality constraint (bolted feet, hinfgen's own plant);
* ``floor``: a floor plane, the ground constraints (feet) replaced by foot geoms touching
  it (a 5 mm sphere at a pinned point, a box for a weld's sole) with friction μ; true
  bilateral constraints (a fixed end effector) stay equality constraints.

The body tree is the URDF's, one MuJoCo body per link (fixed joints become bodies without
joints, so the rigid pieces and their inertias are hinfgen's), the joints named as in the
URDF, a free joint `root_joint` for `base = "floating"`. No URDF visual or collision
geometry is used (the meshes of the shipped robots are not in the repository): only the
feet collide, and only with the floor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

from .robot import (ROOT_JOINT, Constraint, Coord, Spec, Urdf, composite_com, hinfgen_coordinates,
                    mat_to_quat_wxyz, tangent_names, welded_links)

FOOT_RADIUS = 0.005  # m: a point foot is a sphere of this radius centred on the pinned point
SOLE_THICKNESS = 0.005  # m: a weld's sole is a box this thick, its bottom face through the point
TENDON_LENGTH = 100.0  # m: anchor distance of a one-axis (tendon) equality row
ROTATION_ARM = 0.1  # m: offset of the point whose one axis holds one rotation row
MASSLESS_MASS = 1e-9  # kg, for a massless link that a joint moves (MuJoCo needs a mass)
MASSLESS_INERTIA = 1e-12  # kg·m²
DEFAULT_SOLE = ((-0.05, 0.05), (-0.02, 0.02))  # m: a weld without a `sole` key (10 × 4 cm)

# Contact and equality softness (see README, "Modelling choices").
CONTACT_SOLREF = (0.002, 1.0)
CONTACT_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
EQUALITY_SOLREF = (0.001, 1.0)
EQUALITY_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)


def _physical(i: np.ndarray) -> bool:
    """Whether principal moments satisfy the triangle inequality (hinfgen's tolerance)."""
    m = np.sort(np.linalg.eigvalsh(0.5 * (i + i.T)))
    return m[0] + m[1] >= m[2] - 1e-6 * max(np.abs(m).max(), 1e-300)


def summed_pieces(urdf: Urdf) -> tuple[dict, set]:
    """The rigid pieces (a moving link and the links welded to it) holding a link whose own
    inertia no rigid body has (ANYmal C's camera housings): MuJoCo checks every body's
    inertia, so such a piece gets its summed inertia on its moving body, as hinfgen's model
    has it, and its welded links none. Returns {top: (mass, com, inertia)} in the top's
    frame, and the links whose inertia went into a top."""
    tops = {urdf.root} | {j.child for js in urdf.children.values() for j in js if j.type != "fixed"}
    pieces, moved = {}, set()
    for top in tops:
        parts = welded_links(urdf, top)
        if all(urdf.links[n].mass <= 0 or _physical(urdf.links[n].inertia) for n, _, _ in parts):
            continue
        m = sum(urdf.links[n].mass for n, _, _ in parts)
        c = sum(urdf.links[n].mass * (p + r @ urdf.links[n].com) for n, r, p in parts) / m
        inertia = np.zeros((3, 3))
        for n, r, p in parts:
            lk = urdf.links[n]
            d = p + r @ lk.com - c
            inertia += r @ lk.inertia @ r.T + lk.mass * (d @ d * np.eye(3) - np.outer(d, d))
        pieces[top] = (m, c, inertia)
        moved |= {n for n, _, _ in parts if n != top}
    return pieces, moved


def _f(x) -> str:
    return " ".join(repr(float(v)) for v in np.atleast_1d(x))


@dataclass
class Options:
    timestep: float
    mode: str  # "pins" | "floor"
    friction: float | None = None  # override every foot's μ
    cone: str = "elliptic"
    impratio: float = 1.0
    default_sole: tuple = DEFAULT_SOLE
    floor_raise: float = 0.0  # m, added to the floor height (penetration calibration)
    contact_solref: tuple = CONTACT_SOLREF


@dataclass
class Foot:
    constraint: Constraint
    geom_names: list[str]
    site: str
    friction: float
    shape: str  # "sphere" | "sole"
    sole: tuple | None
    sole_source: str  # "spec" | "default" | ""


@dataclass
class Scene:
    model: mujoco.MjModel
    xml: str
    urdf: Urdf
    spec: Spec
    coords: list[Coord]
    nq: int
    nv: int
    mode: str
    feet: list[Foot]
    pinned_feet: list[Constraint]  # pins mode: the ground constraints, held by equalities
    equalities: list[str]
    floor_z: float
    disturbance_sites: list[str | None]
    notes: list[str] = field(default_factory=list)
    # index maps hinfgen → MuJoCo
    hinge_q: np.ndarray = None  # hinfgen q index of each 1-DoF coordinate
    hinge_v: np.ndarray = None
    mj_q: np.ndarray = None  # MuJoCo qpos address of the same
    mj_v: np.ndarray = None
    free: list = None  # (hinfgen idx_q, idx_v, mj qposadr, mj dofadr)
    damping: np.ndarray = None  # per MuJoCo dof
    actuated_dofs: np.ndarray = None  # MuJoCo dof of each actuator (ACTUATOR order)


class _Writer:
    def __init__(self):
        self.lines = []
        self.ind = 0

    def open(self, tag, **a):
        self.lines.append("  " * self.ind + f"<{tag}{_attrs(a)}>")
        self.ind += 1

    def close(self, tag):
        self.ind -= 1
        self.lines.append("  " * self.ind + f"</{tag}>")

    def leaf(self, tag, **a):
        self.lines.append("  " * self.ind + f"<{tag}{_attrs(a)}/>")

    def comment(self, text):
        self.lines.append("  " * self.ind + f"<!-- {text} -->")

    def text(self):
        return "\n".join(self.lines) + "\n"


def _attrs(a):
    out = ""
    for k, v in a.items():
        if v is None:
            continue
        k = k.rstrip("_")
        out += f' {k}="{v}"'
    return out


def _write(urdf: Urdf, spec: Spec, opts: Options, q0_base: tuple | None, world_sites: dict,
           feet: list, floor_z: float | None, equalities: list, dist_sites: dict, site_frames: dict,
           tendons: list = (), key_qpos=None) -> str:
    """The MJCF text. `site_frames[link]` lists (name, pos, quat) sites on a link;
    `feet` lists (link, kind, pos|box, friction, name); `equalities` MJCF equality lines."""
    w = _Writer()
    w.comment(f"Generated by tools/mujoco from {urdf.name} + {spec.path.name} ({opts.mode}). Do not edit.")
    w.open("mujoco", model=f"{urdf.name}_{opts.mode}")
    w.leaf("compiler", angle="radian", inertiafromgeom="false", autolimits="true")
    w.leaf("option", timestep=repr(opts.timestep), gravity=_f(spec.gravity), integrator="implicitfast",
           cone=opts.cone, impratio=repr(opts.impratio), solver="Newton", iterations="100", jacobian="dense",
           tolerance="1e-12", ls_tolerance="1e-6")
    w.open("default")
    w.leaf("geom", contype="0", conaffinity="0", density="0", mass="0")
    w.close("default")
    w.open("worldbody")
    if floor_z is not None:
        w.leaf("geom", name="floor", type="plane", pos=_f([0, 0, floor_z]), size="0 0 1",
               rgba="0.8 0.8 0.8 1")
    for name, (pos, quat) in world_sites.items():
        w.leaf("site", name=name, pos=_f(pos), quat=_f(quat), size="0.005")

    pieces, moved = summed_pieces(urdf)

    def link_contents(link, moving=False):
        lk = urdf.links[link]
        if link in pieces:
            m, c, i = pieces[link]
            w.leaf("inertial", pos=_f(c), mass=repr(m),
                   fullinertia=_f([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]))
        elif link in moved:
            pass
        elif lk.mass > 0:
            i = lk.inertia
            w.leaf("inertial", pos=_f(lk.com), mass=repr(lk.mass),
                   fullinertia=_f([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]))
        elif moving:
            # MuJoCo refuses a moving body without mass (the quadruped's massless base_x_link
            # between two base joints); hinfgen's model only needs the subtree's. 1e-9 kg
            # and 1e-12 kg·m² change nothing measurable (the robots weigh 1-30 kg).
            w.leaf("inertial", pos="0 0 0", mass=repr(MASSLESS_MASS), diaginertia=_f([MASSLESS_INERTIA] * 3))
        for name, pos, quat in site_frames.get(link, []):
            w.leaf("site", name=name, pos=_f(pos), quat=_f(quat), size="0.004")
        for f in feet:
            if f[0] != link:
                continue
            _, kind, geo, mu, gname = f
            common = dict(rgba="0.9 0.3 0.2 1")
            if kind == "sphere":
                w.leaf("geom", name=gname, type="sphere", size=repr(FOOT_RADIUS), pos=_f(geo), **common)
            else:
                center, half, quat = geo
                w.leaf("geom", name=gname, type="box", size=_f(half), pos=_f(center), quat=_f(quat), **common)

    def body(joint):
        child = joint.child
        w.open("body", name=child, pos=_f(joint.xyz), quat=_f(mat_to_quat_wxyz(joint.rot)))
        if joint.type in ("revolute", "continuous"):
            w.leaf("joint", name=joint.name, type="hinge", axis=_f(joint.axis / np.linalg.norm(joint.axis)),
                   damping=repr(joint.damping) if joint.damping else None)
        elif joint.type == "prismatic":
            w.leaf("joint", name=joint.name, type="slide", axis=_f(joint.axis / np.linalg.norm(joint.axis)),
                   damping=repr(joint.damping) if joint.damping else None)
        elif joint.type == "floating":
            w.leaf("freejoint", name=joint.name)
        link_contents(child, moving=joint.type != "fixed")
        for j in urdf.children[child]:
            body(j)
        w.close("body")

    if spec.floating:
        pos, quat = q0_base
        w.open("body", name=urdf.root, pos=_f(pos), quat=_f(quat))
        w.leaf("freejoint", name=ROOT_JOINT)
        link_contents(urdf.root, moving=True)
        for j in urdf.children[urdf.root]:
            body(j)
        w.close("body")
    else:
        # The URDF's root link is the world: its sites are world sites, its inertia unused.
        for name, pos, quat in site_frames.get(urdf.root, []):
            w.leaf("site", name=name, pos=_f(pos), quat=_f(quat), size="0.004")
        for j in urdf.children[urdf.root]:
            body(j)
    w.close("worldbody")
    if spec.actuated:
        w.open("actuator")
        for a in spec.actuated:
            w.leaf("motor", name=a, joint=a, gear="1")
        w.close("actuator")
    if tendons:
        w.open("tendon")
        for tname, a, b in tendons:
            w.open("spatial", name=tname, width="0.001")
            w.leaf("site", site=a)
            w.leaf("site", site=b)
            w.close("spatial")
        w.close("tendon")
    if feet and floor_z is not None:
        # Explicit pairs: each foot touches only the floor, with exactly its own μ (no
        # geom-friction mixing), elliptic cone over condim 3 (two tangential directions).
        w.open("contact")
        for f in feet:
            mu = f[3]
            w.leaf("pair", name=f[4], geom1=f[4], geom2="floor", condim="3",
                   friction=_f([mu, mu, 0.005, 0.0001, 0.0001]),
                   solref=_f(opts.contact_solref), solimp=_f(CONTACT_SOLIMP))
        w.close("contact")
    if equalities:
        w.open("equality")
        for e in equalities:
            w.lines.append("  " * w.ind + e)
        w.close("equality")
    if key_qpos is not None:
        w.open("keyframe")
        w.leaf("key", name="q0", qpos=_f(key_qpos))
        w.close("keyframe")
    w.close("mujoco")
    return w.text()


def _link_sites(urdf: Urdf, spec: Spec):
    """Sites for every constraint point (and a tie's other point) and force disturbance."""
    sites: dict[str, list] = {}
    ident = (1.0, 0.0, 0.0, 0.0)
    for c in spec.constraints:
        if c.kind in ("pin", "weld", "tie"):
            sites.setdefault(c.link, []).append((f"c_{c.name}", c.point, ident))
        if c.kind == "tie":
            op = np.array([float(x) for x in c.raw.get("other_point", [0, 0, 0])])
            sites.setdefault(c.raw["other_link"], []).append((f"c_{c.name}_other", op, ident))
    dist_sites = {}
    for k, d in enumerate(spec.disturbances):
        if d.kind == "force":
            p = composite_com(urdf, d.link) if isinstance(d.point, str) else d.point
            name = f"w_{d.name}"
            sites.setdefault(d.link, []).append((name, p, ident))
            dist_sites[k] = name
    return sites, dist_sites


def q_hinfgen_to_mujoco(coords, m: mujoco.MjModel, q: np.ndarray) -> np.ndarray:
    qpos = m.qpos0.copy()
    for c in coords:
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, c.name)
        a = m.jnt_qposadr[jid]
        if c.kind == "free":
            x, y, z, qx, qy, qz, qw = q[c.idx_q:c.idx_q + 7]
            qpos[a:a + 7] = [x, y, z, qw, qx, qy, qz]
        else:
            qpos[a] = q[c.idx_q]
    return qpos


def build(urdf: Urdf, spec: Spec, q0: np.ndarray, opts: Options) -> Scene:
    coords, nq, nv = hinfgen_coordinates(urdf, spec.floating)
    if len(q0) != nq:
        raise ValueError(f"design q0 has {len(q0)} entries, hinfgen's model of the URDF has nq = {nq}")
    notes = list(urdf.notes)
    sites, dist_sites = _link_sites(urdf, spec)
    q0_base = None
    if spec.floating:
        x, y, z, qx, qy, qz, qw = q0[0:7]
        q0_base = (np.array([x, y, z]), np.array([qw, qx, qy, qz]))

    # Pass 1: the robot alone, for the world poses of the constraint points at q0.
    xml1 = _write(urdf, spec, opts, q0_base, {}, [], None, [], dist_sites, sites)
    m1 = mujoco.MjModel.from_xml_string(xml1)
    d1 = mujoco.MjData(m1)
    d1.qpos[:] = q_hinfgen_to_mujoco(coords, m1, q0)
    mujoco.mj_kinematics(m1, d1)

    def site_pose(name):
        sid = mujoco.mj_name2id(m1, mujoco.mjtObj.mjOBJ_SITE, name)
        return d1.site_xpos[sid].copy(), d1.site_xmat[sid].reshape(3, 3).copy()

    # the same points at MuJoCo's reference configuration qpos0 (tendon equalities are
    # written relative to it)
    d0 = mujoco.MjData(m1)
    mujoco.mj_kinematics(m1, d0)

    def site_pose0(name):
        sid = mujoco.mj_name2id(m1, mujoco.mjtObj.mjOBJ_SITE, name)
        return d0.site_xpos[sid].copy(), d0.site_xmat[sid].reshape(3, 3).copy()

    rows = []
    world_sites = {}
    equalities = []
    feet_geo = []
    feet = []
    lowest = []
    eq_attr = f'solref="{_f(EQUALITY_SOLREF)}" solimp="{_f(EQUALITY_SOLIMP)}"'
    for c in spec.constraints:
        ground = c.contact == "ground" and opts.mode == "floor"
        if c.kind in ("pin", "weld"):
            p, r = site_pose(f"c_{c.name}")
        if ground:
            if c.kind not in ("pin", "weld"):
                raise ValueError(f"constraint `{c.name}`: contact = \"ground\" needs kind pin or weld")
            mu = opts.friction if opts.friction is not None else c.friction
            if c.kind == "pin":
                gname = f"foot_{c.name}"
                feet_geo.append((c.link, "sphere", c.point, mu, gname))
                feet.append(Foot(c, [gname], f"c_{c.name}", mu, "sphere", None, ""))
                lowest.append((c.name, p[2] - FOOT_RADIUS))
            else:
                sole, src = (c.sole, "spec") if c.sole is not None else (opts.default_sole, "default")
                if src == "default":
                    notes.append(f"weld `{c.name}` has no `sole` key: its foot is a default "
                                 f"{(sole[0][1]-sole[0][0])*100:g} × {(sole[1][1]-sole[1][0])*100:g} cm box "
                                 "(--sole LX,LY to change it)")
                (x0, x1), (y0, y1) = sole
                # The sole lies flat on the ground at q0: a frame at the weld's point with z up
                # and x along the link's x axis projected on the ground (the link frame itself
                # when the link is level at q0); x, y ranges are measured in it from the point.
                ez = np.array([0.0, 0.0, 1.0])
                hx = r[:, 0] - (r[:, 0] @ ez) * ez
                if np.linalg.norm(hx) < 1e-6:
                    hx = r[:, 1] - (r[:, 1] @ ez) * ez
                hx /= np.linalg.norm(hx)
                r_sole = np.column_stack([hx, np.cross(ez, hx), ez])  # world
                r_ls = r.T @ r_sole  # sole frame in the link frame
                half = np.array([(x1 - x0) / 2, (y1 - y0) / 2, SOLE_THICKNESS / 2])
                center = c.point + r_ls @ np.array([(x0 + x1) / 2, (y0 + y1) / 2, SOLE_THICKNESS / 2])
                gname = f"foot_{c.name}"
                feet_geo.append((c.link, "sole", (center, half, mat_to_quat_wxyz(r_ls)), mu, gname))
                feet.append(Foot(c, [gname], f"c_{c.name}", mu, "sole", sole, src))
                lowest.append((c.name, p[2]))
                if abs(r[2, 2]) < 0.999:
                    notes.append(f"weld `{c.name}`: the link's z axis is {math.degrees(math.acos(min(1.0, abs(r[2, 2])))):.1f}° "
                                 "from vertical at q0; its sole is laid flat on the ground (x along the link's x "
                                 "projected on the ground)")
            continue
        # An equality constraint.
        full = (c.kind in ("pin", "tie") and set(c.axes) == {"x", "y", "z"}) or \
            (c.kind == "weld" and set(c.axes) == {"x", "y", "z", "rx", "ry", "rz"})
        if c.kind in ("pin", "weld"):
            tgt = p.copy()
            if c.target is not None:
                for k, ax in enumerate("xyz"):
                    if ax in c.axes and k < len(c.target):
                        tgt[k] = c.target[k]
        if c.kind in ("pin", "weld") and not full:
            # hinfgen's rows exactly: one tendon-length equality per held axis (below).
            p0, r0 = site_pose0(f"c_{c.name}")
            for ax in c.axes:
                if ax in "xyz":
                    k = "xyz".index(ax)
                    rows.append((c, ax, f"c_{c.name}", tgt, k, p0))
                else:
                    # rotation about world axis k: the point offset by ℓ along e_i, held along
                    # e_j ((i, j, k) cyclic), with the point itself held along e_j
                    k = "xyz".index(ax[1])
                    i, j = (k + 1) % 3, (k + 2) % 3
                    off = np.zeros(3)
                    off[i] = ROTATION_ARM
                    local = c.point + r.T @ off
                    sname = f"c_{c.name}_{ax}"
                    sites.setdefault(c.link, []).append((sname, local, (1.0, 0.0, 0.0, 0.0)))
                    rows.append((c, ax, sname, tgt + off, j, p0 + r0 @ (r.T @ off)))
                    if "xyz"[j] not in c.axes:
                        notes.append(f"constraint `{c.name}`: row {ax} is held through a point whose "
                                     f"{'xyz'[j]} is not held: MuJoCo's row differs from hinfgen's")
            continue
        if c.kind == "pin":
            world_sites[f"t_{c.name}"] = (tgt, (1.0, 0, 0, 0))
            equalities.append(f'<connect name="{c.name}" site1="c_{c.name}" site2="t_{c.name}" {eq_attr}/>')
        elif c.kind == "weld":
            world_sites[f"t_{c.name}"] = (tgt, mat_to_quat_wxyz(r))
            equalities.append(f'<weld name="{c.name}" site1="c_{c.name}" site2="t_{c.name}" {eq_attr}/>')
        elif c.kind == "tie":
            if c.target is not None and np.any(np.abs(c.target) > 0):
                notes.append(f"tie `{c.name}`: a nonzero target is not modelled (points held together)")
            if not full:
                notes.append(f"tie `{c.name}` holds {c.axes}; the MuJoCo connect holds every axis")
            equalities.append(f'<connect name="{c.name}" site1="c_{c.name}" site2="c_{c.name}_other" {eq_attr}/>')
        elif c.kind == "joint":
            jn = c.raw["joint"]
            jid = mujoco.mj_name2id(m1, mujoco.mjtObj.mjOBJ_JOINT, jn)
            val = float(c.target[0]) if c.target is not None else d1.qpos[m1.jnt_qposadr[jid]]
            equalities.append(f'<joint name="{c.name}" joint1="{jn}" polycoef="{val!r} 0 0 0 0" {eq_attr}/>')
    # Tendon rows: a straight tendon from a world anchor TENDON_LENGTH away along −e_k to
    # the point, its length held: to first order exactly the point's e_k coordinate (the
    # second-order error of a lateral offset δ is δ²/2L: 5e-7 m at δ = 1 cm).
    tendons = []
    for c, ax, sname, world_pt, k, p_qpos0 in rows:
        tname = f"{c.name}.{ax}"
        anchor = world_pt.copy()
        anchor[k] -= TENDON_LENGTH
        aname = f"a_{c.name}_{ax}"
        world_sites[aname] = (anchor, (1.0, 0, 0, 0))
        tendons.append((tname, aname, sname))
        # MuJoCo's tendon equality holds length − length(qpos0) = a0
        a0 = TENDON_LENGTH - float(np.linalg.norm(p_qpos0 - anchor))
        equalities.append(f'<tendon name="{tname}" tendon1="{tname}" polycoef="{a0!r} 0 0 0 0" {eq_attr}/>')
    floor_z = None
    if opts.mode == "floor" and feet:
        floor_z = min(z for _, z in lowest)
        for name, z in lowest:
            if z - floor_z > 1e-3:
                notes.append(f"foot `{name}` is {1000 * (z - floor_z):.1f} mm above the floor at q0")
        floor_z += opts.floor_raise
    if opts.mode == "floor" and not feet:
        notes.append("no ground constraint: the floor scene is the pins scene")
    xml = _write(urdf, spec, opts, q0_base, world_sites, feet_geo, floor_z, equalities, dist_sites, sites,
                 tendons, key_qpos=d1.qpos.copy())
    m = mujoco.MjModel.from_xml_string(xml)
    pinned = [c for c in spec.constraints if c.contact == "ground" and opts.mode == "pins"]
    sc = Scene(m, xml, urdf, spec, coords, nq, nv, opts.mode, feet, pinned, equalities,
               floor_z if floor_z is not None else float("nan"),
               [dist_sites.get(k) for k in range(len(spec.disturbances))], notes)
    _index(sc)
    return sc


def _index(sc: Scene):
    m = sc.model
    hq, hv, mq, mv, free = [], [], [], [], []
    for c in sc.coords:
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, c.name)
        if jid < 0:
            raise ValueError(f"joint `{c.name}` missing from the MuJoCo model")
        if c.kind == "free":
            free.append((c.idx_q, c.idx_v, m.jnt_qposadr[jid], m.jnt_dofadr[jid]))
        else:
            hq.append(c.idx_q)
            hv.append(c.idx_v)
            mq.append(m.jnt_qposadr[jid])
            mv.append(m.jnt_dofadr[jid])
    sc.hinge_q, sc.hinge_v = np.array(hq, dtype=int), np.array(hv, dtype=int)
    sc.mj_q, sc.mj_v = np.array(mq, dtype=int), np.array(mv, dtype=int)
    sc.free = free
    damp = np.zeros(m.nv)
    for c in sc.coords:
        if c.joint is not None and c.kind != "free":
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, c.name)
            damp[m.jnt_dofadr[jid]] = c.joint.damping
    sc.damping = damp
    acts = []
    for a in sc.spec.actuated:
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, a)
        if jid < 0:
            raise ValueError(f"actuated joint `{a}` is not a movable joint of the URDF")
        acts.append(m.jnt_dofadr[jid])
    sc.actuated_dofs = np.array(acts, dtype=int)


def tangent(sc: Scene) -> list[str]:
    return tangent_names(sc.coords)
