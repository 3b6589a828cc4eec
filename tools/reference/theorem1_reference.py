"""Independent reference values for Theorem 1 (METHOD §5, the full eq. 34 form).

Assembles the LMI with CVXPY (not hinfgen's reduced §5b form) and solves it with Clarabel,
writing tests/fixtures/synthesis/theorem1.json. hinfgen's tests compare their γ with these.
Run: python3 tools/reference/theorem1_reference.py   (needs numpy, scipy, cvxpy)
"""
import json
import os

import cvxpy as cp
import numpy as np
import scipy.linalg as sl


def theorem1(m, eps, kr=None, kl=None):
    Ar, Arho, B, D1 = (np.array(m[k]) for k in ("A_r", "A_rho", "B", "D1"))
    CE, D2, C1, C2, D3 = (np.array(m[k]) for k in ("CE", "D2", "C1", "C2", "D3"))
    nr, nrho = Arho.shape
    n = nr + nrho
    nu, nw, ny, nz = B.shape[1], D1.shape[1], CE.shape[0], C1.shape[0]
    Krho = -np.linalg.pinv(B) @ Arho
    Ac = np.block([[Ar, Arho], [np.zeros((nrho, n))]])
    S = np.vstack([np.eye(nr), np.zeros((nrho, nr))])
    P1 = cp.Variable((nr, nr), symmetric=True)
    Q2 = cp.Variable((n, n), symmetric=True)
    U = cp.Variable((nu, nr))
    V = cp.Variable((n, ny))
    g = cp.Variable()
    H = cp.bmat([[P1, np.zeros((nr, nrho))], [np.zeros((nrho, nr)), np.eye(nrho)]])
    Xi = cp.hstack([B @ U, B @ Krho])
    Psi1 = Ar @ P1 + P1 @ Ar.T + B @ U + U.T @ B.T
    Psi2 = Ac.T @ Q2 + Q2 @ Ac - V @ CE - CE.T @ V.T
    Z = np.zeros
    M = cp.bmat([
        [Psi1, Z((nr, n)), D1, P1 @ C1.T, Xi, Z((nr, n))],
        [Z((n, nr)), Psi2, Q2 @ S @ D1 - V @ D2, C2.T, Z((n, n)), np.eye(n)],
        [D1.T, (Q2 @ S @ D1 - V @ D2).T, -g * np.eye(nw), D3.T, Z((nw, n)), Z((nw, n))],
        [(P1 @ C1.T).T, C2, D3, -g * np.eye(nz), Z((nz, n)), Z((nz, n))],
        [Xi.T, Z((n, n)), Z((n, nw)), Z((n, nz)), -H / eps, Z((n, n))],
        [Z((n, nr)), np.eye(n), Z((n, nw)), Z((n, nz)), Z((n, n)), -eps * H],
    ])
    d = 1e-9
    size = M.shape[0]
    cons = [(M + M.T) / 2 << -d * np.eye(size), P1 >> d * np.eye(nr), Q2 >> d * np.eye(n)]
    if kr is not None:  # ‖K_r‖ ≤ kr via P₁ ⪰ αI, [kr·α·I, U; Uᵀ, kr·α·I] ⪰ 0
        a = cp.Variable()
        cons += [P1 >> a * np.eye(nr),
                 cp.bmat([[kr * a * np.eye(nu), U], [U.T, kr * a * np.eye(nr)]]) >> 0]
    if kl is not None:  # ‖L‖ ≤ kl via Q₂ ⪰ βI, [kl·β·I, V; Vᵀ, kl·β·I] ⪰ 0
        b = cp.Variable()
        cons += [Q2 >> b * np.eye(n),
                 cp.bmat([[kl * b * np.eye(n), V], [V.T, kl * b * np.eye(ny)]]) >> 0]
    prob = cp.Problem(cp.Minimize(g), cons)
    prob.solve(solver=cp.CLARABEL, equilibrate_enable=False, tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10, max_iter=500)
    return prob.status, (float(g.value) if g.value is not None else None)


def three_link_plus_qdot3():
    # METHOD §8 printed matrices; N from the printed Nᵀ, R its orthonormal complement.
    Nt = np.array([[-.5368, .6062, .5053, -.1678, .1895, .1580],
                   [.1678, -.1895, -.1580, -.5368, .6062, .5053]])
    N = np.linalg.qr(Nt.T)[0]
    N = N * np.sign(np.sum(N * Nt.T, axis=0))
    R = sl.null_space(N.T)
    E = np.hstack([N, R])
    C = np.zeros((5, 6))
    C[0, 0] = C[1, 1] = C[2, 2] = 1
    C[3, 3] = C[3, 4] = 1
    C[4, 5] = 1  # the extra q̇3 row that makes the problem well posed
    return {
        "A_r": [[.7144, .9777], [1.2855, -.0714]],
        "A_rho": [[0, 8.5626, 0, -.4096], [0, 27.3915, 0, -1.3103]],
        "B": [[-.1079], [-.3453]],
        "D1": [[.0415], [.1329]],
        "CE": (C @ E).tolist(),
        "D2": (0.01 * np.ones((5, 1))).tolist(),
        "C1": [[1.0, 1.0]],
        "C2": np.ones((1, 6)).tolist(),
        "D3": [[0.0]],
    }


def random_system(seed):
    rng = np.random.default_rng(seed)
    nr, nrho, nu, ny = 3, 2, 2, 4
    n = nr + nrho
    B = rng.standard_normal((nr, nu))
    return {
        "A_r": rng.standard_normal((nr, nr)).tolist(),
        "A_rho": (B @ rng.standard_normal((nu, nrho))).tolist(),
        "B": B.tolist(),
        "D1": rng.standard_normal((nr, 1)).tolist(),
        "CE": rng.standard_normal((ny, n)).tolist(),
        "D2": (0.1 * rng.standard_normal((ny, 1))).tolist(),
        "C1": rng.standard_normal((1, nr)).tolist(),
        "C2": rng.standard_normal((1, n)).tolist(),
        "D3": [[0.0]],
    }


cases = []
for name, m in [("three_link_plus_qdot3", three_link_plus_qdot3()),
                ("random_1", random_system(1)), ("random_2", random_system(2))]:
    for eps in [0.01, 0.05, 0.2]:
        for kr, kl in [(None, None), (20.0, 50.0)]:
            status, g = theorem1(m, eps, kr, kl)
            print(name, eps, kr, kl, status, g)
            cases.append({"name": name, "epsilon": eps, "max_gain_kr": kr, "max_gain_l": kl,
                          "status": status, "gamma": g, "model": m})
out = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "fixtures", "synthesis")
os.makedirs(out, exist_ok=True)
with open(os.path.join(out, "theorem1.json"), "w") as f:
    json.dump({"generator": "tools/reference/theorem1_reference.py (CVXPY + Clarabel, eq. 34 full form)",
               "cases": cases}, f, indent=1)
