"""hinfgen's push and model-error experiments (src/simulate/experiments.rs), on MuJoCo.

* push: w = A·e^(−t) on one disturbance channel for 10 s from q₀ at rest; recovered when
  the run does not fall (‖q ⊖ q₀‖∞ ≤ 1) and ends within 2 % of its peak deviation. A
  doubles from 10 until a run fails (at most 1e5), then 5 bisections of the bracket.
* model error: every link's mass and rotational inertia times (1 ± e), the controller
  unchanged, 8 s from q₀ at rest; held when it does not fall, ends with ‖v‖∞ ≤ 1e-2 and
  ‖q ⊖ q₀‖∞ ≤ 0.25. e doubles from 0.1 (at most 4 up, 0.95 down), then 5 bisections.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .sim import Run, Simulator


@dataclass
class Settings:
    push_duration: float = 10.0
    push_initial: float = 10.0
    push_max: float = 1e5
    push_bisections: int = 5
    model_duration: float = 8.0
    model_initial: float = 0.1
    model_max_up: float = 4.0
    model_max_down: float = 0.95
    model_bisections: int = 5
    model_max_offset: float = 0.25
    abort: float = 1.0


def bracket(initial, max_, bisections, ok):
    """Doubling from `initial` until `ok` fails (or `max_` is passed), then `bisections`
    halvings. Returns (largest ok, smallest failing or None)."""
    lo, a = 0.0, initial
    while True:
        if ok(a):
            lo = a
            if a >= max_:
                return lo, None
            a = min(2.0 * a, max_)
        else:
            hi = a
            break
    for _ in range(bisections):
        mid = 0.5 * (lo + hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return lo, hi


def run_summary(r: Run, **extra) -> dict:
    out = dict(extra)
    out.update(
        peak=r.peak, final=r.final, final_vmax=r.final_vmax, peak_torque=r.peak_torque,
        limit_hit=r.limit_hit, failure=None if r.failure is None else {"t": r.failure[0], "why": r.failure[1]},
        feet=[f.as_dict() for f in r.feet])
    return out


def push_one(sim: Simulator, k: int, a: float, st: Settings) -> dict:
    w = np.zeros(len(sim.dist))
    w[k] = a
    r = sim.run(w, st.push_duration, abort=st.abort)
    rec = r.failure is None and r.final <= 0.02 * r.peak
    return run_summary(r, amplitude=a, recovered=bool(rec))


def feet_stay(r: dict) -> bool:
    """No foot slid (> 1 mm of slip), lifted or tipped (a sole's centre of pressure on an
    edge) during the run."""
    return all(f["slide_t"] is None and f["lift_t"] is None and f.get("tip_t") is None for f in r["feet"])


PUSH_WINDOW = 3.0  # s: 95 % of the push's impulse is in by then


def feet_stay_during_push(r: dict) -> bool:
    """No foot slid, lifted or tipped in the first PUSH_WINDOW seconds (recovered or not):
    the feet's own threshold, apart from what the loop does later."""
    def early(t):
        return t is not None and t <= PUSH_WINDOW
    fail_early = r["failure"] is not None and r["failure"]["t"] <= PUSH_WINDOW
    return not fail_early and all(not early(f["slide_t"]) and not early(f["lift_t"]) and not early(f.get("tip_t"))
                                  for f in r["feet"])


def push_search(sim: Simulator, k: int, st: Settings, strict: bool = False) -> dict:
    """hinfgen's bracket; with `strict` also the bracket of runs that recover with every
    foot staying put (the runs of both share a cache)."""
    cache = {}

    def get(a):
        if a not in cache:
            cache[a] = push_one(sim, k, a, st)
        return cache[a]

    lo, hi = bracket(st.push_initial, st.push_max, st.push_bisections, lambda a: get(a)["recovered"])
    out = {"limit": lo, "fails": hi}
    if strict:
        lo2, hi2 = bracket(st.push_initial, st.push_max, st.push_bisections,
                           lambda a: get(a)["recovered"] and feet_stay(get(a)))
        out["feet_stay"] = {"limit": lo2, "fails": hi2}
        lo3, hi3 = bracket(st.push_initial, st.push_max, st.push_bisections,
                           lambda a: feet_stay_during_push(get(a)))
        out["feet_stay_push"] = {"limit": lo3, "fails": hi3}
    out["runs"] = [cache[a] for a in sorted(cache)]
    return out


def push_check(sim: Simulator, k: int, limit: float, fails: float | None, st: Settings) -> dict:
    """Two runs at hinfgen's own bracket: the limit should recover, `fails` should not."""
    runs = [push_one(sim, k, limit, st)]
    if fails is not None:
        runs.append(push_one(sim, k, fails, st))
    lo = limit if runs[0]["recovered"] else None
    hi = fails if fails is not None and not runs[-1]["recovered"] else None
    return {"limit": lo, "fails": hi, "runs": runs, "check": True,
            "agrees": bool(runs[0]["recovered"] and (fails is None or not runs[-1]["recovered"]))}


def model_one(sim: Simulator, scale: float, st: Settings) -> dict:
    sim.scale_masses(scale)
    try:
        r = sim.run(None, st.model_duration, abort=st.abort)
    finally:
        sim.scale_masses(1.0)
    held = r.failure is None and r.final_vmax <= 1e-2 and r.final <= st.model_max_offset
    return run_summary(r, scale=scale, held=bool(held))


def model_search(sim: Simulator, up: bool, st: Settings, strict: bool = False) -> dict:
    cache = {}
    max_ = st.model_max_up if up else st.model_max_down

    def get(e):
        if e not in cache:
            cache[e] = model_one(sim, 1.0 + e if up else 1.0 - e, st)
        return cache[e]

    ini = min(st.model_initial, max_)
    lo, hi = bracket(ini, max_, st.model_bisections, lambda e: get(e)["held"])
    out = {"limit": lo, "fails": hi}
    if strict:
        lo2, hi2 = bracket(ini, max_, st.model_bisections, lambda e: get(e)["held"] and feet_stay(get(e)))
        out["feet_stay"] = {"limit": lo2, "fails": hi2}
    out["runs"] = [cache[e] for e in sorted(cache)]
    return out


def model_check(sim: Simulator, up: bool, limit: float, fails: float | None, st: Settings) -> dict:
    runs = [model_one(sim, 1.0 + limit if up else 1.0 - limit, st)]
    if fails is not None:
        runs.append(model_one(sim, 1.0 + fails if up else 1.0 - fails, st))
    lo = limit if runs[0]["held"] else None
    hi = fails if fails is not None and not runs[-1]["held"] else None
    return {"limit": lo, "fails": hi, "runs": runs, "check": True,
            "agrees": bool(runs[0]["held"] and (fails is None or not runs[-1]["held"]))}
