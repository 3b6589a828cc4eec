"""The robot as hinfgen sees it: URDF links and joints, the spec's keys this tool needs,
and hinfgen's coordinate order (depth-first, children in document order, as
src/model.rs builds it; `base = "floating"` puts Pinocchio's free-flyer `root_joint`
first).

Only the standard library and numpy: this module reads files, it does not touch MuJoCo.
"""
from __future__ import annotations

import ast
import math
import operator
import tomllib
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

ROOT_JOINT = "root_joint"


# ---------------------------------------------------------------------------------------
# Small geometry helpers
# ---------------------------------------------------------------------------------------

def rpy_matrix(rpy) -> np.ndarray:
    """URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def mat_to_quat_wxyz(r: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    t = np.trace(r)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        q = [0.25 * s, (r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s]
    elif r[0, 0] > r[1, 1] and r[0, 0] > r[2, 2]:
        s = math.sqrt(1.0 + r[0, 0] - r[1, 1] - r[2, 2]) * 2
        q = [(r[2, 1] - r[1, 2]) / s, 0.25 * s, (r[0, 1] + r[1, 0]) / s, (r[0, 2] + r[2, 0]) / s]
    elif r[1, 1] > r[2, 2]:
        s = math.sqrt(1.0 + r[1, 1] - r[0, 0] - r[2, 2]) * 2
        q = [(r[0, 2] - r[2, 0]) / s, (r[0, 1] + r[1, 0]) / s, 0.25 * s, (r[1, 2] + r[2, 1]) / s]
    else:
        s = math.sqrt(1.0 + r[2, 2] - r[0, 0] - r[1, 1]) * 2
        q = [(r[1, 0] - r[0, 1]) / s, (r[0, 2] + r[2, 0]) / s, (r[1, 2] + r[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q / np.linalg.norm(q)


# ---------------------------------------------------------------------------------------
# Spec expressions: numbers or strings such as "pi/4", "-2*pi/3" (src/spec/expr.rs)
# ---------------------------------------------------------------------------------------

_OPS = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul, ast.Div: operator.truediv}


def eval_expr(v) -> float:
    if isinstance(v, bool):
        raise ValueError(f"not a number: {v!r}")
    if isinstance(v, (int, float)):
        return float(v)
    if not isinstance(v, str):
        raise ValueError(f"not a number or expression: {v!r}")
    text = v.replace("π", "pi")

    def ev(n):
        if isinstance(n, ast.Expression):
            return ev(n.body)
        if isinstance(n, ast.Constant) and isinstance(n.value, (int, float)) and not isinstance(n.value, bool):
            return float(n.value)
        if isinstance(n, ast.Name) and n.id in ("pi", "PI"):
            return math.pi
        if isinstance(n, ast.BinOp) and type(n.op) in _OPS:
            return _OPS[type(n.op)](ev(n.left), ev(n.right))
        if isinstance(n, ast.UnaryOp) and isinstance(n.op, (ast.USub, ast.UAdd)):
            x = ev(n.operand)
            return -x if isinstance(n.op, ast.USub) else x
        raise ValueError(f"unsupported expression {v!r}")

    return ev(ast.parse(text, mode="eval"))


def numbers(v, n=None) -> np.ndarray:
    out = np.array([eval_expr(x) for x in v], dtype=float)
    if n is not None and len(out) != n:
        raise ValueError(f"expected {n} numbers, got {v!r}")
    return out


# ---------------------------------------------------------------------------------------
# URDF
# ---------------------------------------------------------------------------------------

@dataclass
class Link:
    name: str
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))  # link frame
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))  # about com, link axes


@dataclass
class UJoint:
    name: str
    type: str
    parent: str
    child: str
    xyz: np.ndarray
    rot: np.ndarray  # 3x3, child (joint) frame in parent link frame
    axis: np.ndarray
    effort: float | None
    damping: float


@dataclass
class Urdf:
    name: str
    links: dict[str, Link]
    link_order: list[str]
    joints: list[UJoint]
    root: str
    children: dict[str, list[UJoint]]  # document order
    parent_joint: dict[str, UJoint]
    notes: list[str]


def _vec(s, default):
    if s is None:
        return np.array(default, dtype=float)
    return np.array([float(x) for x in s.split()], dtype=float)


def read_urdf(path: Path) -> Urdf:
    tree = ET.parse(path)
    root = tree.getroot()
    if root.tag != "robot":
        raise ValueError(f"{path}: not a URDF (<robot> expected)")
    links: dict[str, Link] = {}
    order = []
    notes = []
    for le in root.findall("link"):
        name = le.get("name")
        link = Link(name)
        ie = le.find("inertial")
        if ie is not None:
            oe = ie.find("origin")
            xyz = _vec(oe.get("xyz") if oe is not None else None, [0, 0, 0])
            rpy = _vec(oe.get("rpy") if oe is not None else None, [0, 0, 0])
            me = ie.find("mass")
            link.mass = float(me.get("value")) if me is not None else 0.0
            ine = ie.find("inertia")
            if ine is not None:
                g = lambda k: float(ine.get(k, "0"))
                i = np.array([[g("ixx"), g("ixy"), g("ixz")], [g("ixy"), g("iyy"), g("iyz")], [g("ixz"), g("iyz"), g("izz")]])
            else:
                i = np.zeros((3, 3))
            r = rpy_matrix(rpy)
            link.com = xyz
            link.inertia = r @ i @ r.T
        links[name] = link
        order.append(name)
        if le.find("collision") is not None or le.find("visual") is not None:
            pass  # geometry is ignored: only the feet collide (see README)
    joints = []
    for je in root.findall("joint"):
        oe = je.find("origin")
        xyz = _vec(oe.get("xyz") if oe is not None else None, [0, 0, 0])
        rpy = _vec(oe.get("rpy") if oe is not None else None, [0, 0, 0])
        ae = je.find("axis")
        axis = _vec(ae.get("xyz") if ae is not None else None, [1, 0, 0])
        le_ = je.find("limit")
        effort = None
        if le_ is not None and le_.get("effort") is not None:
            e = float(le_.get("effort"))
            effort = e if (math.isfinite(e) and e > 0) else None
        de = je.find("dynamics")
        damping = float(de.get("damping", "0")) if de is not None else 0.0
        if je.find("mimic") is not None:
            notes.append(f"joint `{je.get('name')}` has a <mimic>: not modelled in MuJoCo (ignored)")
        joints.append(UJoint(je.get("name"), je.get("type"), je.find("parent").get("link"),
                             je.find("child").get("link"), xyz, rpy_matrix(rpy), axis, effort, damping))
    children = {n: [] for n in links}
    parent_joint = {}
    for j in joints:
        children[j.parent].append(j)
        parent_joint[j.child] = j
    roots = [n for n in order if n not in parent_joint]
    if len(roots) != 1:
        raise ValueError(f"{path}: {len(roots)} root links ({', '.join(roots)})")
    for j in joints:
        if j.type in ("planar", "spherical"):
            raise ValueError(f"joint `{j.name}`: type {j.type} is not supported by tools/mujoco")
    return Urdf(root.get("name", path.stem), links, order, joints, roots[0], children, parent_joint, notes)


# ---------------------------------------------------------------------------------------
# hinfgen's coordinates
# ---------------------------------------------------------------------------------------

@dataclass
class Coord:
    """One movable joint in hinfgen's order."""
    name: str
    kind: str  # "hinge", "slide", "free"
    idx_q: int
    idx_v: int
    joint: UJoint | None  # None for root_joint


def hinfgen_coordinates(urdf: Urdf, floating: bool) -> tuple[list[Coord], int, int]:
    """Movable joints in hinfgen's order: depth-first preorder, children in document
    order (src/model.rs `from_urdf`), root_joint first for a floating base."""
    coords = []
    nq = nv = 0
    if floating:
        coords.append(Coord(ROOT_JOINT, "free", 0, 0, None))
        nq, nv = 7, 6
    stack = list(reversed(urdf.children[urdf.root]))
    while stack:
        j = stack.pop()
        if j.type in ("revolute", "continuous", "prismatic"):
            kind = "slide" if j.type == "prismatic" else "hinge"
            coords.append(Coord(j.name, kind, nq, nv, j))
            nq += 1
            nv += 1
        elif j.type == "floating":
            if floating:
                raise ValueError("the URDF has a floating joint and the spec says base = \"floating\"")
            coords.append(Coord(j.name, "free", nq, nv, j))
            nq += 7
            nv += 6
        stack.extend(reversed(urdf.children[j.child]))
    return coords, nq, nv


def tangent_names(coords: list[Coord]) -> list[str]:
    out = []
    for c in coords:
        if c.kind == "free":
            out += [f"{c.name}.{s}" for s in ("x", "y", "z", "wx", "wy", "wz")]
        else:
            out.append(c.name)
    return out


def configuration_names(coords: list[Coord]) -> list[str]:
    out = []
    for c in coords:
        if c.kind == "free":
            out += [f"{c.name}.{s}" for s in ("x", "y", "z", "qx", "qy", "qz", "qw")]
        else:
            out.append(c.name)
    return out


def rigid_body_of(urdf: Urdf, link: str) -> str:
    """The link at the top of `link`'s rigid piece (climbing fixed joints)."""
    while link in urdf.parent_joint and urdf.parent_joint[link].type == "fixed":
        link = urdf.parent_joint[link].parent
    return link


def welded_links(urdf: Urdf, top: str) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Every link welded to `top` by fixed joints, with its placement (R, p) in `top`."""
    out = []
    stack = [(top, np.eye(3), np.zeros(3))]
    while stack:
        name, r, p = stack.pop()
        out.append((name, r, p))
        for j in urdf.children[name]:
            if j.type == "fixed":
                stack.append((j.child, r @ j.rot, p + r @ j.xyz))
    return out


def link_placement_in_body(urdf: Urdf, link: str) -> tuple[str, np.ndarray, np.ndarray]:
    top = rigid_body_of(urdf, link)
    for name, r, p in welded_links(urdf, top):
        if name == link:
            return top, r, p
    raise AssertionError


def composite_com(urdf: Urdf, link: str) -> np.ndarray:
    """The centre of mass of the rigid body `link` belongs to (the link plus every link
    welded to it, hinfgen's `point = "com"`), in `link`'s own frame."""
    top, r_l, p_l = link_placement_in_body(urdf, link)
    m_tot, c_tot = 0.0, np.zeros(3)
    for name, r, p in welded_links(urdf, top):
        lk = urdf.links[name]
        m_tot += lk.mass
        c_tot += lk.mass * (p + r @ lk.com)
    c_top = c_tot / m_tot if m_tot > 0 else np.zeros(3)
    return r_l.T @ (c_top - p_l)


# ---------------------------------------------------------------------------------------
# Spec
# ---------------------------------------------------------------------------------------

DEFAULT_FRICTION = 0.8


@dataclass
class Constraint:
    name: str
    kind: str  # pin, weld, tie, joint
    link: str | None
    point: np.ndarray
    axes: list[str]
    target: np.ndarray | None
    contact: str  # "ground" or "bilateral"
    contact_inferred: bool
    friction: float
    sole: tuple[tuple[float, float], tuple[float, float]] | None
    raw: dict


@dataclass
class Disturbance:
    name: str
    kind: str  # force | joint
    link: str | None
    point: str | np.ndarray
    direction: np.ndarray | None
    joint: str | None


@dataclass
class Spec:
    path: Path
    floating: bool
    gravity: np.ndarray
    actuated: list[str]
    constraints: list[Constraint]
    disturbances: list[Disturbance]
    sensors: list[dict]
    friction: float
    raw: dict


def unactuated_base(coords: list[Coord], urdf: Urdf, actuated: list[str]) -> bool:
    """Whether the robot's root is free to move: a free flyer, or a chain of unactuated
    joints from the root (the quadruped's planar base x, z, pitch)."""
    if any(c.kind == "free" for c in coords):
        return True
    first = urdf.children[urdf.root]
    movable = [j for j in first if j.type != "fixed"]
    return bool(movable) and all(j.name not in actuated for j in movable)


def read_spec(path: Path, urdf: Urdf) -> Spec:
    raw = tomllib.loads(path.read_text())
    floating = raw.get("base", "fixed") == "floating"
    gravity = numbers(raw.get("gravity", [0, 0, -9.81]), 3)
    actuated = list(raw.get("actuated", []))
    top_friction = float(raw.get("friction", DEFAULT_FRICTION))
    coords, _, _ = hinfgen_coordinates(urdf, floating)
    free_base = unactuated_base(coords, urdf, actuated)
    cons = []
    for c in raw.get("constraint", []):
        kind = c.get("kind")
        axes = list(c.get("axes", ["x", "y", "z", "rx", "ry", "rz"] if kind == "weld" else []))
        contact = c.get("contact")
        inferred = contact is None
        if contact is None:
            # No `contact` key: a pin or weld holding z on a robot whose base is free is a
            # foot on the ground; anything else is a true bilateral constraint.
            contact = "ground" if (free_base and kind in ("pin", "weld") and "z" in axes) else "bilateral"
        if contact not in ("ground", "bilateral"):
            raise ValueError(f"constraint `{c.get('name')}`: contact = {contact!r} (\"ground\" or \"bilateral\")")
        sole = None
        if "sole" in c:
            s = c["sole"]
            sole = (tuple(numbers(s["x"], 2)), tuple(numbers(s["y"], 2)))
        tgt = c.get("target")
        cons.append(Constraint(
            name=c.get("name"), kind=kind, link=c.get("link"),
            point=numbers(c.get("point", [0, 0, 0]), 3), axes=axes,
            target=None if tgt is None or not isinstance(tgt, list) else numbers(tgt),
            contact=contact, contact_inferred=inferred,
            friction=float(c.get("friction", top_friction)), sole=sole, raw=c))
    dists = []
    for d in raw.get("disturbance", []):
        pt = d.get("point", [0, 0, 0])
        dists.append(Disturbance(
            name=d.get("name"), kind=d.get("kind"), link=d.get("link"),
            point="com" if pt == "com" else numbers(pt, 3),
            direction=numbers(d["direction"], 3) if "direction" in d else None,
            joint=d.get("joint")))
    return Spec(path, floating, gravity, actuated, cons, dists, list(raw.get("sensor", [])), top_friction, raw)
