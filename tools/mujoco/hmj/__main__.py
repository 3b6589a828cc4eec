"""tools/mujoco: the generated controller crate on MuJoCo, bolted (pins) and on a floor.

    python -m hmj ROBOT.urdf [--spec S] [--design DIR] [--pins] [--short] [--json] ...

(run.sh sets up the environment and calls this). See README.md.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import math
import multiprocessing as mp
import os
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

from . import experiments as ex
from . import harness, robot, scene
from .sim import Simulator

HERE = Path(__file__).resolve().parent.parent  # tools/mujoco
REPO = HERE.parent.parent


def log(*a):
    print(*a, file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------------------
# Arguments and inputs
# ---------------------------------------------------------------------------------------

def parse_args(argv):
    p = argparse.ArgumentParser(prog="tools/mujoco/run.sh", description=(
        "Runs a hinfgen-generated controller crate, unmodified, on MuJoCo: with every "
        "constraint an equality (--pins: hinfgen's bolted plant) and on a floor with friction, "
        "and prints hinfgen's push and mass figures side by side."))
    p.add_argument("urdf", type=Path)
    p.add_argument("--spec", type=Path, help="spec TOML (default: the URDF's path with .toml)")
    p.add_argument("--design", type=Path, help="generated crate directory or its design.json "
                   "(default: generated/<urdf stem> of the repository)")
    p.add_argument("--pins", action="store_true", help="bolted feet only (no floor runs)")
    p.add_argument("--short", action="store_true", help="quick check: pins only re-run hinfgen's own "
                   "brackets, the floor bisections are coarser (3 push, 2 mass)")
    p.add_argument("--json", action="store_true", help="machine-readable output on stdout")
    p.add_argument("--experiment", choices=["push", "model", "all"], default="all")
    p.add_argument("--mu", type=float, help="friction coefficient of every foot (overrides the spec)")
    p.add_argument("--sole", type=str, help="LX,LY (m): the sole of a weld without a `sole` key, "
                   "centred on the link frame (default 0.10,0.04)")
    p.add_argument("--substeps", type=int, default=4, help="MuJoCo steps per controller sample (default 4)")
    p.add_argument("--impratio", type=float, default=100.0, help="friction-to-normal impedance ratio "
                   "of the elliptic cones (default 100)")
    p.add_argument("--cone", choices=["elliptic", "pyramidal"], default="elliptic")
    p.add_argument("--solref", type=str, default=",".join(str(x) for x in scene.CONTACT_SOLREF),
                   help="contact solref TIMECONST,DAMPRATIO (default 0.002,1)")
    p.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1),
                   help="worker processes (default 2)")
    a = p.parse_args(argv)
    if a.spec is None:
        a.spec = a.urdf.with_suffix(".toml")
    if a.design is None:
        a.design = REPO / "generated" / a.urdf.stem
    if a.design.is_file():
        a.design = a.design.parent
    a.solref = tuple(float(x) for x in a.solref.split(","))
    return a


class Inputs:
    def __init__(self, a):
        self.args = a
        self.urdf_path = a.urdf.resolve()
        self.spec_path = a.spec.resolve()
        self.design_dir = a.design.resolve()
        self.robot = self.design_dir.name
        self.urdf = robot.read_urdf(self.urdf_path)
        self.spec = robot.read_spec(self.spec_path, self.urdf)
        self.design = json.loads((self.design_dir / "design.json").read_text())
        self.q0 = np.array(self.design["q0"], dtype=float)
        sole = scene.DEFAULT_SOLE
        if a.sole:
            lx, ly = (float(x) for x in a.sole.split(","))
            sole = ((-lx / 2, lx / 2), (-ly / 2, ly / 2))
        self.sole = sole

    def options(self, mode, timestep):
        a = self.args
        return scene.Options(timestep=timestep, mode=mode, friction=a.mu, cone=a.cone,
                             impratio=a.impratio, default_sole=self.sole, contact_solref=a.solref)


# ---------------------------------------------------------------------------------------
# Consistency checks: crate ↔ design.json ↔ URDF/spec ↔ MuJoCo
# ---------------------------------------------------------------------------------------

def check_inputs(inp: Inputs, crate: harness.Crate) -> list[str]:
    d = inp.design
    errs, notes = [], []
    if crate.sensor_names != d["sensor_names"]:
        errs.append(f"the crate's SENSOR_NAMES {crate.sensor_names} are not design.json's {d['sensor_names']}")
    if crate.actuator_names != d["input_names"] or crate.actuator_names != inp.spec.actuated:
        errs.append(f"the crate's ACTUATOR_NAMES {crate.actuator_names} are not design.json's / the spec's")
    if not np.allclose(crate.y_op, d["y_op"], rtol=0, atol=1e-12):
        errs.append("the crate's Y_OP is not design.json's y_op")
    if not np.allclose(crate.q0, d["q0"], rtol=0, atol=1e-12):
        errs.append("the crate's Q0 is not design.json's q0")
    if abs(crate.sample_rate_hz - d["sample_rate_hz"]) > 1e-9:
        errs.append("the crate's sample rate is not design.json's")
    coords, nq, nv = robot.hinfgen_coordinates(inp.urdf, inp.spec.floating)
    if (nq, nv) != (crate.NQ, crate.NV):
        errs.append(f"hinfgen's model of the URDF has nq, nv = {nq}, {nv}; the crate {crate.NQ}, {crate.NV}")
    g = d.get("nonlinear", {}).get("gravity")
    if g is not None and not np.allclose(g, inp.spec.gravity):
        errs.append(f"the spec's gravity {inp.spec.gravity.tolist()} is not the design's {g}")
    if errs:
        raise SystemExit("tools/mujoco: the crate, design.json and URDF/spec disagree:\n  " + "\n  ".join(errs))
    # The coordinate order: every single-coordinate sensor row must sit where we think.
    names = robot.tangent_names(coords)
    c = np.array(d["model"]["C_physical"])
    checked = 0
    for i, sdef in enumerate(inp.spec.sensors):
        row = sdef.get("row")
        if not row or sdef.get("kind", "linear") != "linear":
            continue
        want = np.zeros(2 * nv)
        ok = True
        for key, val in row.items():
            part, _, coord = key.partition(".")
            if coord not in names or part not in ("q", "v"):
                ok = False
                break
            want[names.index(coord) + (nv if part == "v" else 0)] += robot.eval_expr(val)
        if ok:
            checked += 1
            if not np.allclose(c[i], want, atol=1e-9):
                raise SystemExit(f"tools/mujoco: sensor `{sdef.get('name')}`: design.json's C_physical row "
                                 f"is not {row} in the coordinate order {names}")
    notes.append(f"coordinate order {names} (checked against {checked} sensor rows of C_physical)")
    for key, path in (("urdf_file", inp.urdf_path), ("spec_file", inp.spec_path)):
        if d.get(key) and d[key] != path.name:
            notes.append(f"design.json was made from {d[key]}, this run reads {path.name}")
    qop = inp.spec.raw.get("operating_point", {}).get("q", {})
    qnames = robot.configuration_names(coords)
    for k, v in qop.items():
        if k in qnames:
            if abs(robot.eval_expr(v) - inp.q0[qnames.index(k)]) > 1e-9:
                raise SystemExit(f"tools/mujoco: operating point {k} = {v} is not design.json's q0")
    return notes


def rank_check(sc: scene.Scene, q0: np.ndarray) -> dict:
    """Do MuJoCo's equality rows (efc_J at q0) hold the same directions as hinfgen's
    constraint rows (the held axes of each point's Jacobian, a weld's rotation rows the
    world angular Jacobian's)? Also the largest equality residual at q0."""
    m = sc.model
    d = mujoco.MjData(m)
    d.qpos[:] = scene.q_hinfgen_to_mujoco(sc.coords, m, q0)
    mujoco.mj_forward(m, d)
    hrows = []
    for c in sc.spec.constraints:
        if sc.mode == "floor" and c.contact == "ground":
            continue
        if c.kind in ("pin", "weld", "tie"):
            jp = np.zeros((3, m.nv))
            jr = np.zeros((3, m.nv))
            mujoco.mj_jacSite(m, d, jp, jr, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"c_{c.name}"))
            if c.kind == "tie":
                jp2 = np.zeros((3, m.nv))
                mujoco.mj_jacSite(m, d, jp2, None, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, f"c_{c.name}_other"))
                jp = jp - jp2
            for k, ax in enumerate("xyz"):
                if ax in c.axes:
                    hrows.append(jp[k])
                if c.kind == "weld" and f"r{ax}" in c.axes:
                    hrows.append(jr[k])
        elif c.kind == "joint":
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, c.raw["joint"])
            e = np.zeros(m.nv)
            e[m.jnt_dofadr[jid]] = 1.0
            hrows.append(e)
    sel = np.nonzero(d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY)[0]
    mrows = list(d.efc_J.reshape(d.nefc, m.nv)[sel]) if d.nefc else []
    residual = float(np.max(np.abs(d.efc_pos[sel]))) if sel.size else 0.0

    def rank(rows):
        if not rows:
            return 0
        s = np.linalg.svd(np.array(rows), compute_uv=False)
        return int(np.sum(s > 1e-9 * max(1.0, s[0])))

    rh, rm, ru = rank(hrows), rank(mrows), rank(hrows + mrows)
    return {"hinfgen_rows": len(hrows), "rank_hinfgen": rh, "mujoco_rows": len(mrows), "rank_mujoco": rm,
            "rank_union": ru, "same": rh == rm == ru, "residual_q0": residual}


# ---------------------------------------------------------------------------------------
# Workers
# ---------------------------------------------------------------------------------------

_W = {}


def _context(mode):
    if mode in _W:
        return _W[mode]
    inp, lib, substeps = _W["inputs"], _W["lib"], _W["substeps"]
    crate = harness.Crate(lib)
    sc = scene.build(inp.urdf, inp.spec, inp.q0, inp.options(mode, crate.sample_period / substeps))
    sim = Simulator(sc, crate, inp.design, substeps)
    if mode == "floor":
        sim.calibrate_floor()
    _W[mode] = (sc, sim)
    return _W[mode]


def _init(inp, lib, substeps):
    _W.clear()
    _W.update(inputs=inp, lib=lib, substeps=substeps)


def _task(t):
    mode, kind, args = t
    t0 = time.time()
    sc, sim = _context(mode)
    st = _W["settings"][mode]
    if kind == "rest":
        r = sim.run(None, st.push_duration, abort=st.abort)
        half = r.deviation[len(r.deviation) // 2] if r.deviation else float("nan")
        out = ex.run_summary(r, half=half, duration=st.push_duration)
        out["runs"] = [out.copy()]
        out["wall_s"] = time.time() - t0
        return mode, kind, args, out
    if kind == "push":
        k, check = args
        if check is not None:
            out = ex.push_check(sim, k, check[0], check[1], st)
        else:
            out = ex.push_search(sim, k, st, strict=mode == "floor")
        out["channel"] = sc.spec.disturbances[k].name
    else:
        up, check = args
        if check is not None:
            out = ex.model_check(sim, up, check[0], check[1], st)
        else:
            out = ex.model_search(sim, up, st, strict=mode == "floor")
        out["direction"] = "up" if up else "down"
    out["wall_s"] = time.time() - t0
    return mode, kind, args, out


# ---------------------------------------------------------------------------------------
# hinfgen's own figures (design.json `simulation`)
# ---------------------------------------------------------------------------------------

def hinfgen_figures(design, floor: bool = False) -> dict:
    """hinfgen's push and mass brackets from design.json: those with the feet bolted (what
    the pins scene reproduces; `bolted_*` keys, or the plain ones of a design made before
    hinfgen judged ground contacts or with every constraint bilateral), or with `floor`
    those with the feet on the floor."""
    s = design.get("simulation") or {}
    out = {}
    p = s.get("push")
    if p:
        if floor:
            out["push"] = {"limit": p["limit"], "fails": p.get("fails")}
        else:
            lim = p.get("bolted_limit")
            out["push"] = ({"limit": lim, "fails": p.get("bolted_fails")} if lim is not None
                           else {"limit": p["limit"], "fails": p.get("fails")})
    me = s.get("model_error")
    if me:
        runs = me.get("runs", [])
        if floor:
            up, down, held = me["limit_up"], me["limit_down"], (lambda r: r["held"])
        else:
            up = me.get("bolted_limit_up", me["limit_up"])
            down = me.get("bolted_limit_down", me["limit_down"])
            held = (lambda r: r.get("bolted_held", r["held"]))
        fu = [r["scale"] - 1 for r in runs if held(r) is False and r["scale"] > 1 + up]
        fd = [1 - r["scale"] for r in runs if held(r) is False and r["scale"] < 1 - down]
        out["model_up"] = {"limit": up, "fails": min(fu) if fu else None}
        out["model_down"] = {"limit": down, "fails": min(fd) if fd else None}
    return out


# ---------------------------------------------------------------------------------------
# Output
# ---------------------------------------------------------------------------------------

def fmt_num(x):
    if x is None:
        return "–"
    if isinstance(x, float) and not math.isfinite(x):
        return "∞"
    return f"{x:.6g}"


def fmt_push(r):
    if r is None:
        return "–"
    if r.get("check"):
        lim = "ok" if r["agrees"] else "DIFFERS"
        a = r["runs"][0]
        b = r["runs"][1] if len(r["runs"]) > 1 else None
        s = f"{fmt_num(a['amplitude'])} {'recovers' if a['recovered'] else 'FAILS'}"
        if b:
            s += f", {fmt_num(b['amplitude'])} {'fails' if not b['recovered'] else 'RECOVERS'}"
        return f"{s} ({lim})"
    return f"{fmt_num(r['limit'])} {fmt_fails(r)}"


def fmt_pct(e, sign):
    if e is None:
        return "–"
    if e == 0:
        return "0 %"
    return f"{'+' if sign > 0 else '−'}{round(100 * e, 9):.5g} %"


def fmt_fails(v, f=None):
    """'(fails X)', or '(max tried)' when every amplitude up to the maximum held."""
    x = v.get("fails")
    if x is None:
        return "(max tried)"
    return f"(fails {fmt_num(x) if f is None else fmt_pct(x, f)})"


def fmt_model(r, sign):
    if r is None:
        return "–"
    if r.get("check"):
        a = r["runs"][0]
        b = r["runs"][1] if len(r["runs"]) > 1 else None
        e = lambda run: abs(run["scale"] - 1)
        s = f"{fmt_pct(e(a), sign)} {'held' if a['held'] else 'NOT HELD'}"
        if b:
            s += f", {fmt_pct(e(b), sign)} {'not held' if not b['held'] else 'HELD'}"
        return f"{s} ({'ok' if r['agrees'] else 'DIFFERS'})"
    return f"{fmt_pct(r['limit'], sign)} {fmt_fails(r, sign)}"


def table(rows, header):
    w = [max(len(str(r[i])) for r in rows + [header]) for i in range(len(header))]
    line = lambda r: "  ".join(str(c).ljust(w[i]) for i, c in enumerate(r)).rstrip()
    out = [line(header), line(["-" * x for x in w])]
    out += [line(r) for r in rows]
    return "\n".join(out)


def foot_table(run, pins=False) -> str:
    feet = run["feet"]
    soles = any(f.get("max_cop") is not None for f in feet)
    hdr = ["foot", "f_n at t=0 (N)", "min f_n (N)", "max |f_t|/f_n"]
    if not pins:
        hdr += ["lifts at (s)", "slides at (s)", "slip (mm)"]
        if soles:
            hdr += ["tips at (s)", "max CoP/edge"]
        hdr += ["foot point moved (mm)"]
    rows = []
    for f in feet:
        ratio = f["max_ratio"]
        r = [f["name"], fmt_num(f["rest_fn"]), fmt_num(f["min_fn"]),
             "pulls" if (f["min_fn"] is not None and f["min_fn"] < 0) else fmt_num(ratio)]
        if not pins:
            r += [fmt_num(f["lift_t"]) if f["lift_t"] is not None else "no",
                  fmt_num(f["slide_t"]) if f["slide_t"] is not None else "no",
                  f"{1000 * f['max_slip']:.3g}"]
            if soles:
                r += [fmt_num(f["tip_t"]) if f.get("tip_t") is not None else "no",
                      fmt_num(f.get("max_cop"))]
            r += [f"{1000 * f['max_moved']:.3g}"]
        rows.append(r)
    return table(rows, hdr)


def first_event(runs, pred):
    amps = [r["amplitude"] for r in runs if pred(r)]
    return min(amps) if amps else None


def report_text(res) -> str:
    o = []
    o.append(f"{res['robot']}: {res['urdf']} + {res['spec']}, crate {res['crate']} at {res['sample_rate_hz']:g} Hz")
    sc = res["scene"]
    o.append(f"MuJoCo {res['mujoco']}: step {1000 * sc['timestep']:g} ms ({sc['substeps']} per sample), "
             f"{sc['cone']} cones, impratio {sc['impratio']:g}, implicitfast; "
             f"contact solref {sc['contact_solref']}, solimp {sc['contact_solimp']}; "
             f"equality solref {sc['equality_solref']}, solimp {sc['equality_solimp']}")
    if res.get("floor_scene"):
        fs = res["floor_scene"]
        feet = ", ".join(f"{f['name']} ({f['shape']}{', ' + f['sole'] if f.get('sole') else ''}, μ {f['mu']:g})"
                         for f in fs["feet"])
        o.append(f"floor at z = {fs['floor_z']:.6g} m (raised {1e6 * fs['floor_raise']:.3g} µm to the resting "
                 f"penetration); feet: {feet}")
    for n in res["notes"]:
        o.append(f"note: {n}")
    rc = res.get("rank_check")
    if rc:
        same = "the same directions" if rc["same"] else "DIFFERENT directions"
        o.append(f"pins: MuJoCo's equalities ({rc['mujoco_rows']} rows, rank {rc['rank_mujoco']}) hold {same} "
                 f"as hinfgen's constraint rows ({rc['hinfgen_rows']} rows, rank {rc['rank_hinfgen']}) at q0; "
                 f"residual at q0 {rc['residual_q0']:.2g}")
    o.append("")
    hdr = ["figure", "hinfgen (bolted, design.json)", "mujoco pins"]
    cols = [res["hinfgen"], res.get("pins")]
    if res.get("floor") is not None:
        hdr += ["hinfgen (floor, design.json)", "mujoco floor"]
        cols += [res.get("hinfgen_floor") or {}, res["floor"]]
    rows = []
    for key, label, f in (("push", "push A·e^(−t) recovered up to", None),
                          ("model_down", "mass error held, down", -1),
                          ("model_up", "mass error held, up", +1)):
        r = [label]
        present = False
        for i, c in enumerate(cols):
            v = None if c is None else c.get(key)
            present |= v is not None
            if key == "push":
                if i in (0, 2) and v is not None:
                    r.append(f"{fmt_num(v['limit'])} {fmt_fails(v)}")
                else:
                    r.append(fmt_push(v))
            else:
                if i in (0, 2) and v is not None:
                    r.append(f"{fmt_pct(v['limit'], f)} {fmt_fails(v, f)}")
                else:
                    r.append(fmt_model(v, f))
        if present:
            rows.append(r)
    fl = res.get("floor")
    if fl:
        for key, label, f, sub in (("push", "", None, "feet_stay_push"),
                                   ("push", "", None, "feet_stay"),
                                   ("model_down", "", -1, "feet_stay"),
                                   ("model_up", "", +1, "feet_stay")):
            v = (fl.get(key) or {}).get(sub)
            if v is None:
                continue
            cell = (f"{fmt_num(v['limit'])} {fmt_fails(v)}" if f is None else
                    f"{fmt_pct(v['limit'], f)} {fmt_fails(v, f)}")
            label_full = ("  … and no foot slid, lifted or tipped" if sub == "feet_stay" else
                          "  … feet held in the first 3 s (the push)")
            i = [r[0] for r in rows].index({"push": "push A·e^(−t) recovered up to",
                                            "model_down": "mass error held, down",
                                            "model_up": "mass error held, up"}[key])
            rows.insert(i + 1, [label_full] + ["–"] * (len(hdr) - 2) + [cell])
    o.append(table(rows, hdr))
    rest = []
    for mode in ("pins", "floor"):
        c = res.get(mode) or {}
        if c.get("rest"):
            r = c["rest"]
            state = "fell" if r["failure"] else ("moving away" if r["final"] > 2 * r["half"] and r["final"] > 1e-4
                                                 else "held")
            rest.append(f"{mode} ‖q ⊖ q₀‖∞ {r['half']:.3g} at {r['duration'] / 2:g} s, {r['final']:.3g} at "
                        f"{r['duration']:g} s ({state})")
    if rest:
        o.append("")
        o.append("at rest (no push): " + "; ".join(rest))
    pins = res.get("pins")
    if fl and fl.get("push"):
        p = fl["push"]
        runs = p["runs"]
        at = [r for r in runs if r["amplitude"] == p["limit"]]
        fail = [r for r in runs if p.get("fails") is not None and r["amplitude"] == p["fails"]]
        if at and p["limit"] > 0:
            o.append("")
            o.append(f"floor, at the floor push limit A = {fmt_num(p['limit'])} (recovered):")
            o.append(foot_table(at[-1]))
        if fail:
            r = fail[-1]
            why = r["failure"]["why"] if r["failure"] else f"ends at {r['final']:.3g}, peak {r['peak']:.3g}"
            o.append("")
            o.append(f"floor, at A = {fmt_num(p['fails'])} (not recovered: {why}):")
            o.append(foot_table(r))
        fsp = (p.get("feet_stay_push") or {}).get("fails")
        if fsp is not None and fsp not in (p.get("fails"), p.get("limit")):
            r = [r for r in runs if r["amplitude"] == fsp][-1]
            why = r["failure"]["why"] if r["failure"] else f"ends at {r['final']:.3g}, peak {r['peak']:.3g}"
            o.append("")
            o.append(f"floor, at A = {fmt_num(fsp)} (a foot slid, lifted or tipped within 3 s; {why}):")
            o.append(foot_table(r))
        slide = first_event(runs, lambda r: any(f["slide_t"] is not None for f in r["feet"]))
        lift = first_event(runs, lambda r: any(f["lift_t"] is not None for f in r["feet"]))
        tip = first_event(runs, lambda r: any(f.get("tip_t") is not None for f in r["feet"]))
        fell = first_event(runs, lambda r: r["failure"] is not None)
        o.append("")
        o.append(f"floor, over the {len(runs)} push runs: smallest A with a foot sliding (> 1 mm) "
                 f"{fmt_num(slide)}, lifting {fmt_num(lift)}, "
                 + (f"tipping (CoP on a sole edge) {fmt_num(tip)}, " if any(
                     f.get("max_cop") is not None for r in runs for f in r["feet"]) else "")
                 + f"falling (‖q ⊖ q₀‖∞ > 1) {fmt_num(fell)}")
    if pins and pins.get("push"):
        p = pins["push"]
        at = [r for r in p["runs"] if r["recovered"]]
        if at:
            r = max(at, key=lambda r: r["amplitude"])
            if r["feet"]:
                o.append("")
                o.append(f"pins, what the bolted feet hold at A = {fmt_num(r['amplitude'])} "
                         "(negative f_n: the ground would have to pull):")
                o.append(foot_table(r, pins=True))
    o.append("")
    t = res["timings"]
    o.append(f"wall time {t['total_s']:.1f} s (harness build {t['build_s']:.1f} s; "
             + ", ".join(f"{k} {v:.1f} s" for k, v in t["tasks_s"].items()) + f"; {t['runs']} runs, "
             f"{t['jobs']} jobs)")
    return "\n".join(o)


# ---------------------------------------------------------------------------------------

def main(argv=None):
    t_start = time.time()
    a = parse_args(sys.argv[1:] if argv is None else argv)
    inp = Inputs(a)
    t0 = time.time()
    lib = harness.build(inp.design_dir, inp.robot)
    t_build = time.time() - t0
    crate = harness.Crate(lib)
    notes = check_inputs(inp, crate)
    period = crate.sample_period
    substeps = max(1, a.substeps)
    has_ground = any(c.contact == "ground" for c in inp.spec.constraints)
    modes = ["pins"] + (["floor"] if has_ground and not a.pins else [])
    if not has_ground and not a.pins:
        notes.append("no ground constraint in the spec (a true bilateral constraint only): pins only")
    for c in inp.spec.constraints:
        if c.contact_inferred:
            notes.append(f"constraint `{c.name}` has no `contact` key: taken as {c.contact!r}")

    # Scenes (also written out for MuJoCo's viewer), and the checks on them.
    build_dir = HERE / "build" / inp.robot
    build_dir.mkdir(parents=True, exist_ok=True)
    scenes = {}
    for mode in modes:
        sc = scene.build(inp.urdf, inp.spec, inp.q0, inp.options(mode, period / substeps))
        (build_dir / f"scene_{mode}.xml").write_text(sc.xml)
        scenes[mode] = sc
        for n in sc.notes:
            if n not in notes:
                notes.append(n)
    rc = rank_check(scenes["pins"], inp.q0)

    # Settings and tasks.
    settings = {}
    for mode in modes:
        st = ex.Settings()
        if a.short and mode == "floor":
            st.push_bisections = 3
            st.model_bisections = 2
        settings[mode] = st
    hin = hinfgen_figures(inp.design)
    tasks = []
    nw = len(inp.spec.disturbances)
    want_push = a.experiment in ("push", "all")
    want_model = a.experiment in ("model", "all")
    for mode in modes:
        check_pins = a.short and mode == "pins"
        if want_push:
            for k in range(nw):
                chk = None
                if check_pins and "push" in hin and nw == 1:
                    chk = (hin["push"]["limit"], hin["push"]["fails"])
                tasks.append((mode, "push", (k, chk)))
        if want_model:
            for up in (True, False):
                chk = None
                key = "model_up" if up else "model_down"
                if check_pins and key in hin:
                    chk = (hin[key]["limit"], hin[key]["fails"])
                tasks.append((mode, "model", (up, chk)))
    for mode in modes:
        tasks.append((mode, "rest", None))
    # longest first: floor before pins, model before push
    tasks.sort(key=lambda t: (t[0] != "floor", t[1] != "model"))

    log(f"tools/mujoco: {inp.robot}: {len(tasks)} tasks ({', '.join(modes)}) on {a.jobs} job(s)")
    _init(inp, lib, substeps)
    _W["settings"] = settings
    results = []
    if a.jobs <= 1:
        for t in tasks:
            results.append(_task(t))
            log(f"  done: {t[0]} {t[1]} ({results[-1][3]['wall_s']:.1f} s)")
    else:
        ctx = mp.get_context("fork")
        with cf.ProcessPoolExecutor(max_workers=a.jobs, mp_context=ctx, initializer=_worker_init,
                                    initargs=(inp, lib, substeps, settings)) as pool:
            futs = [pool.submit(_task, t) for t in tasks]
            for f in cf.as_completed(futs):
                r = f.result()
                results.append(r)
                log(f"  done: {r[0]} {r[1]} ({r[3]['wall_s']:.1f} s)")

    # Assemble.
    out = {mode: {} for mode in modes}
    tasks_s = {}
    nruns = 0
    for mode, kind, args, r in results:
        nruns += len(r["runs"])
        tasks_s[f"{mode} {kind}{'' if kind in ('push', 'rest') else (' up' if args[0] else ' down')}"] = r["wall_s"]
        if kind == "rest":
            out[mode]["rest"] = r
        elif kind == "push":
            prev = out[mode].get("push")
            if prev is None:
                out[mode]["push"] = r
                out[mode]["push_channels"] = [r]
            else:
                out[mode]["push_channels"].append(r)
                if (r["limit"] or 0) < (prev["limit"] or 0):
                    out[mode]["push"] = r
        else:
            out[mode]["model_up" if args[0] else "model_down"] = r

    # Floor scene facts (from a worker-equivalent calibration in this process).
    floor_scene = None
    if "floor" in scenes:
        sim = Simulator(scenes["floor"], crate, inp.design, substeps)
        raise_ = sim.calibrate_floor()
        floor_scene = {
            "floor_z": scenes["floor"].floor_z + raise_, "floor_raise": raise_,
            "feet": [{"name": f.constraint.name, "link": f.constraint.link, "shape": f.shape, "mu": f.friction,
                      "sole": (f"{100 * (f.sole[0][1] - f.sole[0][0]):g} × {100 * (f.sole[1][1] - f.sole[1][0]):g} cm"
                               f" ({f.sole_source})") if f.sole else None,
                      "radius": scene.FOOT_RADIUS if f.shape == "sphere" else None}
                     for f in scenes["floor"].feet]}
    res = {
        "robot": inp.robot,
        "urdf": os.path.relpath(inp.urdf_path, REPO) if str(inp.urdf_path).startswith(str(REPO)) else str(inp.urdf_path),
        "spec": os.path.relpath(inp.spec_path, REPO) if str(inp.spec_path).startswith(str(REPO)) else str(inp.spec_path),
        "design": str(inp.design_dir),
        "crate": harness.crate_name(inp.design_dir),
        "sample_rate_hz": crate.sample_rate_hz,
        "mujoco": mujoco.__version__,
        "short": a.short,
        "scene": {"timestep": period / substeps, "substeps": substeps, "cone": a.cone, "impratio": a.impratio,
                  "contact_solref": scene._f(a.solref), "contact_solimp": scene._f(scene.CONTACT_SOLIMP),
                  "equality_solref": scene._f(scene.EQUALITY_SOLREF), "equality_solimp": scene._f(scene.EQUALITY_SOLIMP),
                  "foot_radius": scene.FOOT_RADIUS, "xml": {m: str(build_dir / f"scene_{m}.xml") for m in modes}},
        "floor_scene": floor_scene,
        "notes": notes,
        "rank_check": rc,
        "hinfgen": hin,
        "hinfgen_floor": hinfgen_figures(inp.design, floor=True),
        "pins": out.get("pins"),
        "floor": out.get("floor"),
        "timings": {"total_s": time.time() - t_start, "build_s": t_build, "tasks_s": tasks_s, "runs": nruns,
                    "jobs": a.jobs},
    }
    if a.json:
        json.dump(_finite(res), sys.stdout, indent=1, default=_json_default, allow_nan=False)
        print()
    else:
        print(report_text(res))
    bad = []
    if res["pins"]:
        for key in ("push", "model_up", "model_down"):
            r = res["pins"].get(key)
            if r and r.get("check") and not r["agrees"]:
                bad.append(key)
    if bad:
        log(f"tools/mujoco: the pins runs do not reproduce hinfgen's {', '.join(bad)} bracket")
        return 2
    return 0


def _worker_init(inp, lib, substeps, settings):
    _init(inp, lib, substeps)
    _W["settings"] = settings


def _finite(o):
    """JSON has no NaN or infinity: those become null."""
    if isinstance(o, dict):
        return {k: _finite(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_finite(v) for v in o]
    if isinstance(o, (float, np.floating)):
        return float(o) if math.isfinite(o) else None
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.bool_):
        return bool(o)
    return o


def _json_default(o):
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


if __name__ == "__main__":
    sys.exit(main())
