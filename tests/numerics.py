"""Independent numerical tools shared by the tests (not part of polhode)."""
import math

import numpy as np


def complex_step_jacobian(f, x, h=1e-30):
    """J[:, j] = Im f(x + i h e_j) / h: exact to round-off for analytic f."""
    x = np.asarray(x, dtype=complex)
    cols = []
    for j in range(x.size):
        dx = np.zeros(x.size, dtype=complex)
        dx[j] = 1j * h
        cols.append(np.imag(f(x + dx)) / h)
    return np.array(cols).T


def sorted_eigs(z, decimals=9):
    """Eigenvalues in a canonical order (real part, then imaginary part, rounded)."""
    z = np.asarray(z, dtype=complex)
    return z[np.lexsort((z.imag.round(decimals), z.real.round(decimals)))]


def zero_crossing_frequency(t, x):
    """Angular frequency from the mean spacing of the zero crossings (linear interpolation)."""
    s = np.sign(x)
    idx = np.nonzero(s[:-1] * s[1:] < 0)[0]
    tz = t[idx] - x[idx] * (t[idx + 1] - t[idx]) / (x[idx + 1] - x[idx])
    return math.pi / np.diff(tz).mean()


def random_inputs(n, seed):
    """``n`` random body rates (N(0, 0.5) rad/s each) and unit quaternions, reproducible."""
    rng = np.random.default_rng(seed)
    w = rng.normal(scale=0.5, size=(n, 3))
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return w, q


def integrate_hub_and_coordinate(coupled, w0, x0, t_final, t_eval):
    """Integrate a rigid hub with n internal coordinates ``x`` by scipy's DOP853 (rtol 1e-12):
    ``coupled(w, x, xd)`` gives the (3+n)x(3+n) mass matrix and the right side of the coupled
    equations for ``(w', x'')`` (never eliminated by hand), the attitude follows
    ``q' = q (x) [0, w] / 2``. ``x0`` is ``[x (n), x' (n)]`` (a scalar coordinate and its rate
    for n = 1, passed as scalars to ``coupled``). States ``[q (4), w (3), x (n), x' (n)]``."""
    from scipy.integrate import solve_ivp
    n = len(x0) // 2

    def f(_, s):
        q, w = s[0:4], s[4:7]
        x, xd = s[7:7 + n], s[7 + n:7 + 2 * n]
        M, rhs = coupled(w, x[0], xd[0]) if n == 1 else coupled(w, x, xd)
        acc = np.linalg.solve(M, rhs)
        q0, qv = q[0], q[1:]
        dq = 0.5 * np.concatenate([[-qv @ w], q0 * w + np.cross(qv, w)])
        return np.concatenate([dq, acc[:3], xd, acc[3:]])

    s0 = np.concatenate([[1.0, 0.0, 0.0, 0.0], w0, x0])
    return solve_ivp(f, (0.0, t_final), s0, method="DOP853", rtol=1e-12, atol=1e-14,
                     t_eval=t_eval)


def check_dissipative_run(traj, dissipated_fraction, tol=1e-10):
    """A torque-free run with dampers: inertial H conserved and ``T(t) - T(0) = -E_diss`` to
    ``tol`` of the energy (the dissipated energy accumulated from each model's own dissipation
    term), at least ``dissipated_fraction`` of the energy dissipated, and the energy only
    decreasing (slide 27)."""
    H = traj.angular_momentum("inertial")
    assert np.max(np.linalg.norm(H - H[0], axis=1)) < tol * np.linalg.norm(H[0])
    T = traj.energy()
    assert traj.dissipated()[-1] > dissipated_fraction * T[0]
    assert np.max(np.abs(T - T[0] + traj.dissipated())) < tol * T[0]
    assert np.all(np.diff(T) < 1e-9 * T[0])
