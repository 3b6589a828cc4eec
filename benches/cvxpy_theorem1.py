"""One Theorem 1 solve through CVXPY + Clarabel, for `cargo bench --bench synthesis`.

The LMI is the one hinfgen hands Clarabel (docs/method.md §5b, items 1-4: the reduced form,
Q̃₂ = εQ₂ and Ṽ = εV, the congruence, margin δ, the gain bounds; §5c: the α-shift and the
effort term D₁₂ when the request has them), written in CVXPY's matrix
form with V and U full (n × n_y, n_u × n_r) as a CVXPY user writes it; the same Clarabel
settings. Reads a JSON request on stdin, prints one JSON line per direct solver tried:
{"method", "status", "gamma", "solve_s" (Clarabel's own time), "total_s" (with CVXPY's
compilation)}.
"""
import json
import sys
import time

import cvxpy as cp
import numpy as np


def solve(req, method):
    m = {k: np.array(v, dtype=float).reshape(req["shapes"][k]) for k, v in req["model"].items()}
    eps, delta = req["epsilon"], req["margin"]
    Ar, Arho, B, D1 = m["A_r"], m["A_rho"], m["B"], m["D1"]
    CE, D2, C1, C2, D3 = m["CE"], m["D2"], m["C1"], m["C2"], m["D3"]
    nr, nrho = Arho.shape
    n = nr + nrho
    nu, nw, ny, nz = B.shape[1], D1.shape[1], CE.shape[0], C1.shape[0]
    Krho = -np.linalg.pinv(B) @ Arho
    BK = B @ Krho
    Ac = np.block([[Ar, Arho], [np.zeros((nrho, n))]])
    # §5c: the α-shift of both Lyapunov terms, and the effort rows z ∋ D₁₂ u
    alpha = req.get("decay_rate", 0.0)
    Ar, Ac = Ar + alpha * np.eye(nr), Ac + alpha * np.eye(n)
    D12 = m.get("D12", np.zeros((C1.shape[0], nu)))
    DK = D12 @ Krho
    S = np.vstack([np.eye(nr), np.zeros((nrho, nr))])
    rho = np.zeros((n, n))
    rho[nr:, nr:] = np.eye(nrho)
    P1 = cp.Variable((nr, nr), symmetric=True)
    Q2 = cp.Variable((n, n), symmetric=True)  # Q̃₂ = ε Q₂
    U = cp.Variable((nu, nr))
    V = cp.Variable((n, ny))  # Ṽ = ε V
    g = cp.Variable()
    Z = np.zeros
    se = np.sqrt(eps)
    ew = (Q2 @ S @ D1 - V @ D2) / se
    rr = Ar @ P1 + P1 @ Ar.T + B @ U + U.T @ B.T + eps * BK @ BK.T
    ee = Ac.T @ Q2 + Q2 @ Ac - V @ CE - CE.T @ V.T + rho
    rz = P1 @ C1.T + U.T @ D12.T + eps * BK @ DK.T
    zz = -g * np.eye(nz) + eps * DK @ DK.T
    F = cp.bmat([
        [rr, Z((nr, n)), D1, rz, B @ U, Z((nr, nr))],
        [Z((n, nr)), ee, ew, se * C2.T, Z((n, nr)), S],
        [D1.T, ew.T, -g * np.eye(nw), D3.T, Z((nw, nr)), Z((nw, nr))],
        [rz.T, se * C2, D3, zz, D12 @ U, Z((nz, nr))],
        [(B @ U).T, Z((nr, n)), Z((nr, nw)), (D12 @ U).T, -P1 / eps, Z((nr, nr))],
        [Z((nr, nr)), S.T, Z((nr, nw)), Z((nr, nz)), Z((nr, nr)), -P1],
    ])
    size = F.shape[0]
    cons = [(F + F.T) / 2 << -delta * np.eye(size)]
    kr, kl = req.get("max_gain_kr"), req.get("max_gain_l")
    if kr is None:
        cons.append(P1 >> delta * np.eye(nr))
    else:
        a = cp.Variable()
        cons += [P1 >> a * np.eye(nr), a >= delta,
                 cp.bmat([[kr * a * np.eye(nu), U], [U.T, kr * a * np.eye(nr)]]) >> 0]
    if kl is None:
        cons.append(Q2 >> eps * delta * np.eye(n))
    else:
        b = cp.Variable()  # β̃ = ε β
        cons += [Q2 >> b * np.eye(n), b >= eps * delta,
                 cp.bmat([[kl * b * np.eye(n), V], [V.T, kl * b * np.eye(ny)]]) >> 0]
    prob = cp.Problem(cp.Minimize(g), cons)
    t = time.perf_counter()
    tol = req["tol"]
    prob.solve(solver=cp.CLARABEL, equilibrate_enable=False, tol_gap_abs=tol, tol_gap_rel=tol,
               tol_feas=tol, tol_ktratio=10 * tol, max_iter=200, direct_solve_method=method)
    total = time.perf_counter() - t
    return {"method": method, "status": prob.status,
            "gamma": float(g.value) if g.value is not None else None,
            "solve_s": prob.solver_stats.solve_time, "total_s": total}


def main():
    req = json.load(sys.stdin)
    for method in req["methods"]:
        try:
            print(json.dumps(solve(req, method)), flush=True)
        except Exception as e:  # a method this Clarabel build lacks: say so, try the next
            print(json.dumps({"method": method, "error": str(e)}), flush=True)


if __name__ == "__main__":
    main()
