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
